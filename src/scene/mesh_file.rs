//! Bone meshes from files (STL, binary or ASCII; VTK PolyData `.vtp`) or
//! shipped with the built-in models, read once per source and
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

/// Where a mesh comes from: a file, or the meshes shipped with the
/// built-in models.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum MeshSource {
    /// A file on disk (STL, or VTK PolyData `.vtp`).
    File(PathBuf),
    /// A shipped mesh, by its name in the model (`meshes/<file>`).
    Builtin(PathBuf),
}

/// The mesh a model names `rel`: relative to the model file's folder when
/// the model was read from a file (a missing file falls back to the
/// shipped mesh of that name, so an exported built-in model keeps its
/// bones), else the shipped mesh (built-in models).
pub fn resolve_mesh(rel: &Path, model_file: Option<&Path>) -> MeshSource {
    let shipped = super::builtin_meshes::builtin_mesh(rel).is_some();
    match model_file {
        Some(f) => {
            let path = match f.parent() {
                Some(dir) if rel.is_relative() => dir.join(rel),
                _ => rel.to_path_buf(),
            };
            if shipped && !path.exists() {
                MeshSource::Builtin(rel.to_path_buf())
            } else {
                MeshSource::File(path)
            }
        }
        None if shipped => MeshSource::Builtin(rel.to_path_buf()),
        None => MeshSource::File(rel.to_path_buf()),
    }
}

/// The mesh in `path` (STL, binary or ASCII, or `.vtp`), with smooth
/// vertex normals (area-weighted averages of the facet normals).
pub fn load_mesh(path: &Path) -> Result<Arc<Mesh>, String> {
    load(&MeshSource::File(path.to_path_buf()))
}

/// The mesh from `source`, read once per process.
pub fn load(source: &MeshSource) -> Result<Arc<Mesh>, String> {
    let key = match source {
        MeshSource::File(p) => p.clone(),
        // Cannot collide with a file path: files are joined to folders.
        MeshSource::Builtin(p) => Path::new("<built-in>").join(p),
    };
    if let Some(m) = cache()
        .lock()
        .map_err(|_| "mesh cache poisoned".to_string())?
        .get(&key)
    {
        return Ok(m.clone());
    }
    let mesh = Arc::new(match source {
        MeshSource::File(path) => {
            let bytes =
                crate::input::read_bytes(path).map_err(|e| format!("{}: {e}", path.display()))?;
            if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("vtp"))
            {
                let text = String::from_utf8(bytes)
                    .map_err(|_| format!("{}: not UTF-8 text", path.display()))?;
                let mesh =
                    super::vtp::read_vtp(&text).map_err(|e| format!("{}: {e}", path.display()))?;
                if mesh.indices.is_empty() {
                    return Err(format!("{}: the mesh has no triangles", path.display()));
                }
                mesh
            } else {
                stl_mesh(&bytes, path)?
            }
        }
        MeshSource::Builtin(name) => {
            let bytes = super::builtin_meshes::builtin_mesh(name)
                .ok_or_else(|| format!("no shipped mesh '{}'", name.display()))?;
            stl_mesh(bytes, name)?
        }
    });
    cache()
        .lock()
        .map_err(|_| "mesh cache poisoned".to_string())?
        .insert(key, mesh.clone());
    Ok(mesh)
}

fn stl_mesh(bytes: &[u8], path: &Path) -> Result<Mesh, String> {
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
    Ok(Mesh {
        positions,
        normals,
        indices,
    })
}
