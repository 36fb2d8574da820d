//! Bone-like shapes, built from the lathe and tube generators.
//!
//! They are stylised: recognisable at a glance and proportioned to the
//! segment they stand for, not anatomical meshes. Every shape is given in
//! metres in its own frame, documented per function; the scene builder
//! places it with the segment's pose.

use std::f32::consts::{PI, TAU};

use glam::{Mat4, Quat, Vec2, Vec3};

use super::{box_mesh, capsule, lathe, sphere, tube, TubeEnds};
use crate::scene::Mesh;

/// Dimensions of a long bone (humerus, radius, femur, ...).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LongBoneParams {
    /// Distance between the two joint centres \[m\].
    pub length_m: f32,
    /// Radius of the shaft at its waist \[m\].
    pub shaft_radius_m: f32,
    /// Radius of the rounded end at y = 0 \[m\].
    pub proximal_radius_m: f32,
    /// Radius of the rounded end at y = length \[m\].
    pub distal_radius_m: f32,
    /// Cross-section depth along X relative to its width along Z (1 = round).
    pub depth_ratio: f32,
    /// Facets around the axis.
    pub slices: u32,
}

impl Default for LongBoneParams {
    fn default() -> Self {
        Self {
            length_m: 0.3,
            shaft_radius_m: 0.011,
            proximal_radius_m: 0.024,
            distal_radius_m: 0.02,
            depth_ratio: 0.85,
            slices: 32,
        }
    }
}

impl LongBoneParams {
    /// Proportions of a typical long bone for a given length: shaft about
    /// 4 % of the length, ends about 8 %.
    pub fn for_length(length_m: f32) -> Self {
        Self {
            length_m,
            shaft_radius_m: 0.038 * length_m,
            proximal_radius_m: 0.08 * length_m,
            distal_radius_m: 0.07 * length_m,
            ..Self::default()
        }
    }
}

/// A long bone along +Y from the joint centre at y = 0 to the one at
/// y = length: a waisted shaft flaring into rounded ends. The ends stop a
/// little short of the joint centres so neighbouring bones do not merge.
pub fn long_bone(p: &LongBoneParams) -> Mesh {
    let len = p.length_m.max(1e-4);
    // Keep the ends from overlapping on short bones.
    let fit = (0.42 * len / p.proximal_radius_m.max(p.distal_radius_m).max(1e-6)).min(1.0);
    let r0 = p.proximal_radius_m * fit;
    let r1 = p.distal_radius_m * fit;
    let rs = p.shaft_radius_m.min(r0).min(r1).max(1e-5);
    let gap = 0.04 * len;
    let y0 = gap + r0; // centre of the proximal end
    let y1 = len - gap - r1; // centre of the distal end
    let mut profile = Vec::new();
    let cap = 10;
    for k in 0..=cap {
        let phi = 0.5 * PI * k as f32 / cap as f32;
        profile.push(Vec2::new(y0 - r0 * phi.cos(), r0 * phi.sin()));
    }
    // Shaft between the ends: flares near each end, slight waist mid-shaft.
    let steps = 24;
    for k in 1..steps {
        let t = k as f32 / steps as f32;
        let y = y0 + (y1 - y0) * t;
        let flare0 = (1.0 - (t / 0.3).min(1.0)).powi(2);
        let flare1 = (1.0 - ((1.0 - t) / 0.3).min(1.0)).powi(2);
        let r = rs + (r0 - rs) * flare0 + (r1 - rs) * flare1;
        profile.push(Vec2::new(y, r));
    }
    for k in 0..=cap {
        let phi = 0.5 * PI * k as f32 / cap as f32;
        profile.push(Vec2::new(y1 + r1 * phi.sin(), r1 * phi.cos()));
    }
    lathe(&profile, p.slices, Vec2::new(p.depth_ratio, 1.0))
}

/// Dimensions of a ribcage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThoraxParams {
    /// Height of the cage from the top ring to the bottom ring \[m\].
    pub height_m: f32,
    /// Widest side-to-side extent \[m\].
    pub width_m: f32,
    /// Widest front-to-back extent \[m\].
    pub depth_m: f32,
    /// Number of rib rings.
    pub ribs: u32,
}

impl Default for ThoraxParams {
    fn default() -> Self {
        Self {
            height_m: 0.30,
            width_m: 0.28,
            depth_m: 0.20,
            ribs: 11,
        }
    }
}

/// A ribcage: elliptical rib rings widening downwards like a barrel, their
/// front ends lower than their back ends, a spine column behind and a
/// sternum in front. Frame: origin at the centre of the top ring, cage
/// from y = 0 down to y = -height, +X anterior, +Z lateral.
pub fn thorax(p: &ThoraxParams) -> Mesh {
    let mut mesh = Mesh::default();
    let ribs = p.ribs.max(2);
    let rib_r = 0.018 * p.height_m;
    for k in 0..ribs {
        let t = (k as f32 + 0.5) / ribs as f32;
        let y_back = -p.height_m * t * 0.9;
        // Barrel profile: narrow at the top, widest two thirds down.
        let bulge = (PI * (0.2 + 0.65 * t)).sin().powf(0.6);
        let a = 0.5 * p.width_m * bulge;
        let b = 0.5 * p.depth_m * (0.75 + 0.25 * bulge);
        let drop = 0.35 * p.height_m / ribs as f32 * 2.0;
        let n = 64;
        let pts: Vec<Vec3> = (0..n)
            .map(|i| {
                let th = TAU * i as f32 / n as f32;
                let (s, c) = th.sin_cos();
                // c = 1 at the front (+X); the front is lower by `drop`.
                Vec3::new(b * c, y_back - drop * 0.5 * (1.0 + c), a * s)
            })
            .collect();
        mesh.append(&tube(&pts, &vec![rib_r; n], 12, TubeEnds::Closed));
    }
    let spine_r = 0.07 * p.width_m;
    let spine = capsule(p.height_m * 0.9, spine_r, 20, 6);
    mesh.append_transformed(
        &spine,
        Mat4::from_translation(Vec3::new(-0.5 * p.depth_m * 0.85, -p.height_m * 0.92, 0.0)),
    );
    // Sternum: a flat bar, thin front to back.
    let sternum = capsule(0.45 * p.height_m, 2.2 * rib_r, 16, 6);
    mesh.append_transformed(
        &sternum,
        Mat4::from_translation(Vec3::new(0.5 * p.depth_m * 0.95, -0.6 * p.height_m, 0.0))
            * Mat4::from_scale(Vec3::new(0.4, 1.0, 1.0)),
    );
    mesh
}

/// Dimensions of a pelvis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PelvisParams {
    /// Distance between the outer rims of the iliac wings \[m\].
    pub width_m: f32,
    /// From the pubic ring to the top of the wings \[m\].
    pub height_m: f32,
    /// Front-to-back extent \[m\].
    pub depth_m: f32,
}

impl Default for PelvisParams {
    fn default() -> Self {
        Self {
            width_m: 0.28,
            height_m: 0.2,
            depth_m: 0.16,
        }
    }
}

/// A pelvis: two flared iliac wings, a sacrum wedge behind and a pubic ring
/// in front. Frame: origin between the hip joints, +Y up, +X anterior,
/// +Z lateral.
pub fn pelvis(p: &PelvisParams) -> Mesh {
    let mut mesh = Mesh::default();
    let ball = sphere(32, 16);
    for side in [-1.0f32, 1.0] {
        // Wing: a flattened ellipsoid tilted outwards and forwards.
        let wing = Mat4::from_translation(Vec3::new(
            -0.05 * p.depth_m,
            0.45 * p.height_m,
            side * 0.3 * p.width_m,
        )) * Mat4::from_quat(
            Quat::from_rotation_x(side * 0.45) * Quat::from_rotation_y(side * 0.35),
        ) * Mat4::from_scale(Vec3::new(
            0.36 * p.depth_m,
            0.32 * p.height_m,
            0.06 * p.width_m,
        ));
        mesh.append_transformed(&ball, wing);
        // Acetabulum rim around the hip joint.
        mesh.append_transformed(
            &ball,
            Mat4::from_translation(Vec3::new(0.0, 0.0, side * 0.33 * p.width_m))
                * Mat4::from_scale(Vec3::splat(0.09 * p.width_m)),
        );
    }
    // Sacrum: a wedge-shaped ellipsoid behind.
    mesh.append_transformed(
        &ball,
        Mat4::from_translation(Vec3::new(-0.38 * p.depth_m, 0.35 * p.height_m, 0.0))
            * Mat4::from_rotation_z(-0.35)
            * Mat4::from_scale(Vec3::new(
                0.1 * p.depth_m,
                0.32 * p.height_m,
                0.16 * p.width_m,
            )),
    );
    // Pubic ring: tube through both hip sockets and the symphysis.
    let n = 48;
    let pts: Vec<Vec3> = (0..n)
        .map(|i| {
            let th = TAU * i as f32 / n as f32;
            let (s, c) = th.sin_cos();
            Vec3::new(
                0.1 * p.depth_m + 0.32 * p.depth_m * c,
                -0.12 * p.height_m + 0.08 * p.height_m * c,
                0.3 * p.width_m * s,
            )
        })
        .collect();
    mesh.append(&tube(
        &pts,
        &vec![0.035 * p.height_m; n],
        12,
        TubeEnds::Closed,
    ));
    mesh
}

/// Dimensions of a vertebra.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VertebraParams {
    /// Half width of the vertebral body side to side \[m\].
    pub body_radius_m: f32,
    /// Height of the vertebral body \[m\].
    pub body_height_m: f32,
}

impl Default for VertebraParams {
    fn default() -> Self {
        Self {
            body_radius_m: 0.022,
            body_height_m: 0.026,
        }
    }
}

/// A vertebra: a rounded cylindrical body with a spinous process pointing
/// backwards and down and two transverse processes. Frame: origin at the
/// centre of the body, +Y up, +X anterior, +Z lateral.
pub fn vertebra(p: &VertebraParams) -> Mesh {
    let r = p.body_radius_m;
    let h = p.body_height_m;
    let e = 0.2 * h.min(r);
    let mut profile = Vec::new();
    let cap = 5;
    for k in 0..=cap {
        let phi = 0.5 * PI * k as f32 / cap as f32;
        profile.push(Vec2::new(
            -0.5 * h + e - e * phi.cos(),
            (r - e) + e * phi.sin(),
        ));
    }
    for k in 0..=cap {
        let phi = 0.5 * PI * k as f32 / cap as f32;
        profile.push(Vec2::new(
            0.5 * h - e + e * phi.sin(),
            (r - e) + e * phi.cos(),
        ));
    }
    // Close the end plates with the poles.
    profile.insert(0, Vec2::new(-0.5 * h, 0.0));
    profile.push(Vec2::new(0.5 * h, 0.0));
    let mut mesh = lathe(&profile, 24, Vec2::new(0.8, 1.0));
    let spine_len = 1.6 * r;
    let process_r = 0.18 * h;
    // Spinous process: backwards (-X), tilted down.
    mesh.append_transformed(
        &capsule(spine_len, process_r, 12, 4),
        Mat4::from_translation(Vec3::new(-0.9 * r, 0.0, 0.0))
            * Mat4::from_rotation_z(PI * 0.5 + 0.45),
    );
    for side in [-1.0f32, 1.0] {
        mesh.append_transformed(
            &capsule(1.2 * r, 0.8 * process_r, 12, 4),
            Mat4::from_translation(Vec3::new(-0.9 * r, 0.1 * h, side * 0.4 * r))
                * Mat4::from_rotation_x(side * (PI * 0.5 - 0.3)),
        );
    }
    mesh
}

/// Dimensions of a scapula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScapulaParams {
    /// From the glenoid level to the inferior angle \[m\].
    pub height_m: f32,
    /// From the glenoid to the medial border \[m\].
    pub width_m: f32,
    /// Plate thickness \[m\].
    pub thickness_m: f32,
}

impl Default for ScapulaParams {
    fn default() -> Self {
        Self {
            height_m: 0.15,
            width_m: 0.1,
            thickness_m: 0.008,
        }
    }
}

/// A scapula: a flat triangular plate (glenoid, superior angle, inferior
/// angle) with a spine ridge on its back. Frame: origin at the glenoid,
/// plate in the Y-Z plane extending medially (-Z) and down (-Y), its back
/// facing -X.
pub fn scapula(p: &ScapulaParams) -> Mesh {
    let glenoid = Vec3::ZERO;
    let superior = Vec3::new(0.0, 0.05 * p.height_m, -p.width_m);
    let inferior = Vec3::new(0.0, -p.height_m, -0.75 * p.width_m);
    let half = Vec3::new(0.5 * p.thickness_m, 0.0, 0.0);
    let corners = [glenoid, superior, inferior];
    let mut mesh = Mesh::default();
    // Front (+X) and back (-X) faces.
    mesh.push_flat_triangle(corners[0] + half, corners[2] + half, corners[1] + half);
    mesh.push_flat_triangle(corners[0] - half, corners[1] - half, corners[2] - half);
    // Side walls.
    for i in 0..3 {
        let a = corners[i];
        let b = corners[(i + 1) % 3];
        mesh.push_flat_triangle(a - half, a + half, b + half);
        mesh.push_flat_triangle(a - half, b + half, b - half);
    }
    // Spine of the scapula: a ridge from near the glenoid to the medial
    // border, on the back.
    let start = Vec3::new(-p.thickness_m, 0.02 * p.height_m, -0.1 * p.width_m);
    let end = Vec3::new(-p.thickness_m, -0.2 * p.height_m, -0.95 * p.width_m);
    let pts: Vec<Vec3> = (0..=8)
        .map(|i| {
            let t = i as f32 / 8.0;
            start.lerp(end, t) + Vec3::new(-0.15 * p.width_m * (PI * t).sin() * 0.3, 0.0, 0.0)
        })
        .collect();
    let radii: Vec<f32> = (0..=8)
        .map(|i| p.thickness_m * (1.2 - 0.6 * i as f32 / 8.0))
        .collect();
    mesh.append(&tube(&pts, &radii, 10, TubeEnds::Rounded));
    // Glenoid fossa: a flattened disc-like knob at the origin.
    mesh.append_transformed(
        &sphere(16, 8),
        Mat4::from_scale(Vec3::new(
            1.5 * p.thickness_m,
            0.16 * p.height_m,
            0.1 * p.width_m,
        )),
    );
    mesh
}

/// Dimensions of a clavicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClavicleParams {
    /// From the sternal to the acromial end \[m\].
    pub length_m: f32,
    /// Rod radius \[m\].
    pub radius_m: f32,
}

impl Default for ClavicleParams {
    fn default() -> Self {
        Self {
            length_m: 0.15,
            radius_m: 0.007,
        }
    }
}

/// A clavicle: an S-curved rod, convex to the front over its medial two
/// thirds and concave over the lateral third. Frame: origin at the sternal
/// end, rod along +Z to the acromial end at z = length, curving in X.
pub fn clavicle(p: &ClavicleParams) -> Mesh {
    let n = 24;
    let pts: Vec<Vec3> = (0..=n)
        .map(|i| {
            let t = i as f32 / n as f32;
            Vec3::new(
                0.08 * p.length_m * (1.5 * PI * t).sin(),
                0.0,
                p.length_m * t,
            )
        })
        .collect();
    let radii: Vec<f32> = (0..=n)
        .map(|i| {
            let t = i as f32 / n as f32;
            // Thicker at the sternal end, flatter laterally.
            p.radius_m * (1.25 - 0.4 * t)
        })
        .collect();
    tube(&pts, &radii, 14, TubeEnds::Rounded)
}

/// Dimensions of a hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandParams {
    /// From the wrist to the finger tips \[m\].
    pub length_m: f32,
    /// Palm width \[m\].
    pub width_m: f32,
}

impl Default for HandParams {
    fn default() -> Self {
        Self {
            length_m: 0.19,
            width_m: 0.085,
        }
    }
}

/// A hand: a flat palm with four finger rods and an angled thumb. Frame:
/// origin at the wrist, fingers along -Y, palm facing +X, thumb towards +Z.
pub fn hand(p: &HandParams) -> Mesh {
    let mut mesh = Mesh::default();
    let palm_len = 0.45 * p.length_m;
    let thick = 0.28 * p.width_m;
    // Palm: a rounded slab (ellipsoid-capped box).
    mesh.append_transformed(
        &sphere(24, 12),
        Mat4::from_translation(Vec3::new(0.0, -0.5 * palm_len, 0.0))
            * Mat4::from_scale(Vec3::new(0.5 * thick, 0.55 * palm_len, 0.5 * p.width_m)),
    );
    mesh.append_transformed(
        &box_mesh(Vec3::new(0.4 * thick, 0.35 * palm_len, 0.42 * p.width_m)),
        Mat4::from_translation(Vec3::new(0.0, -0.55 * palm_len, 0.0)),
    );
    let finger_r = 0.085 * p.width_m;
    let lengths = [0.47, 0.53, 0.5, 0.4];
    for (k, &rel) in lengths.iter().enumerate() {
        let z = (k as f32 - 1.5) / 1.5 * 0.36 * p.width_m;
        let len = rel * p.length_m;
        // Fingers hang along -Y: rotate the +Y capsule by 180 degrees.
        mesh.append_transformed(
            &capsule(len, finger_r, 12, 4),
            Mat4::from_translation(Vec3::new(0.1 * thick, -0.9 * palm_len, -z))
                * Mat4::from_rotation_z(PI - 0.08),
        );
    }
    // Thumb: from the lateral base of the palm, angled outwards and forwards.
    mesh.append_transformed(
        &capsule(0.33 * p.length_m, 1.15 * finger_r, 12, 4),
        Mat4::from_translation(Vec3::new(0.2 * thick, -0.2 * palm_len, 0.4 * p.width_m))
            * Mat4::from_quat(Quat::from_rotation_x(PI - 0.6) * Quat::from_rotation_z(-0.3)),
    );
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(mesh: &Mesh, what: &str) -> crate::scene::Bounds {
        mesh.validate().unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(mesh.triangle_count() > 50, "{what}: too few triangles");
        assert!(mesh.signed_volume() > 0.0, "{what}: faces point inwards");
        assert_eq!(
            mesh.inverted_triangles(),
            0,
            "{what}: triangles wound against their normals"
        );
        mesh.bounds()
    }

    /// A long bone spans its joint centres (ends within 5 % of the length
    /// short of them, never past), and is as wide as its larger end.
    #[test]
    fn long_bone_spans_its_joints() {
        let p = LongBoneParams::for_length(0.3);
        let b = check(&long_bone(&p), "long bone");
        assert!(b.min.y >= 0.0 && b.min.y < 0.05 * 0.3, "{b:?}");
        assert!(b.max.y <= 0.3 && b.max.y > 0.95 * 0.3, "{b:?}");
        let width = b.max.z - b.min.z;
        assert!((width - 2.0 * p.proximal_radius_m).abs() < 0.002, "{width}");
    }

    /// A bone shorter than its end radii shrinks its ends instead of
    /// turning inside out.
    #[test]
    fn short_long_bone_keeps_its_length() {
        let p = LongBoneParams {
            length_m: 0.02,
            ..LongBoneParams::default()
        };
        let b = check(&long_bone(&p), "short bone");
        assert!(b.max.y <= 0.02 + 1e-6 && b.min.y >= -1e-6, "{b:?}");
    }

    /// The ribcage fills its stated height and width within 15 %.
    #[test]
    fn thorax_fills_its_dimensions() {
        let p = ThoraxParams::default();
        let b = check(&thorax(&p), "thorax");
        let w = b.max.z - b.min.z;
        assert!((w - p.width_m).abs() < 0.15 * p.width_m, "width {w}");
        let h = b.max.y - b.min.y;
        assert!((h - p.height_m).abs() < 0.15 * p.height_m, "height {h}");
    }

    /// The other bone shapes are valid, closed-ish meshes of the stated size.
    #[test]
    fn other_bones_have_their_stated_size() {
        let pel = PelvisParams::default();
        let b = check(&pelvis(&pel), "pelvis");
        assert!(
            (b.max.z - b.min.z - pel.width_m).abs() < 0.25 * pel.width_m,
            "{b:?}"
        );
        let v = VertebraParams::default();
        let b = check(&vertebra(&v), "vertebra");
        assert!((b.max.y - b.min.y) >= v.body_height_m, "{b:?}");
        let s = ScapulaParams::default();
        let b = check(&scapula(&s), "scapula");
        assert!(
            (b.max.y - b.min.y - 1.05 * s.height_m).abs() < 0.2 * s.height_m,
            "{b:?}"
        );
        let c = ClavicleParams::default();
        let b = check(&clavicle(&c), "clavicle");
        assert!(
            (b.max.z - b.min.z - c.length_m).abs() < 3.0 * c.radius_m,
            "{b:?}"
        );
        let h = HandParams::default();
        let b = check(&hand(&h), "hand");
        assert!(
            (b.max.y - b.min.y - h.length_m).abs() < 0.15 * h.length_m,
            "{b:?}"
        );
    }
}
