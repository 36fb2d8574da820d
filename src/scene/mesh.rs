//! Indexed triangle meshes as plain data.

use glam::{Mat3, Mat4, Vec3};

use super::Bounds;

/// An indexed triangle mesh in its own frame \[m\]. Triangles wind
/// counter-clockwise seen from outside; `normals[i]` belongs to
/// `positions[i]` and has unit length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions \[m\].
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    /// Three indices per triangle into `positions`.
    pub indices: Vec<u32>,
}

/// What is wrong with a mesh.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// Positions and normals differ in count.
    #[error("mesh has {positions} positions but {normals} normals")]
    NormalCount { positions: usize, normals: usize },
    /// The index count is not a multiple of three.
    #[error("mesh index count {0} is not a multiple of 3")]
    IndexCount(usize),
    /// An index points past the vertices.
    #[error("mesh index {index} at position {at} is out of range ({vertices} vertices)")]
    IndexOutOfRange {
        at: usize,
        index: u32,
        vertices: usize,
    },
    /// A vertex is NaN or infinite.
    #[error("mesh vertex {0} is not finite")]
    NotFinite(usize),
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Checks the invariants the renderer relies on.
    pub fn validate(&self) -> Result<(), MeshError> {
        if self.positions.len() != self.normals.len() {
            return Err(MeshError::NormalCount {
                positions: self.positions.len(),
                normals: self.normals.len(),
            });
        }
        if !self.indices.len().is_multiple_of(3) {
            return Err(MeshError::IndexCount(self.indices.len()));
        }
        if let Some(at) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NotFinite(at));
        }
        let n = self.positions.len();
        if let Some((at, &index)) = self
            .indices
            .iter()
            .enumerate()
            .find(|(_, &i)| i as usize >= n)
        {
            return Err(MeshError::IndexOutOfRange {
                at,
                index,
                vertices: n,
            });
        }
        Ok(())
    }

    /// Box around the vertices in the mesh frame.
    pub fn bounds(&self) -> Bounds {
        let mut b = Bounds::EMPTY;
        for &p in &self.positions {
            b.include(p);
        }
        b
    }

    /// Appends `other` placed by `transform` (normals follow the inverse
    /// transpose, so non-uniform scaling keeps them perpendicular).
    pub fn append_transformed(&mut self, other: &Mesh, transform: Mat4) {
        let base = self.positions.len() as u32;
        let normal_matrix = Mat3::from_mat4(transform).inverse().transpose();
        self.positions.extend(
            other
                .positions
                .iter()
                .map(|&p| transform.transform_point3(p)),
        );
        self.normals.extend(
            other
                .normals
                .iter()
                .map(|&n| (normal_matrix * n).normalize_or_zero()),
        );
        // A mirroring transform flips the winding; keep triangles facing out.
        let flip = transform.determinant() < 0.0;
        for tri in other.indices.chunks_exact(3) {
            if flip {
                self.indices
                    .extend_from_slice(&[base + tri[0], base + tri[2], base + tri[1]]);
            } else {
                self.indices
                    .extend_from_slice(&[base + tri[0], base + tri[1], base + tri[2]]);
            }
        }
    }

    /// Appends `other` as it is.
    pub fn append(&mut self, other: &Mesh) {
        self.append_transformed(other, Mat4::IDENTITY);
    }

    /// Replaces the normals by area-weighted averages of the adjacent face
    /// normals (smooth shading over shared vertices).
    pub fn recompute_normals(&mut self) {
        let mut acc = vec![Vec3::ZERO; self.positions.len()];
        for tri in self.indices.chunks_exact(3) {
            let (Some(&a), Some(&b), Some(&c)) = (
                self.positions.get(tri[0] as usize),
                self.positions.get(tri[1] as usize),
                self.positions.get(tri[2] as usize),
            ) else {
                continue;
            };
            let n = (b - a).cross(c - a);
            for &i in tri {
                if let Some(slot) = acc.get_mut(i as usize) {
                    *slot += n;
                }
            }
        }
        self.normals = acc
            .into_iter()
            .map(|n| n.try_normalize().unwrap_or(Vec3::Y))
            .collect();
    }

    /// Adds one triangle with its own three vertices and the face normal
    /// (flat shading).
    pub fn push_flat_triangle(&mut self, a: Vec3, b: Vec3, c: Vec3) {
        let n = (b - a).cross(c - a).try_normalize().unwrap_or(Vec3::Y);
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&[a, b, c]);
        self.normals.extend_from_slice(&[n, n, n]);
        self.indices.extend_from_slice(&[base, base + 1, base + 2]);
    }

    /// Number of triangles whose winding (counter-clockwise = front) faces
    /// away from their vertex normals; such triangles would be culled when
    /// seen from outside. Degenerate triangles are not counted.
    pub fn inverted_triangles(&self) -> usize {
        self.indices
            .chunks_exact(3)
            .filter(|tri| {
                let p = |k: usize| self.positions.get(tri[k] as usize).copied();
                let n = |k: usize| self.normals.get(tri[k] as usize).copied();
                let (Some(a), Some(b), Some(c)) = (p(0), p(1), p(2)) else {
                    return false;
                };
                let (Some(na), Some(nb), Some(nc)) = (n(0), n(1), n(2)) else {
                    return false;
                };
                let face = (b - a).cross(c - a);
                // Area small against the edges: degenerate (pole slivers).
                let scale = (b - a).length_squared() * (c - a).length_squared();
                face.length_squared() > 1e-10 * scale && face.dot(na + nb + nc) < 0.0
            })
            .count()
    }

    /// Signed volume enclosed by the triangles [m^3]; positive when the
    /// mesh is closed and its triangles face outwards.
    pub fn signed_volume(&self) -> f32 {
        self.indices
            .chunks_exact(3)
            .filter_map(|tri| {
                let a = *self.positions.get(tri[0] as usize)?;
                let b = *self.positions.get(tri[1] as usize)?;
                let c = *self.positions.get(tri[2] as usize)?;
                Some(a.dot(b.cross(c)) / 6.0)
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mesh with an index past its vertices is rejected with the position
    /// of the bad index.
    #[test]
    fn validate_reports_out_of_range_index() {
        let mut m = Mesh::default();
        m.push_flat_triangle(Vec3::ZERO, Vec3::X, Vec3::Y);
        m.indices.extend_from_slice(&[0, 1, 7]);
        assert_eq!(
            m.validate(),
            Err(MeshError::IndexOutOfRange {
                at: 5,
                index: 7,
                vertices: 3
            })
        );
    }

    /// Mirroring a closed mesh keeps its volume positive, i.e. the winding
    /// is flipped back so triangles still face outwards.
    #[test]
    fn mirrored_append_keeps_outward_winding() {
        let cube = crate::scene::shapes::box_mesh(Vec3::splat(0.5));
        let v = cube.signed_volume();
        assert!((v - 1.0).abs() < 1e-5, "unit cube volume {v}");
        let mut m = Mesh::default();
        m.append_transformed(&cube, Mat4::from_scale(Vec3::new(-1.0, 2.0, 1.0)));
        let v2 = m.signed_volume();
        assert!((v2 - 2.0).abs() < 1e-5, "mirrored, stretched volume {v2}");
    }
}
