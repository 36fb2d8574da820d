//! Turning a [`Scene`] into GPU-ready instance and line data (CPU only, so
//! it is testable without a device).
//!
//! Muscles become cylinder instances (one per path segment) plus sphere
//! instances at every path point, so bends look continuous; arrows become a
//! cylinder shaft and a cone head. All colours are converted from sRGB to
//! linear here, because the shaders light in linear space.

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Quat, Vec3};

use crate::scene::shapes::y_axis_to_segment;
use crate::scene::{Grid, Scene};

/// Per-instance data of the mesh pipeline (see `shaders/mesh.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct InstanceRaw {
    /// World from mesh, column-major.
    pub model: [[f32; 4]; 4],
    /// Inverse transpose of the upper 3x3 of `model`, columns padded to 4.
    pub normal: [[f32; 4]; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
    /// x: highlight strength.
    pub params: [f32; 4],
}

impl InstanceRaw {
    /// Instance data of a placement with an sRGB colour.
    pub fn new(model: Mat4, srgb: [f32; 4], highlight: f32) -> Self {
        let n = Mat3::from_mat4(model).inverse().transpose();
        let n = if n.is_finite() { n } else { Mat3::IDENTITY };
        Self {
            model: model.to_cols_array_2d(),
            normal: [
                n.x_axis.extend(0.0).to_array(),
                n.y_axis.extend(0.0).to_array(),
                n.z_axis.extend(0.0).to_array(),
            ],
            color: srgb_to_linear(srgb),
            params: [highlight, 0.0, 0.0, 0.0],
        }
    }
}

/// One vertex of the line pipeline.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct LineVertex {
    /// World position [m].
    pub position: [f32; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// Which mesh a run of instances draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshRef {
    /// `Scene::meshes[i]`.
    Scene(usize),
    /// The renderer's unit sphere.
    Sphere,
    /// The renderer's unit cylinder with caps (arrow shafts).
    Cylinder,
    /// The renderer's open unit cylinder (muscle tube segments).
    Tube,
    /// The renderer's unit cone.
    Cone,
}

/// One draw call: a run of instances of one mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Batch {
    /// Mesh drawn.
    pub mesh: MeshRef,
    /// Index of the first instance in [`DrawList::instances`].
    pub first: u32,
    /// Number of instances.
    pub count: u32,
    /// The instances mirror (negative determinant), which turns their
    /// triangles' winding; they are drawn with the opposite front face so
    /// back-face culling still removes the hidden side.
    pub mirrored: bool,
}

/// Instances grouped by mesh, ready for one upload and one draw per group.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DrawList {
    /// All instances, group after group.
    pub instances: Vec<InstanceRaw>,
    /// Draw calls.
    pub batches: Vec<Batch>,
    /// Grid lines, two vertices per line.
    pub lines: Vec<LineVertex>,
}

/// sRGB (0..1) to linear, per channel; alpha unchanged.
pub fn srgb_to_linear(c: [f32; 4]) -> [f32; 4] {
    let f = |u: f32| {
        let u = u.clamp(0.0, 1.0);
        if u <= 0.04045 {
            u / 12.92
        } else {
            ((u + 0.055) / 1.055).powf(2.4)
        }
    };
    [f(c[0]), f(c[1]), f(c[2]), c[3].clamp(0.0, 1.0)]
}

/// Rim-light strength of highlighted muscles.
const HIGHLIGHT: f32 = 0.9;

impl DrawList {
    /// Builds the draw list of a scene. Instances pointing at a mesh that
    /// does not exist are skipped (and logged), as are degenerate muscle
    /// segments and zero-length arrows.
    pub fn build(scene: &Scene) -> Self {
        let mut list = DrawList::default();
        // Two groups per mesh: as modelled and mirrored.
        let mut per_mesh: Vec<[Vec<InstanceRaw>; 2]> =
            vec![[Vec::new(), Vec::new()]; scene.meshes.len()];
        for (i, inst) in scene.instances.iter().enumerate() {
            let mirrored = usize::from(inst.world_from_mesh.determinant() < 0.0);
            match per_mesh.get_mut(inst.mesh) {
                Some(groups) => {
                    groups[mirrored].push(InstanceRaw::new(inst.world_from_mesh, inst.color, 0.0))
                }
                None => log::warn!(
                    "scene instance {i} refers to mesh {} of {}; skipped",
                    inst.mesh,
                    scene.meshes.len()
                ),
            }
        }
        for (mesh, [plain, mirrored]) in per_mesh.into_iter().enumerate() {
            list.push_batch(MeshRef::Scene(mesh), plain, false);
            list.push_batch(MeshRef::Scene(mesh), mirrored, true);
        }

        let mut spheres = Vec::new();
        let mut tubes = Vec::new();
        let mut cylinders = Vec::new();
        let mut cones = Vec::new();
        for m in &scene.muscles {
            if !(m.radius_m.is_finite() && m.radius_m > 0.0) {
                continue;
            }
            // A highlighted muscle is also drawn a little thicker, so it
            // stands out of a bundle.
            let (highlight, r) = if m.highlighted {
                (HIGHLIGHT, 1.3 * m.radius_m)
            } else {
                (0.0, m.radius_m)
            };
            for p in &m.points_world {
                if p.is_finite() {
                    let model =
                        Mat4::from_scale_rotation_translation(Vec3::splat(r), Quat::IDENTITY, *p);
                    spheres.push(InstanceRaw::new(model, m.color, highlight));
                }
            }
            for w in m.points_world.windows(2) {
                if let Some(model) = y_axis_to_segment(w[0], w[1], r) {
                    tubes.push(InstanceRaw::new(model, m.color, highlight));
                }
            }
        }
        for a in &scene.arrows {
            let len = a.vector_world.length();
            if !(len.is_finite() && len > 1e-6 && a.origin.is_finite()) {
                continue;
            }
            let dir = a.vector_world / len;
            let shaft_r = (0.03 * len).clamp(0.002, 0.02);
            let head_len = (0.3 * len).min(8.0 * shaft_r);
            let head_r = 2.4 * shaft_r;
            let neck = a.origin + dir * (len - head_len);
            if let Some(model) = y_axis_to_segment(a.origin, neck, shaft_r) {
                cylinders.push(InstanceRaw::new(model, a.color, 0.0));
            }
            if let Some(model) = y_axis_to_segment(neck, a.origin + a.vector_world, head_r) {
                cones.push(InstanceRaw::new(model, a.color, 0.0));
            }
        }
        list.push_batch(MeshRef::Sphere, spheres, false);
        list.push_batch(MeshRef::Tube, tubes, false);
        list.push_batch(MeshRef::Cylinder, cylinders, false);
        list.push_batch(MeshRef::Cone, cones, false);
        if let Some(grid) = &scene.grid {
            list.lines = grid_lines(grid);
        }
        list
    }

    fn push_batch(&mut self, mesh: MeshRef, group: Vec<InstanceRaw>, mirrored: bool) {
        if group.is_empty() {
            return;
        }
        let first = self.instances.len() as u32;
        let count = group.len() as u32;
        self.instances.extend(group);
        self.batches.push(Batch {
            mesh,
            first,
            count,
            mirrored,
        });
    }
}

/// Most grid lines on each side of the centre, per direction.
const MAX_GRID_HALF_LINES: i32 = 100;
/// Most pieces one grid line is split into for its fade.
const GRID_PIECES_PER_LINE: i32 = 40;

/// Lines of a grid, split into short pieces whose alpha fades towards the
/// rim so the grid has no hard edge; every `major_every`-th line is
/// stronger.
pub fn grid_lines(grid: &Grid) -> Vec<LineVertex> {
    let mut out = Vec::new();
    let mut spacing = grid.spacing_m;
    let half = 0.5 * grid.size_m;
    if !(spacing.is_finite() && spacing > 0.0 && half.is_finite() && half > 0.0) {
        return out;
    }
    // A grid far larger than its spacing (a model in millimetres) is drawn
    // coarser: each step makes the major lines the minor ones, until at most
    // MAX_GRID_HALF_LINES lines lie on each side of the centre.
    let coarsen = if grid.major_every > 1 {
        grid.major_every as f32
    } else {
        10.0
    };
    while half / spacing > MAX_GRID_HALF_LINES as f32 {
        spacing *= coarsen;
    }
    let n = (half / spacing).floor() as i32;
    let base = srgb_to_linear(grid.color);
    let c = grid.center;
    let (along, across) = (grid.frame.anterior, grid.frame.right());
    // Enough pieces per line for a smooth fade, not one per crossing.
    let pieces = (2 * n).clamp(1, GRID_PIECES_PER_LINE);
    for i in -n..=n {
        let major = grid.major_every > 0 && i.rem_euclid(grid.major_every as i32) == 0;
        let strength = if major { 1.8 } else { 1.0 };
        let offset = i as f32 * spacing;
        for axis in 0..2 {
            for k in 0..pieces {
                let t0 = -half + grid.size_m * k as f32 / pieces as f32;
                let t1 = -half + grid.size_m * (k + 1) as f32 / pieces as f32;
                let point = |t: f32| {
                    if axis == 0 {
                        c + along * t + across * offset
                    } else {
                        c + along * offset + across * t
                    }
                };
                for t in [t0, t1] {
                    let p = point(t);
                    let d = p - c;
                    let r = (d - d.dot(grid.frame.up) * grid.frame.up).length() / half;
                    let fade = (1.0 - r).clamp(0.0, 1.0).powf(0.7);
                    let alpha = (base[3] * strength * fade).clamp(0.0, 1.0);
                    out.push(LineVertex {
                        position: p.to_array(),
                        color: [base[0], base[1], base[2], alpha],
                    });
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{demo, Arrow, ColorMode, MuscleDraw};

    /// A muscle with k points gives k spheres and k-1 tube segments, and
    /// each segment maps its unit axis onto the path segment.
    #[test]
    fn muscle_path_becomes_spheres_and_segment_cylinders() {
        let mut scene = Scene::default();
        let pts = vec![
            Vec3::ZERO,
            Vec3::new(0.0, 0.1, 0.0),
            Vec3::new(0.1, 0.1, 0.0),
        ];
        scene.muscles.push(MuscleDraw {
            name: "m".into(),
            points_world: pts.clone(),
            radius_m: 0.01,
            value: 1.0,
            color: ColorMode::Activity.color(1.0),
            highlighted: true,
        });
        let list = DrawList::build(&scene);
        let runs: Vec<(MeshRef, u32, u32)> = list
            .batches
            .iter()
            .map(|b| (b.mesh, b.first, b.count))
            .collect();
        assert_eq!(runs, vec![(MeshRef::Sphere, 0, 3), (MeshRef::Tube, 3, 2)]);
        let cyl = &list.instances[4];
        let m = Mat4::from_cols_array_2d(&cyl.model);
        assert!(m.transform_point3(Vec3::ZERO).distance(pts[1]) < 1e-6);
        assert!(m.transform_point3(Vec3::Y).distance(pts[2]) < 1e-6);
        assert_eq!(cyl.params[0], HIGHLIGHT);
    }

    /// An arrow's cone tip lands on origin + vector and a zero arrow draws
    /// nothing.
    #[test]
    fn arrow_tip_is_at_origin_plus_vector() {
        let mut scene = Scene::default();
        let a = Arrow {
            origin: Vec3::new(1.0, 1.0, 0.0),
            vector_world: Vec3::new(0.0, -0.3, 0.0),
            color: [1.0, 0.0, 0.0, 1.0],
        };
        scene.arrows.push(a.clone());
        scene.arrows.push(Arrow {
            vector_world: Vec3::ZERO,
            ..a.clone()
        });
        let list = DrawList::build(&scene);
        let cone = list
            .batches
            .iter()
            .find(|b| b.mesh == MeshRef::Cone)
            .expect("cone batch");
        assert_eq!(cone.count, 1);
        let m = Mat4::from_cols_array_2d(&list.instances[cone.first as usize].model);
        let tip = m.transform_point3(Vec3::Y);
        assert!(tip.distance(a.origin + a.vector_world) < 1e-5, "{tip}");
    }

    /// Instances referring to a missing mesh are skipped, not a panic.
    #[test]
    fn instance_with_missing_mesh_is_skipped() {
        let mut scene = demo::arm_scene(ColorMode::Activity);
        let n = scene.instances.len();
        scene.instances[0].mesh = 999;
        let list = DrawList::build(&scene);
        let scene_instances: u32 = list
            .batches
            .iter()
            .filter(|b| matches!(b.mesh, MeshRef::Scene(_)))
            .map(|b| b.count)
            .sum();
        assert_eq!(scene_instances as usize, n - 1);
    }

    /// A mirrored instance goes into its own batch, flagged, so it is drawn
    /// with the opposite winding.
    #[test]
    fn mirrored_instances_get_their_own_batch() {
        let mut scene = Scene::default();
        let id = scene.add_mesh(crate::scene::shapes::box_mesh(Vec3::ONE));
        for sx in [1.0, -1.0, 1.0] {
            scene.instances.push(crate::scene::MeshInstance {
                mesh: id,
                world_from_mesh: Mat4::from_scale(Vec3::new(sx, 1.0, 1.0)),
                color: [1.0; 4],
            });
        }
        let list = DrawList::build(&scene);
        let flags: Vec<(u32, bool)> = list.batches.iter().map(|b| (b.count, b.mirrored)).collect();
        assert_eq!(flags, vec![(2, false), (1, true)]);
    }

    /// The sRGB transfer function maps 0.5 to 0.214 (IEC 61966-2-1) and keeps
    /// the ends.
    #[test]
    fn srgb_half_is_linear_point_two_one_four() {
        let c = srgb_to_linear([0.5, 0.0, 1.0, 0.3]);
        assert!((c[0] - 0.21404).abs() < 1e-4);
        assert_eq!((c[1], c[2], c[3]), (0.0, 1.0, 0.3));
    }

    /// A grid thousands of times its spacing (a model in millimetres) is
    /// drawn coarser, with at most 201 lines each way and 40 pieces a line,
    /// instead of hundreds of millions of vertices; the default grid keeps
    /// all of its 21 lines each way.
    #[test]
    fn huge_grids_are_drawn_coarser_and_stay_small() {
        let huge = Grid {
            size_m: 800.0,
            spacing_m: 0.1,
            ..Grid::default()
        };
        let lines = grid_lines(&huge);
        assert!(!lines.is_empty());
        assert!(lines.len() <= 201 * 2 * 40 * 2, "{}", lines.len());
        let default = grid_lines(&Grid::default());
        assert_eq!(default.len(), 21 * 2 * 20 * 2);
    }

    /// Grid lines fade to transparent at the rim and stay in the grid plane.
    #[test]
    fn grid_fades_at_rim_and_lies_flat() {
        let g = Grid::default();
        let lines = grid_lines(&g);
        assert!(!lines.is_empty());
        for v in &lines {
            assert!((v.position[1] - g.center.y).abs() < 1e-6);
        }
        let corner = lines
            .iter()
            .find(|v| {
                (v.position[0] - 0.5 * g.size_m).abs() < 1e-5
                    && (v.position[2] - 0.5 * g.size_m).abs() < 1e-5
            })
            .expect("corner vertex");
        assert_eq!(corner.color[3], 0.0);
    }
}
