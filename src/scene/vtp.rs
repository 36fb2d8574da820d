//! VTK XML PolyData (`.vtp`), the geometry files of OpenSim models: points
//! and polygons or triangle strips, as ASCII or inline base64 binary, with
//! or without zlib compression (`vtkZLibDataCompressor`), either byte order,
//! 32- or 64-bit headers and indices. Polygons are split into triangle
//! fans, strips into their triangles. Point data (normals, texture
//! coordinates) is ignored: normals are recomputed from the triangles.
//!
//! Written here on `roxmltree` (already used for MJCF and OpenSim) rather
//! than with `vtkio`: that crate's last release dates from 2022, it brings
//! its own XML, base64 and compression stack beside ours, and OpenSim's
//! geometry needs only this small subset of the format.

use super::mesh::Mesh;
use base64::Engine;
use glam::Vec3;
use std::io::Read;

/// What can be wrong with a `.vtp` file (the caller adds the path).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VtpError {
    #[error("not XML: {0}")]
    Xml(String),
    #[error("not a VTK PolyData file (root <{0}>)")]
    NotPolyData(String),
    #[error("line {line}: {message}")]
    At { line: u32, message: String },
}

#[derive(Clone, Copy)]
struct Layout {
    big_endian: bool,
    header_bytes: usize,
    zlib: bool,
}

fn at(node: roxmltree::Node, message: impl Into<String>) -> VtpError {
    let line = node.document().text_pos_at(node.range().start).row;
    VtpError::At {
        line,
        message: message.into(),
    }
}

/// Reads the mesh of a `.vtp` text (every `<Piece>` appended).
pub fn read_vtp(text: &str) -> Result<Mesh, VtpError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| VtpError::Xml(e.to_string()))?;
    let root = doc.root_element();
    if root.tag_name().name() != "VTKFile" || root.attribute("type") != Some("PolyData") {
        return Err(VtpError::NotPolyData(root.tag_name().name().to_string()));
    }
    let layout = Layout {
        big_endian: root.attribute("byte_order") == Some("BigEndian"),
        header_bytes: match root.attribute("header_type") {
            None | Some("UInt32") => 4,
            Some("UInt64") => 8,
            Some(other) => return Err(at(root, format!("header_type '{other}' is not supported"))),
        },
        zlib: match root.attribute("compressor") {
            None | Some("") => false,
            Some("vtkZLibDataCompressor") => true,
            Some(other) => {
                return Err(at(
                    root,
                    format!("compressor '{other}' is not supported (only vtkZLibDataCompressor)"),
                ))
            }
        },
    };
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for piece in root.descendants().filter(|n| n.has_tag_name("Piece")) {
        let base = positions.len() as u32;
        let points = piece
            .children()
            .find(|n| n.has_tag_name("Points"))
            .and_then(|p| p.children().find(|n| n.has_tag_name("DataArray")))
            .ok_or_else(|| at(piece, "<Piece> without <Points><DataArray>"))?;
        let xyz = values(points, layout)?;
        if xyz.len() % 3 != 0 {
            return Err(at(points, "point coordinates are not a multiple of 3"));
        }
        let n = xyz.len() / 3;
        positions.extend(
            xyz.chunks_exact(3)
                .map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32)),
        );
        for (tag, strips) in [("Polys", false), ("Strips", true)] {
            let Some(cells) = piece.children().find(|c| c.has_tag_name(tag)) else {
                continue;
            };
            let array = |name: &str| {
                cells
                    .children()
                    .find(|c| c.has_tag_name("DataArray") && c.attribute("Name") == Some(name))
                    .ok_or_else(|| at(cells, format!("<{tag}> without the '{name}' array")))
            };
            let conn = array("connectivity")?;
            let connectivity = values(conn, layout)?;
            let offsets = values(array("offsets")?, layout)?;
            let mut start = 0usize;
            for &end in &offsets {
                let end = end as usize;
                let cell = connectivity
                    .get(start..end)
                    .ok_or_else(|| at(conn, "an offset points past the connectivity"))?;
                let mut ids = Vec::with_capacity(cell.len());
                for &id in cell {
                    if id < 0.0 || id as usize >= n {
                        return Err(at(
                            conn,
                            format!("point index {id} out of range ({n} points)"),
                        ));
                    }
                    ids.push(base + id as u32);
                }
                for k in 2..ids.len() {
                    let tri = if !strips {
                        [ids[0], ids[k - 1], ids[k]]
                    } else if k % 2 == 0 {
                        [ids[k - 2], ids[k - 1], ids[k]]
                    } else {
                        [ids[k - 1], ids[k - 2], ids[k]]
                    };
                    indices.extend_from_slice(&tri);
                }
                start = end;
            }
        }
    }
    if positions.iter().any(|p| !p.is_finite()) {
        return Err(VtpError::At {
            line: 1,
            message: "a point is not finite".into(),
        });
    }
    let mut mesh = Mesh {
        normals: vec![Vec3::Y; positions.len()],
        positions,
        indices,
    };
    mesh.recompute_normals();
    Ok(mesh)
}

/// Size in bytes of one value of a VTK data type.
fn type_size(ty: &str) -> Option<usize> {
    Some(match ty {
        "Int8" | "UInt8" => 1,
        "Int16" | "UInt16" => 2,
        "Int32" | "UInt32" | "Float32" => 4,
        "Int64" | "UInt64" | "Float64" => 8,
        _ => return None,
    })
}

/// The numbers of a `<DataArray>` (as f64: exact for indices below 2^53).
fn values(array: roxmltree::Node, layout: Layout) -> Result<Vec<f64>, VtpError> {
    let ty = array.attribute("type").unwrap_or("Float32");
    let size =
        type_size(ty).ok_or_else(|| at(array, format!("data type '{ty}' is not supported")))?;
    let text = array.text().unwrap_or("");
    match array.attribute("format").unwrap_or("ascii") {
        "ascii" => text
            .split_ascii_whitespace()
            .map(|t| {
                t.parse::<f64>()
                    .map_err(|_| at(array, format!("'{t}' is not a number")))
            })
            .collect(),
        "binary" => {
            let bytes = binary_bytes(array, text, layout)?;
            if bytes.len() % size != 0 {
                return Err(at(array, "binary data is not a whole number of values"));
            }
            Ok(bytes
                .chunks_exact(size)
                .map(|c| decode(c, ty, layout.big_endian))
                .collect())
        }
        other => Err(at(
            array,
            format!("format '{other}' is not supported (ascii and binary are)"),
        )),
    }
}

fn decode(c: &[u8], ty: &str, big: bool) -> f64 {
    let mut b = [0u8; 8];
    b[..c.len()].copy_from_slice(c);
    if big {
        b[..c.len()].reverse();
    }
    let u = u64::from_le_bytes(b);
    match ty {
        "Int8" => u as u8 as i8 as f64,
        "UInt8" => u as u8 as f64,
        "Int16" => u as u16 as i16 as f64,
        "UInt16" => u as u16 as f64,
        "Int32" => u as u32 as i32 as f64,
        "UInt32" => u as u32 as f64,
        "Int64" => u as i64 as f64,
        "UInt64" => u as f64,
        "Float32" => f32::from_bits(u as u32) as f64,
        _ => f64::from_bits(u),
    }
}

fn header_value(bytes: &[u8], layout: Layout) -> usize {
    decode(
        bytes,
        if layout.header_bytes == 8 {
            "UInt64"
        } else {
            "UInt32"
        },
        layout.big_endian,
    ) as usize
}

/// Characters of the base64 encoding of `n` bytes (with padding).
fn b64_len(n: usize) -> usize {
    n.div_ceil(3) * 4
}

/// The raw bytes of an inline binary array: a header (byte count, or the
/// block table when compressed) and the data, base64-encoded either as two
/// runs (VTK's writer) or as one.
fn binary_bytes(array: roxmltree::Node, text: &str, layout: Layout) -> Result<Vec<u8>, VtpError> {
    let b64 = base64::engine::general_purpose::STANDARD;
    let s: String = text.chars().filter(|c| !c.is_ascii_whitespace()).collect();
    let bad = |what: &str| at(array, format!("binary data: {what}"));
    let decode_run = |run: &str| b64.decode(run).map_err(|e| bad(&e.to_string()));
    let hb = layout.header_bytes;
    // Padding before the end means the header is its own run.
    let separate = s.trim_end_matches('=').contains('=');
    if !layout.zlib {
        let (len, data) = if separate {
            let head = decode_run(s.get(..b64_len(hb)).ok_or_else(|| bad("too short"))?)?;
            let data = decode_run(&s[b64_len(hb)..])?;
            (header_value(&head[..hb], layout), data)
        } else {
            let all = decode_run(&s)?;
            let head = all.get(..hb).ok_or_else(|| bad("too short"))?;
            (header_value(head, layout), all[hb..].to_vec())
        };
        return data
            .get(..len)
            .map(<[u8]>::to_vec)
            .ok_or_else(|| bad("shorter than its header says"));
    }
    // Compressed: [blocks, block size, last block size, compressed sizes...].
    let first =
        decode_run(s.get(..b64_len(hb)).ok_or_else(|| bad("too short"))?).or_else(|_| {
            // A joint run: the first characters decode whole groups only.
            decode_run(
                s.get(..4 * hb.div_ceil(3))
                    .ok_or_else(|| bad("too short"))?,
            )
        })?;
    let blocks = header_value(first.get(..hb).ok_or_else(|| bad("too short"))?, layout);
    let head_len = (3 + blocks) * hb;
    let (head, packed) = if separate {
        let split = b64_len(head_len);
        let head = decode_run(s.get(..split).ok_or_else(|| bad("too short"))?)?;
        (head, decode_run(&s[split..])?)
    } else {
        let all = decode_run(&s)?;
        if all.len() < head_len {
            return Err(bad("too short"));
        }
        let packed = all[head_len..].to_vec();
        (all[..head_len].to_vec(), packed)
    };
    let word = |k: usize| header_value(&head[k * hb..(k + 1) * hb], layout);
    let mut out = Vec::with_capacity(word(1) * blocks);
    let mut offset = 0usize;
    for k in 0..blocks {
        let size = word(3 + k);
        let chunk = packed
            .get(offset..offset + size)
            .ok_or_else(|| bad("a compressed block runs past the data"))?;
        flate2::read::ZlibDecoder::new(chunk)
            .read_to_end(&mut out)
            .map_err(|e| bad(&format!("zlib: {e}")))?;
        offset += size;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    /// A unit square split into two triangles, a triangle strip of two
    /// triangles over the same points, and an ASCII layout.
    const SQUARE: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];

    fn file(compressor: &str, points: &str, conn: &str, offs: &str, format: &str) -> String {
        format!(
            r#"<?xml version="1.0"?>
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt32"{compressor}>
<PolyData><Piece NumberOfPoints="4" NumberOfPolys="1">
<Points><DataArray type="Float32" NumberOfComponents="3" format="{format}">{points}</DataArray></Points>
<Polys>
<DataArray type="Int32" Name="connectivity" format="{format}">{conn}</DataArray>
<DataArray type="Int32" Name="offsets" format="{format}">{offs}</DataArray>
</Polys></Piece></PolyData></VTKFile>"#
        )
    }

    fn check_square(m: &Mesh) {
        // One quad -> a fan of two triangles, counter-clockwise seen from +z.
        assert_eq!(m.indices, vec![0, 1, 2, 0, 2, 3]);
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.positions[2], Vec3::new(1.0, 1.0, 0.0));
        assert!(m.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
    }

    fn le<T: Copy>(v: &[T], f: impl Fn(T) -> [u8; 4]) -> Vec<u8> {
        v.iter().flat_map(|&x| f(x)).collect()
    }

    fn raw_arrays() -> [Vec<u8>; 3] {
        let pts: Vec<f32> = SQUARE.iter().flatten().copied().collect();
        [
            le(&pts, f32::to_le_bytes),
            le(&[0i32, 1, 2, 3], i32::to_le_bytes),
            le(&[4i32], i32::to_le_bytes),
        ]
    }

    /// ASCII arrays: the quad becomes two triangles with +z normals.
    #[test]
    fn ascii_quad_is_triangulated() {
        let m = read_vtp(&file(
            "",
            "0 0 0 1 0 0 1 1 0 0 1 0",
            "0 1 2 3",
            "4",
            "ascii",
        ))
        .expect("reads");
        check_square(&m);
    }

    /// Uncompressed base64 binary, header and data in two runs (VTK) and
    /// in one run (other writers).
    #[test]
    fn base64_binary_reads_in_both_run_layouts() {
        let b64 = base64::engine::general_purpose::STANDARD;
        let [p, c, o] = raw_arrays();
        let two = |d: &[u8]| {
            format!(
                "{}{}",
                b64.encode((d.len() as u32).to_le_bytes()),
                b64.encode(d)
            )
        };
        let one = |d: &[u8]| {
            let mut all = (d.len() as u32).to_le_bytes().to_vec();
            all.extend_from_slice(d);
            b64.encode(all)
        };
        check_square(&read_vtp(&file("", &two(&p), &two(&c), &two(&o), "binary")).expect("two"));
        check_square(&read_vtp(&file("", &one(&p), &one(&c), &one(&o), "binary")).expect("one"));
    }

    /// zlib-compressed base64 binary as VTK writes it.
    #[test]
    fn zlib_binary_reads() {
        let b64 = base64::engine::general_purpose::STANDARD;
        let z = |d: &[u8]| {
            let mut e = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
            e.write_all(d).expect("write");
            let packed = e.finish().expect("finish");
            let head = le(
                &[1u32, d.len() as u32, d.len() as u32, packed.len() as u32],
                u32::to_le_bytes,
            );
            format!("{}{}", b64.encode(head), b64.encode(packed))
        };
        let [p, c, o] = raw_arrays();
        let text = file(
            r#" compressor="vtkZLibDataCompressor""#,
            &z(&p),
            &z(&c),
            &z(&o),
            "binary",
        );
        check_square(&read_vtp(&text).expect("zlib"));
    }

    /// A strip 0-1-3-2 gives two triangles that both face +z.
    #[test]
    fn strips_keep_a_consistent_winding() {
        let text = file("", "0 0 0 1 0 0 1 1 0 0 1 0", "", "", "ascii")
            .replace("<Polys>", "<Strips>")
            .replace("</Polys>", "</Strips>")
            .replace(
                r#"Name="connectivity" format="ascii"></DataArray>"#,
                r#"Name="connectivity" format="ascii">0 1 3 2</DataArray>"#,
            )
            .replace(
                r#"Name="offsets" format="ascii"></DataArray>"#,
                r#"Name="offsets" format="ascii">4</DataArray>"#,
            );
        let m = read_vtp(&text).expect("strip");
        assert_eq!(m.triangle_count(), 2);
        assert_eq!(m.inverted_triangles(), 0);
        assert!(m.normals.iter().all(|n| n.z > 0.99));
    }

    /// An index past the points is an error with the line of its array.
    #[test]
    fn bad_index_names_the_line() {
        let err = read_vtp(&file("", "0 0 0 1 0 0 1 1 0 0 1 0", "0 1 9", "3", "ascii"))
            .expect_err("bad index");
        assert!(
            matches!(&err, VtpError::At { line: 6, message } if message.contains("out of range")),
            "{err}"
        );
    }
}
