//! Decimates the MyoSuite bone meshes for the built-in models and writes
//! them into `assets/meshes/` (binary STL), plus the `.vtp` fixture of the
//! OpenSim mesh test.
//!
//! Run from the crate root:
//!
//! ```text
//! cargo run --release --example decimate_meshes            # ../shared/data/mjcf/meshes
//! cargo run --release --example decimate_meshes -- DIR     # another meshes folder
//! ```
//!
//! Every mesh of the folder is used by the built-in arm or trunk (the
//! trunk's left side mirrors the right at placement, so no left files are
//! written). Each mesh is simplified with meshoptimizer's edge-collapse
//! simplifier to at most [`target_triangles`] triangles; meshes already
//! below their target are copied as they are (re-encoded as binary STL).

use std::path::{Path, PathBuf};

/// The largest triangle count kept for a mesh: the rib cage carries the
/// trunk's silhouette; carpals, metacarpals and phalanges are small on
/// screen; long bones and vertebrae keep their (already coarse) originals.
fn target_triangles(name: &str) -> usize {
    let hand = name.ends_with("mc")
        || name.ends_with("ph")
        || name.starts_with("thumb")
        || [
            "lunate",
            "scaphoid",
            "pisiform",
            "triquetrum",
            "capitate",
            "trapezium",
            "trapezoid",
            "hamate",
        ]
        .contains(&name);
    if name == "thorax" {
        5000
    } else if hand {
        240
    } else {
        1500
    }
}

/// Largest deviation the simplifier may introduce, relative to the mesh
/// extent: generous, so the triangle target decides.
const TARGET_ERROR: f32 = 0.05;

fn read(path: &Path) -> Result<(Vec<[f32; 3]>, Vec<u32>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let stl = stl_io::read_stl(&mut std::io::Cursor::new(bytes))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let vertices = stl.vertices.iter().map(|v| [v[0], v[1], v[2]]).collect();
    let indices = stl
        .faces
        .iter()
        .flat_map(|f| f.vertices.map(|i| i as u32))
        .collect();
    Ok((vertices, indices))
}

fn simplify(vertices: &[[f32; 3]], indices: &[u32], target: usize) -> Vec<u32> {
    if indices.len() / 3 <= target {
        return indices.to_vec();
    }
    meshopt::simplify_decoder(
        indices,
        vertices,
        target * 3,
        TARGET_ERROR,
        meshopt::SimplifyOptions::None,
        None,
    )
}

fn triangles(vertices: &[[f32; 3]], indices: &[u32]) -> Vec<stl_io::Triangle> {
    indices
        .chunks_exact(3)
        .map(|t| {
            let p = [0, 1, 2].map(|k| glam::Vec3::from(vertices[t[k] as usize]));
            let n = (p[1] - p[0])
                .cross(p[2] - p[0])
                .try_normalize()
                .unwrap_or(glam::Vec3::Y);
            stl_io::Triangle {
                normal: stl_io::Normal::new(n.to_array()),
                vertices: p.map(|v| stl_io::Vertex::new(v.to_array())),
            }
        })
        .collect()
}

/// The mesh as VTK XML PolyData: points and polygons as zlib-compressed
/// base64 binary (the form OpenSim's geometry files take).
fn vtp(vertices: &[[f32; 3]], indices: &[u32]) -> String {
    use base64::Engine;
    use std::io::Write;
    // VTK's compressed layout: a header [blocks, block size, last block
    // size, compressed sizes...] (UInt32 here), base64 of its own, then the
    // base64 of the compressed blocks (one block per array here).
    let encode = |raw: &[u8]| {
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
        z.write_all(raw).expect("in-memory write");
        let packed = z.finish().expect("in-memory write");
        let header: Vec<u8> = [
            1u32,
            raw.len() as u32,
            raw.len() as u32,
            packed.len() as u32,
        ]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
        let b64 = base64::engine::general_purpose::STANDARD;
        format!("{}{}", b64.encode(header), b64.encode(packed))
    };
    let points: Vec<u8> = vertices
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let connectivity: Vec<u8> = indices.iter().flat_map(|v| v.to_le_bytes()).collect();
    let offsets: Vec<u8> = (1..=indices.len() as u32 / 3)
        .flat_map(|k| (3 * k).to_le_bytes())
        .collect();
    format!(
        r#"<?xml version="1.0"?>
<!-- Decimated humerus of MyoSuite (Apache-2.0), written by examples/decimate_meshes.rs -->
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt32" compressor="vtkZLibDataCompressor">
  <PolyData>
    <Piece NumberOfPoints="{}" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="{}">
      <Points>
        <DataArray type="Float32" NumberOfComponents="3" format="binary">{}</DataArray>
      </Points>
      <Polys>
        <DataArray type="UInt32" Name="connectivity" format="binary">{}</DataArray>
        <DataArray type="UInt32" Name="offsets" format="binary">{}</DataArray>
      </Polys>
    </Piece>
  </PolyData>
</VTKFile>
"#,
        vertices.len(),
        indices.len() / 3,
        encode(&points),
        encode(&connectivity),
        encode(&offsets),
    )
}

/// Drops the vertices no triangle uses.
fn compact(vertices: &[[f32; 3]], indices: &[u32]) -> (Vec<[f32; 3]>, Vec<u32>) {
    let mut map = vec![u32::MAX; vertices.len()];
    let mut out = Vec::new();
    let idx = indices
        .iter()
        .map(|&i| {
            let slot = &mut map[i as usize];
            if *slot == u32::MAX {
                *slot = out.len() as u32;
                out.push(vertices[i as usize]);
            }
            *slot
        })
        .collect();
    (out, idx)
}

fn main() -> Result<(), String> {
    let src = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/data/mjcf/meshes"));
    let out = PathBuf::from("assets/meshes");
    std::fs::create_dir_all(&out).map_err(|e| e.to_string())?;
    let mut names: Vec<PathBuf> = std::fs::read_dir(&src)
        .map_err(|e| format!("{}: {e}", src.display()))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "stl"))
        .collect();
    names.sort();
    let mut total = 0u64;
    for path in &names {
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .ok_or("bad mesh name")?;
        let (vertices, indices) = read(path)?;
        let simplified = simplify(&vertices, &indices, target_triangles(stem));
        let (v, i) = compact(&vertices, &simplified);
        let tris = triangles(&v, &i);
        let mut bytes = Vec::new();
        stl_io::write_stl(&mut bytes, tris.iter()).map_err(|e| e.to_string())?;
        let file = out.join(format!("{stem}.stl"));
        std::fs::write(&file, &bytes).map_err(|e| format!("{}: {e}", file.display()))?;
        total += bytes.len() as u64;
        println!(
            "{stem:>14}: {:>6} -> {:>5} triangles, {:>7} bytes",
            indices.len() / 3,
            i.len() / 3,
            bytes.len()
        );
        if stem == "humerus" {
            let fixture = PathBuf::from("tests/fixtures/opensim/Geometry/humerus.vtp");
            if let Some(dir) = fixture.parent() {
                std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
            }
            std::fs::write(&fixture, vtp(&v, &i)).map_err(|e| e.to_string())?;
        }
    }
    println!("{} meshes, {total} bytes in {}", names.len(), out.display());
    Ok(())
}
