//! Bone meshes from files (STL, binary or ASCII), read once per path and
//! kept for the life of the process: the workbench rebuilds its scene every
//! frame and must not reread the files.

use super::mesh::Mesh;
use glam::Vec3;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

fn cache() -> &'static Mutex<HashMap<PathBuf, Arc<Mesh>>> {
    static CACHE: OnceLock<Mutex<HashMap<PathBuf, Arc<Mesh>>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// The mesh in `path`, with smooth vertex normals (area-weighted averages
/// of the facet normals).
pub fn load_mesh(path: &Path) -> Result<Arc<Mesh>, String> {
    if let Some(m) = cache()
        .lock()
        .map_err(|_| "mesh cache poisoned".to_string())?
        .get(path)
    {
        return Ok(m.clone());
    }
    let bytes = crate::input::read_bytes(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let stl = stl_io::read_stl(&mut std::io::Cursor::new(bytes))
        .map_err(|e| format!("{}: not a readable STL file: {e}", path.display()))?;
    let positions: Vec<Vec3> = stl
        .vertices
        .iter()
        .map(|v| Vec3::new(v[0], v[1], v[2]))
        .collect();
    if positions.iter().any(|p| !p.is_finite()) {
        return Err(format!("{}: non-finite vertex", path.display()));
    }
    let mut normals = vec![Vec3::ZERO; positions.len()];
    let mut indices = Vec::with_capacity(stl.faces.len() * 3);
    for face in &stl.faces {
        let [a, b, c] = face.vertices;
        if a >= positions.len() || b >= positions.len() || c >= positions.len() {
            return Err(format!(
                "{}: a face refers to a missing vertex",
                path.display()
            ));
        }
        // The cross product's length is twice the area: area weighting.
        let n = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
        for i in [a, b, c] {
            normals[i] += n;
        }
        indices.extend([a as u32, b as u32, c as u32]);
    }
    for n in &mut normals {
        *n = n.try_normalize().unwrap_or(Vec3::Y);
    }
    if indices.is_empty() {
        return Err(format!("{}: the mesh has no triangles", path.display()));
    }
    let mesh = Arc::new(Mesh {
        positions,
        normals,
        indices,
    });
    cache()
        .lock()
        .map_err(|_| "mesh cache poisoned".to_string())?
        .insert(path.to_path_buf(), mesh.clone());
    Ok(mesh)
}
