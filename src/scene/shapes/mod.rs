//! Procedural meshes: primitives (sphere, cylinder, capsule, cone, box),
//! the two generators the bone shapes are made of (a lathe that revolves a
//! profile about +Y and a tube swept along a curve), and the bone shapes in
//! [`bones`].
//!
//! Hand-written because the shapes are simple and need exact control of
//! frames and dimensions; a mesh-generation crate would add a dependency for
//! a few hundred lines.

pub mod bones;

use std::f32::consts::{PI, TAU};

use glam::{Mat4, Vec2, Vec3};

use super::Mesh;

/// Revolves `profile` — points `(y, r)` from the bottom pole to the top pole,
/// radius `r` >= 0 — about the +Y axis with `slices` steps around. The cross
/// section is an ellipse with semi-axes `r * radial_scale.x` along X and
/// `r * radial_scale.y` along Z. Normals come from the profile's tangent, so
/// the surface is smooth along the profile.
pub fn lathe(profile: &[Vec2], slices: u32, radial_scale: Vec2) -> Mesh {
    let slices = slices.max(3);
    let n = profile.len();
    let mut mesh = Mesh::default();
    if n < 2 {
        return mesh;
    }
    for (i, &p) in profile.iter().enumerate() {
        // Radii that are zero up to rounding sit exactly on the axis, so
        // pole triangles are exactly degenerate.
        let p = if p.y.abs() <= 1e-6 {
            Vec2::new(p.x, 0.0)
        } else {
            p
        };
        // Tangent of the profile by central differences in (r, y).
        let prev = profile[i.saturating_sub(1)];
        let next = profile[(i + 1).min(n - 1)];
        let (dy, dr) = (next.x - prev.x, next.y - prev.y);
        let mut nr = dy;
        let mut ny = -dr;
        if p.y <= 0.0 {
            // Pole: the normal points along the axis, away from the body.
            nr = 0.0;
            ny = if i == 0 { -1.0 } else { 1.0 };
        }
        for j in 0..=slices {
            let theta = TAU * j as f32 / slices as f32;
            let (s, c) = theta.sin_cos();
            mesh.positions.push(Vec3::new(
                p.y * radial_scale.x * c,
                p.x,
                p.y * radial_scale.y * s,
            ));
            let normal = Vec3::new(nr * c / radial_scale.x, ny, nr * s / radial_scale.y);
            mesh.normals
                .push(normal.try_normalize().unwrap_or(Vec3::Y * ny.signum()));
        }
    }
    let row = slices + 1;
    for i in 0..(n as u32 - 1) {
        for j in 0..slices {
            let v00 = i * row + j;
            let v01 = v00 + 1;
            let v10 = v00 + row;
            let v11 = v10 + 1;
            mesh.indices
                .extend_from_slice(&[v00, v10, v01, v01, v10, v11]);
        }
    }
    mesh
}

/// Unit sphere (radius 1) centred at the origin.
pub fn sphere(slices: u32, stacks: u32) -> Mesh {
    let stacks = stacks.max(2);
    let profile: Vec<Vec2> = (0..=stacks)
        .map(|k| {
            let phi = PI * k as f32 / stacks as f32;
            Vec2::new(-phi.cos(), phi.sin())
        })
        .collect();
    lathe(&profile, slices, Vec2::ONE)
}

/// Capsule along +Y: a cylinder of radius `radius` from y = 0 to
/// y = `length` (centres of the end hemispheres), closed by hemispheres.
pub fn capsule(length: f32, radius: f32, slices: u32, cap_stacks: u32) -> Mesh {
    let cap_stacks = cap_stacks.max(1);
    let mut profile = Vec::new();
    for k in 0..=cap_stacks {
        let phi = 0.5 * PI * k as f32 / cap_stacks as f32;
        profile.push(Vec2::new(-radius * phi.cos(), radius * phi.sin()));
    }
    for k in 0..=cap_stacks {
        let phi = 0.5 * PI * k as f32 / cap_stacks as f32;
        profile.push(Vec2::new(length + radius * phi.sin(), radius * phi.cos()));
    }
    lathe(&profile, slices, Vec2::ONE)
}

/// Unit cylinder along +Y: radius 1 from y = 0 to y = 1, with flat caps
/// (own vertices, so the rim stays sharp).
pub fn cylinder(slices: u32) -> Mesh {
    let slices = slices.max(3);
    let mut mesh = lathe(
        &[Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0)],
        slices,
        Vec2::ONE,
    );
    // The lathe of a straight profile has radial normals; add the caps.
    add_disc(&mut mesh, 0.0, 1.0, slices, Facing::Down);
    add_disc(&mut mesh, 1.0, 1.0, slices, Facing::Up);
    mesh
}

/// Unit cylinder along +Y without caps (radius 1, y = 0..1): muscle tube
/// segments, whose ends are covered by spheres.
pub fn open_cylinder(slices: u32) -> Mesh {
    lathe(
        &[Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0)],
        slices.max(3),
        Vec2::ONE,
    )
}

/// Unit cone along +Y: base of radius 1 at y = 0, apex at y = 1, closed by
/// a flat base.
pub fn cone(slices: u32) -> Mesh {
    let slices = slices.max(3);
    let mut mesh = Mesh::default();
    // Side: the slant normal is (1, 1)/sqrt2 in (r, y) for unit height and radius.
    let ny = std::f32::consts::FRAC_1_SQRT_2;
    for j in 0..=slices {
        let theta = TAU * j as f32 / slices as f32;
        let (s, c) = theta.sin_cos();
        let normal = Vec3::new(c * ny, ny, s * ny);
        mesh.positions.push(Vec3::new(c, 0.0, s));
        mesh.normals.push(normal);
        mesh.positions.push(Vec3::Y);
        mesh.normals.push(normal);
    }
    for j in 0..slices {
        let b0 = 2 * j;
        let apex = b0 + 1;
        let b1 = b0 + 2;
        mesh.indices.extend_from_slice(&[b0, apex, b1]);
    }
    add_disc(&mut mesh, 0.0, 1.0, slices, Facing::Down);
    mesh
}

/// Box centred at the origin with the given half extents, flat shaded.
pub fn box_mesh(half: Vec3) -> Mesh {
    let mut mesh = Mesh::default();
    // Each face: normal axis, and two in-plane axes (u, v) with u x v = normal.
    let faces = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y, Vec3::X),
    ];
    for (n, u, v) in faces {
        let base = mesh.positions.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            mesh.positions.push((n + u * su + v * sv) * half);
            mesh.normals.push(n);
        }
        mesh.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    mesh
}

/// Which way a cap disc faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Facing {
    /// +Y.
    Up,
    /// -Y.
    Down,
}

/// A disc of `radius` at height `y` facing `facing`.
fn add_disc(mesh: &mut Mesh, y: f32, radius: f32, slices: u32, facing: Facing) {
    let up = facing == Facing::Up;
    let normal = if up { Vec3::Y } else { Vec3::NEG_Y };
    let center = mesh.positions.len() as u32;
    mesh.positions.push(Vec3::new(0.0, y, 0.0));
    mesh.normals.push(normal);
    for j in 0..=slices {
        let theta = TAU * j as f32 / slices as f32;
        let (s, c) = theta.sin_cos();
        mesh.positions.push(Vec3::new(radius * c, y, radius * s));
        mesh.normals.push(normal);
    }
    for j in 0..slices {
        let a = center + 1 + j;
        let b = a + 1;
        if up {
            mesh.indices.extend_from_slice(&[center, b, a]);
        } else {
            mesh.indices.extend_from_slice(&[center, a, b]);
        }
    }
}

/// How a [`tube`] ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TubeEnds {
    /// Rounded (hemispherical) ends at the first and last point.
    Rounded,
    /// The last point joined back to the first (a ring).
    Closed,
}

/// A tube of circular cross-section swept along `points` with one radius per
/// point. Frames are carried along the curve by parallel transport, so the
/// tube does not twist. An open tube gets rounded (hemispherical) ends; a
/// closed tube joins its last point back to the first.
pub fn tube(points: &[Vec3], radii: &[f32], slices: u32, ends: TubeEnds) -> Mesh {
    let closed = ends == TubeEnds::Closed;
    let mut mesh = Mesh::default();
    let n = points.len().min(radii.len());
    if n < 2 {
        return mesh;
    }
    let slices = slices.max(3);
    let tangent = |i: usize| -> Vec3 {
        let (a, b) = if closed {
            (points[(i + n - 1) % n], points[(i + 1) % n])
        } else {
            (points[i.saturating_sub(1)], points[(i + 1).min(n - 1)])
        };
        (b - a).try_normalize().unwrap_or(Vec3::Y)
    };
    let t0 = tangent(0);
    let mut normal = t0.any_orthonormal_vector();
    let mut frames = Vec::with_capacity(n);
    let mut prev_t = t0;
    for i in 0..n {
        let t = tangent(i);
        // Parallel transport: rotate the previous normal by the rotation that
        // takes the previous tangent to this one.
        let rot = glam::Quat::from_rotation_arc(prev_t, t);
        normal = (rot * normal - t * t.dot(rot * normal))
            .try_normalize()
            .unwrap_or_else(|| t.any_orthonormal_vector());
        frames.push((t, normal, t.cross(normal)));
        prev_t = t;
    }
    for i in 0..n {
        let (_, nrm, bin) = frames[i];
        for j in 0..=slices {
            let theta = TAU * j as f32 / slices as f32;
            let (s, c) = theta.sin_cos();
            let dir = nrm * c + bin * s;
            mesh.positions.push(points[i] + dir * radii[i]);
            mesh.normals.push(dir);
        }
    }
    let row = slices + 1;
    let rings = if closed { n } else { n - 1 };
    for i in 0..rings as u32 {
        let next = (i + 1) % n as u32;
        for j in 0..slices {
            let v00 = i * row + j;
            let v01 = v00 + 1;
            let v10 = next * row + j;
            let v11 = v10 + 1;
            // (t, n, b) is right-handed and dir turns from n to b, so this
            // order faces outwards.
            mesh.indices
                .extend_from_slice(&[v00, v01, v10, v01, v11, v10]);
        }
    }
    if !closed {
        for (i, outward) in [(0usize, -frames[0].0), (n - 1, frames[n - 1].0)] {
            let cap = hemisphere_cap(points[i], outward, frames[i].1, radii[i], slices);
            mesh.append(&cap);
        }
    }
    mesh
}

/// A hemisphere of `radius` centred at `center` bulging towards `axis`;
/// `ref_normal` is any unit vector perpendicular to `axis`.
fn hemisphere_cap(center: Vec3, axis: Vec3, ref_normal: Vec3, radius: f32, slices: u32) -> Mesh {
    let stacks = (slices / 4).max(2);
    let profile: Vec<Vec2> = (0..=stacks)
        .map(|k| {
            let phi = 0.5 * PI * k as f32 / stacks as f32;
            Vec2::new(phi.sin(), phi.cos())
        })
        .collect();
    // The lathe runs from the rim (y = 0, r = 1) to the pole (y = 1, r = 0).
    let cap = lathe(&profile, slices, Vec2::ONE);
    let y = axis.normalize_or_zero();
    let x = ref_normal;
    let z = x.cross(y);
    let frame = Mat4::from_cols(
        x.extend(0.0),
        y.extend(0.0),
        z.extend(0.0),
        center.extend(1.0),
    ) * Mat4::from_scale(Vec3::splat(radius));
    let mut out = Mesh::default();
    out.append_transformed(&cap, frame);
    out
}

/// Transform that maps the unit +Y axis segment (0..1) onto `from`..`to`
/// with the given radius across: the placement of [`cylinder`], [`cone`]
/// and long bones built along +Y. `None` when the segment has no length.
pub fn y_axis_to_segment(from: Vec3, to: Vec3, radius: f32) -> Option<Mat4> {
    let d = to - from;
    let len = d.length();
    if len.is_nan() || len <= 1e-9 || !len.is_finite() {
        return None;
    }
    let rot = glam::Quat::from_rotation_arc(Vec3::Y, d / len);
    Some(Mat4::from_scale_rotation_translation(
        Vec3::new(radius, len, radius),
        rot,
        from,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_valid_closed(mesh: &Mesh, expected_volume: f32, rel_tol: f32, what: &str) {
        mesh.validate().unwrap_or_else(|e| panic!("{what}: {e}"));
        let v = mesh.signed_volume();
        assert!(
            (v - expected_volume).abs() <= rel_tol * expected_volume,
            "{what}: volume {v}, expected {expected_volume} within {rel_tol}"
        );
        assert_eq!(
            mesh.inverted_triangles(),
            0,
            "{what}: triangles wound against their normals"
        );
        for (i, n) in mesh.normals.iter().enumerate() {
            assert!((n.length() - 1.0).abs() < 1e-3, "{what}: normal {i} = {n}");
        }
    }

    /// The tessellated unit sphere encloses 4/3 pi within 2 % (48x24
    /// facets), with triangles facing outwards (positive volume).
    #[test]
    fn sphere_encloses_four_thirds_pi() {
        assert_valid_closed(&sphere(48, 24), 4.0 / 3.0 * PI, 0.02, "sphere");
    }

    /// The unit cylinder encloses pi (radius 1, height 1) within 1 %, and
    /// the open one faces outwards.
    #[test]
    fn cylinder_encloses_pi() {
        assert_valid_closed(&cylinder(64), PI, 0.01, "cylinder");
        assert_eq!(open_cylinder(12).inverted_triangles(), 0);
    }

    /// The unit cone encloses pi/3 within 1 %.
    #[test]
    fn cone_encloses_a_third_of_pi() {
        assert_valid_closed(&cone(64), PI / 3.0, 0.01, "cone");
    }

    /// A capsule encloses a cylinder plus a sphere of its radius within 2 %.
    #[test]
    fn capsule_encloses_cylinder_plus_sphere() {
        let (l, r) = (0.3f32, 0.05f32);
        let expected = PI * r * r * l + 4.0 / 3.0 * PI * r.powi(3);
        assert_valid_closed(&capsule(l, r, 48, 12), expected, 0.02, "capsule");
    }

    /// A straight open tube with rounded ends encloses the capsule volume
    /// within 3 %, i.e. its side and caps face outwards.
    #[test]
    fn straight_tube_encloses_capsule_volume() {
        let (l, r) = (0.4f32, 0.03f32);
        let pts: Vec<Vec3> = (0..=8)
            .map(|i| Vec3::new(0.0, 0.0, l * i as f32 / 8.0))
            .collect();
        let radii = vec![r; pts.len()];
        let expected = PI * r * r * l + 4.0 / 3.0 * PI * r.powi(3);
        assert_valid_closed(
            &tube(&pts, &radii, 48, TubeEnds::Rounded),
            expected,
            0.03,
            "tube",
        );
    }

    /// A closed tube around a circle (a torus) encloses 2 pi^2 R r^2 within 2 %.
    #[test]
    fn closed_tube_is_a_torus() {
        let (big_r, r) = (0.2f32, 0.02f32);
        let pts: Vec<Vec3> = (0..96)
            .map(|i| {
                let t = TAU * i as f32 / 96.0;
                Vec3::new(big_r * t.cos(), 0.0, big_r * t.sin())
            })
            .collect();
        let radii = vec![r; pts.len()];
        let expected = 2.0 * PI * PI * big_r * r * r;
        assert_valid_closed(
            &tube(&pts, &radii, 32, TubeEnds::Closed),
            expected,
            0.02,
            "torus",
        );
    }

    /// The segment placement maps the +Y unit axis onto the given end points.
    #[test]
    fn y_axis_maps_onto_segment_end_points() {
        let (a, b) = (Vec3::new(1.0, 2.0, 3.0), Vec3::new(-1.0, 0.5, 4.0));
        let m = y_axis_to_segment(a, b, 0.1).expect("segment has length");
        assert!(m.transform_point3(Vec3::ZERO).distance(a) < 1e-5);
        assert!(m.transform_point3(Vec3::Y).distance(b) < 1e-5);
        assert!(y_axis_to_segment(a, a, 0.1).is_none());
    }
}
