//! Building a [`Scene`] from a model at a pose with one value per muscle.
//!
//! - Bones: each segment's `visual` from the model file; where absent, a
//!   long bone from the joint centre to each child's joint centre, or for a
//!   segment without children along its long axis for its length, on the
//!   side of its centre of mass. The model passed in is already scaled to
//!   the subject (`model::scale_model`), so the bones are the subject's.
//! - Muscles: the world path from `model::muscle_path_world`, as tubes
//!   whose cross-section area grows with strength (a readable cue, not
//!   anatomical thickness), coloured by the value in the chosen mode.
//! - External loads: the model's default loads as arrows at their nodes,
//!   scaled from newtons to metres.
//! - A ground grid just under the model (or on the floor, y = 0, when the
//!   model reaches down to it) and the legend of the colour mode.

use glam::{DAffine3, DVec3, Mat4, Quat, Vec3};

use super::demo::{ARROW_COLOR, BONE_COLOR, JOINT_COLOR};
use super::shapes::{self, bones};
use super::{Arrow, ColorMode, Grid, Legend, Mesh, MeshInstance, MuscleDraw, Scene, ViewFrame};
use crate::model::{
    muscle_path_world, Axis, LoadFrame, Model, ModelError, NodeLoad, Pose, Visual, VisualShape,
    GROUND,
};

/// Choices for [`build`].
#[derive(Debug, Clone, PartialEq)]
pub struct BuildOptions {
    /// Longest arrow [m]: arrows grow with the force as
    /// `arrow_max_length_m * F / (F + arrow_half_force_n)`, so small and
    /// large loads both read and no arrow dwarfs the body.
    pub arrow_max_length_m: f32,
    /// Force drawn at half the longest arrow [N].
    pub arrow_half_force_n: f32,
    /// Muscle tube radius per square root of strength [m/sqrt(N)]: area
    /// proportional to F0.
    pub muscle_radius_m_per_sqrt_n: f32,
    /// Smallest tube radius [m].
    pub muscle_radius_min_m: f32,
    /// Largest tube radius [m].
    pub muscle_radius_max_m: f32,
    /// Draw spheres at joint centres.
    pub joint_markers: bool,
    /// Draw the ground grid.
    pub grid: bool,
    /// Attach the colour mode's legend.
    pub legend: bool,
    /// Muscle to draw highlighted (index into `model.muscles`).
    pub highlighted_muscle: Option<usize>,
    /// sRGB colour of bones.
    pub bone_color: [f32; 4],
    /// sRGB colour of joint markers.
    pub joint_color: [f32; 4],
    /// sRGB colour of force arrows.
    pub arrow_color: [f32; 4],
    /// External loads drawn as arrows; `None` draws the model's default loads.
    pub loads: Option<Vec<NodeLoad>>,
    /// Bone meshes or procedural shapes.
    pub bones: BoneStyle,
}

/// How bones are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BoneStyle {
    /// A segment with mesh visuals draws its meshes (and only them);
    /// segments without draw their procedural shapes.
    #[default]
    Meshes,
    /// Every segment draws its procedural shapes (mesh visuals skipped; a
    /// segment with meshes only gets the default long bone).
    Procedural,
}

impl Default for BuildOptions {
    fn default() -> Self {
        Self {
            arrow_max_length_m: 0.5,
            arrow_half_force_n: 100.0,
            muscle_radius_m_per_sqrt_n: 0.00035,
            muscle_radius_min_m: 0.003,
            muscle_radius_max_m: 0.015,
            joint_markers: true,
            grid: true,
            legend: true,
            highlighted_muscle: None,
            bone_color: BONE_COLOR,
            joint_color: JOINT_COLOR,
            arrow_color: ARROW_COLOR,
            loads: None,
            bones: BoneStyle::Meshes,
        }
    }
}

/// Errors of [`build`].
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The value vector does not match the muscles.
    #[error("model '{model}' has {expected} muscles but {got} values were given")]
    ValueCount {
        /// Model name.
        model: String,
        /// Muscle count.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A mesh file could not be read.
    #[error("bone mesh: {0}")]
    MeshFile(String),
    /// The pose could not be computed.
    #[error(transparent)]
    Pose(#[from] ModelError),
}

fn arrow_vector(force_n: Vec3, options: &BuildOptions) -> Vec3 {
    let f = force_n.length();
    if f <= 0.0 {
        return Vec3::ZERO;
    }
    force_n / f * (options.arrow_max_length_m * f / (f + options.arrow_half_force_n.max(1e-6)))
}

fn to_vec3(v: DVec3) -> Vec3 {
    v.as_vec3()
}

fn to_mat4(a: &DAffine3) -> Mat4 {
    glam::DMat4::from(*a).as_mat4()
}

/// The scene of `model` at coordinates `q` (radians, one per coordinate)
/// with `values[i]` for muscle i, shown in `mode`.
pub fn build(
    model: &Model,
    q: &[f64],
    values: &[f32],
    mode: ColorMode,
    options: &BuildOptions,
) -> Result<Scene, SceneError> {
    if values.len() != model.muscles.len() {
        return Err(SceneError::ValueCount {
            model: model.name.clone(),
            expected: model.muscles.len(),
            got: values.len(),
        });
    }
    let pose = Pose::new(model, q)?;
    let mut scene = Scene::default();
    let mut sphere_mesh = None;
    let model_has_meshes = options.bones == BoneStyle::Meshes
        && model.segments.iter().any(|s| {
            s.visual
                .iter()
                .chain(&s.more_visuals)
                .any(|v| v.shape == VisualShape::Mesh)
        });
    for (i, seg) in model.segments.iter().enumerate() {
        if i == GROUND {
            continue;
        }
        let Some(world_from_segment) = pose.world_from_segment.get(i) else {
            continue;
        };
        let world = to_mat4(world_from_segment);
        let children: Vec<DVec3> = model
            .segments
            .iter()
            .filter(|s| s.parent == Some(i))
            .map(|s| s.joint.position_in_parent_m)
            .collect();
        let pieces = segment_pieces(seg, &children, model, options.bones, model_has_meshes)?;
        for (mesh, local) in pieces {
            let id = scene.add_mesh(mesh);
            scene.instances.push(MeshInstance {
                mesh: id,
                world_from_mesh: world * local,
                color: options.bone_color,
            });
        }
        if options.joint_markers && seg.joint.kind.dof() > 0 {
            // Marker size follows the bone it sits on.
            let bone_len = children.first().map_or(seg.length_m, |c| c.length());
            let radius = (0.07 * bone_len as f32).clamp(0.006, 0.03);
            let id = *sphere_mesh.get_or_insert_with(|| scene.add_mesh(shapes::sphere(24, 12)));
            scene.instances.push(MeshInstance {
                mesh: id,
                world_from_mesh: world * Mat4::from_scale(Vec3::splat(radius)),
                color: options.joint_color,
            });
        }
    }
    for (i, (muscle, &value)) in model.muscles.iter().zip(values).enumerate() {
        let points_world: Vec<Vec3> = muscle_path_world(model, &pose, i)
            .into_iter()
            .map(to_vec3)
            .collect();
        let radius_m = (options.muscle_radius_m_per_sqrt_n
            * (muscle.strength_n.max(0.0) as f32).sqrt())
        .clamp(options.muscle_radius_min_m, options.muscle_radius_max_m);
        scene.muscles.push(MuscleDraw {
            name: muscle.name.clone(),
            points_world,
            radius_m,
            value,
            color: mode.color(value),
            highlighted: options.highlighted_muscle == Some(i),
        });
    }
    for load in options.loads.as_ref().unwrap_or(&model.default_loads) {
        let Some(node) = model.nodes.get(load.node) else {
            continue;
        };
        let origin = pose.point_world(node.segment, node.position_m);
        let force_world = match load.frame {
            LoadFrame::Global => load.force_n,
            LoadFrame::Local => {
                pose.world_from_segment[node.segment].transform_vector3(load.force_n)
            }
        };
        scene.arrows.push(Arrow {
            origin: to_vec3(origin),
            vector_world: arrow_vector(to_vec3(force_world), options),
            color: options.arrow_color,
        });
    }
    scene.update_bounds();
    scene.frame = ViewFrame::new(to_vec3(model.up), to_vec3(model.anterior));
    if options.grid && !scene.bounds.is_empty() {
        scene.grid = Some(grid_under(&scene));
    }
    if options.legend {
        scene.legend = Some(Legend::for_mode(mode));
    }
    Ok(scene)
}

/// A grid under the scene, at right angles to the scene's up: on the floor
/// (height 0 along up) when the scene reaches within a tenth of its height
/// of it, else just below its lowest point.
fn grid_under(scene: &Scene) -> Grid {
    let b = scene.bounds;
    let frame = scene.frame;
    let right = frame.right();
    // Extents of the box along up, anterior and right (its corners projected).
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for c in b.corners() {
        let p = Vec3::new(c.dot(frame.up), c.dot(frame.anterior), c.dot(right));
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let size = hi - lo;
    let height = size.x.max(0.1);
    let floor = if lo.x.abs() < 0.1 * height || lo.x < 0.0 {
        lo.x.min(0.0)
    } else {
        lo.x - 0.03 * height
    };
    let extent = (2.5 * size.y.max(size.z).max(0.5 * height)).max(0.5);
    let spacing = if extent > 3.0 { 0.1 } else { 0.05 };
    let mid = b.center();
    Grid {
        center: mid + (floor - mid.dot(frame.up)) * frame.up,
        frame,
        size_m: (extent / spacing).ceil() * spacing,
        spacing_m: spacing,
        ..Grid::default()
    }
}

/// A segment's bone meshes in its frame (see [`BoneStyle`]).
/// The meshes of one segment in its frame: its mesh visuals when bones are
/// drawn as meshes and it has some, else its procedural visuals, else
/// procedural bones towards its children. In a model drawn with meshes a
/// segment without any visual draws nothing, as MuJoCo draws no body
/// without geometry (MyoTorso's frames and massless bodies would otherwise
/// grow bones to far-away children).
fn segment_pieces(
    seg: &crate::model::Segment,
    children: &[DVec3],
    model: &Model,
    style: BoneStyle,
    model_has_meshes: bool,
) -> Result<Vec<(Mesh, Mat4)>, SceneError> {
    let visuals: Vec<&Visual> = seg.visual.iter().chain(&seg.more_visuals).collect();
    let is_mesh = |v: &&Visual| v.shape == VisualShape::Mesh;
    let meshes = style == BoneStyle::Meshes && visuals.iter().any(is_mesh);
    let mut pieces = Vec::new();
    for v in &visuals {
        if meshes && is_mesh(v) {
            pieces
                .push(mesh_visual(v, model.source_path.as_deref()).map_err(SceneError::MeshFile)?);
        } else if !meshes && !is_mesh(v) {
            pieces.extend(visual_meshes(v, children));
        }
    }
    let bare = visuals.is_empty() && !model_has_meshes;
    let meshes_only_drawn_procedural =
        !meshes && !visuals.iter().any(|v| !is_mesh(v)) && style == BoneStyle::Procedural;
    if bare || meshes_only_drawn_procedural {
        pieces = default_bones(seg, children);
    }
    Ok(pieces)
}

/// Rigid placement of a mesh whose own axis `from_axis` should point along
/// `dir`, with its origin at `origin`.
fn aim(from_axis: Vec3, dir: Vec3, origin: Vec3) -> Mat4 {
    let rot = dir
        .try_normalize()
        .map(|d| Quat::from_rotation_arc(from_axis, d))
        .unwrap_or(Quat::IDENTITY);
    Mat4::from_rotation_translation(rot, origin)
}

fn unit(axis: Axis) -> DVec3 {
    match axis {
        Axis::X => DVec3::X,
        Axis::Y => DVec3::Y,
        Axis::Z => DVec3::Z,
    }
}

/// End of a segment without children: along the long axis for its length,
/// on the side of its centre of mass (distal, -axis, when the COM is on
/// the axis' origin).
fn leaf_end(seg: &crate::model::Segment) -> DVec3 {
    let axis = unit(seg.long_axis);
    let along = seg.com_m.dot(axis);
    let sign = if along > 0.0 { 1.0 } else { -1.0 };
    axis * sign * seg.length_m
}

/// Long bones from the joint centre to each child joint, or along the long
/// axis for a leaf. Meshes are in the segment frame.
fn default_bones(seg: &crate::model::Segment, children: &[DVec3]) -> Vec<(Mesh, Mat4)> {
    let ends: Vec<DVec3> = if children.is_empty() {
        vec![leaf_end(seg)]
    } else {
        children.to_vec()
    };
    ends.into_iter()
        .filter(|e| e.length() > 1e-4)
        .map(|end| {
            let end = to_vec3(end);
            let mesh = bones::long_bone(&bones::LongBoneParams::for_length(end.length()));
            (mesh, aim(Vec3::Y, end, Vec3::ZERO))
        })
        .collect()
}

/// A mesh visual: the file (relative to the model file's folder, or the
/// shipped mesh for a built-in model) placed in the segment frame: vertex
/// v at `mesh_position_m + mesh_rotation * (mesh_scale * v)` (a negative
/// scale factor mirrors; the renderer flips the winding of such instances).
fn mesh_visual(v: &Visual, model_file: Option<&std::path::Path>) -> Result<(Mesh, Mat4), String> {
    let rel = v.mesh.as_ref().ok_or("mesh visual without a mesh file")?;
    let source = super::mesh_file::resolve_mesh(rel, model_file);
    let mesh = super::mesh_file::load(&source)?;
    let place = Mat4::from_scale_rotation_translation(
        v.mesh_scale.as_vec3(),
        v.mesh_rotation.as_quat(),
        to_vec3(v.mesh_position_m),
    );
    Ok(((*mesh).clone(), place))
}

/// Meshes of a segment's `visual` hint, in the segment frame.
fn visual_meshes(v: &Visual, children: &[DVec3]) -> Vec<(Mesh, Mat4)> {
    let start = to_vec3(v.start_m.unwrap_or(DVec3::ZERO));
    let end = v
        .end_m
        .map(to_vec3)
        .or_else(|| children.first().copied().map(to_vec3));
    let radius = v.radius_m.map(|r| r as f32);
    let span = end.map(|e| e - start);
    let len = span.map(|s| s.length()).unwrap_or(0.0);
    let dir = span.unwrap_or(Vec3::NEG_Y);
    match v.shape {
        // Mesh visuals are read from their files by `mesh_visual`.
        VisualShape::LongBone | VisualShape::Mesh => {
            if len <= 1e-4 {
                return Vec::new();
            }
            let mut p = bones::LongBoneParams::for_length(len);
            if let Some(r) = radius {
                p.shaft_radius_m = r;
                p.proximal_radius_m = 2.1 * r;
                p.distal_radius_m = 1.85 * r;
            }
            vec![(bones::long_bone(&p), aim(Vec3::Y, dir, start))]
        }
        VisualShape::Thorax => {
            let height = if len > 1e-4 { len } else { 0.3 };
            let width = radius.map_or(0.9 * height, |r| 2.0 * r);
            let p = bones::ThoraxParams {
                height_m: height,
                width_m: width,
                depth_m: 0.7 * width,
                ..Default::default()
            };
            vec![(bones::thorax(&p), aim(Vec3::NEG_Y, dir, start))]
        }
        VisualShape::Pelvis => {
            let width = radius.map_or(0.28, |r| 2.0 * r);
            let p = bones::PelvisParams {
                width_m: width,
                height_m: 0.7 * width,
                depth_m: 0.57 * width,
            };
            vec![(bones::pelvis(&p), Mat4::from_translation(start))]
        }
        VisualShape::Vertebra => {
            let r = radius.unwrap_or(0.022);
            let p = bones::VertebraParams {
                body_radius_m: r,
                body_height_m: if len > 1e-4 { 0.8 * len } else { 1.2 * r },
            };
            vec![(bones::vertebra(&p), Mat4::from_translation(start))]
        }
        VisualShape::Scapula => {
            let height = if len > 1e-4 { len } else { 0.15 };
            let p = bones::ScapulaParams {
                height_m: height,
                width_m: 0.66 * height,
                thickness_m: radius.unwrap_or(0.05 * height).min(0.1 * height),
            };
            vec![(bones::scapula(&p), Mat4::from_translation(start))]
        }
        VisualShape::Clavicle => {
            if len <= 1e-4 {
                return Vec::new();
            }
            let p = bones::ClavicleParams {
                length_m: len,
                radius_m: radius.unwrap_or(0.045 * len),
            };
            vec![(bones::clavicle(&p), aim(Vec3::Z, dir, start))]
        }
        VisualShape::Hand => {
            let length = if len > 1e-4 { len } else { 0.19 };
            let p = bones::HandParams {
                length_m: length,
                width_m: radius.map_or(0.45 * length, |r| 2.0 * r),
            };
            vec![(bones::hand(&p), aim(Vec3::NEG_Y, dir, start))]
        }
        VisualShape::Sphere => {
            let r = radius.unwrap_or(0.02);
            vec![(
                shapes::sphere(24, 12),
                Mat4::from_scale_rotation_translation(Vec3::splat(r), Quat::IDENTITY, start),
            )]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::scaling::scale_model;
    use crate::model::{load_builtin, parse_model, Subject};

    /// A planar two-link arm without visuals: shoulder 1 m above ground,
    /// upper segment 0.3 m, lower segment 0.25 m, both hanging along -Y.
    const TWO_LINK: &str = r#"
format_version = 1
name = "two_link"
[[coordinates]]
name = "shoulder"
[[coordinates]]
name = "elbow"
[[segments]]
name = "upper"
parent = "ground"
joint = { type = "revolute", position_in_parent_m = [0.0, 1.0, 0.0], coordinates = ["shoulder"], axes = [[0.0, 0.0, 1.0]] }
mass_kg = 2.0
com_m = [0.0, -0.15, 0.0]
inertia_kg_m2 = [0.015, 0.0045, 0.015, 0.0, 0.0, 0.0]
length_m = 0.3
long_axis = "y"
[[segments]]
name = "lower"
parent = "upper"
joint = { type = "revolute", position_in_parent_m = [0.0, -0.3, 0.0], coordinates = ["elbow"], axes = [[0.0, 0.0, 1.0]] }
mass_kg = 1.2
com_m = [0.0, -0.125, 0.0]
inertia_kg_m2 = [0.0065, 0.001, 0.0065, 0.0, 0.0, 0.0]
length_m = 0.25
long_axis = "y"
[[nodes]]
name = "hand"
segment = "lower"
position_m = [0.0, -0.25, 0.0]
[[default_loads]]
node = "hand"
force_n = [0.0, -20.0, 0.0]
[[muscles]]
name = "flexor"
region = "arm_flexor"
f0_n = 600.0
path = [
  { segment = "upper", position_m = [0.02, -0.05, 0.0] },
  { segment = "lower", position_m = [0.02, -0.04, 0.0] },
]
"#;

    fn two_link() -> Model {
        parse_model(TWO_LINK, "two_link.toml").expect("two-link model")
    }

    fn no_markers() -> BuildOptions {
        BuildOptions {
            joint_markers: false,
            ..Default::default()
        }
    }

    /// The built-in arm's scene has one tube per muscle through the model's
    /// world path points (within 1 um), a mesh instance per visual and an
    /// arrow per default load of force x 4 mm/N.
    #[test]
    fn arm_scene_follows_model_paths() {
        let m = load_builtin("arm").expect("built-in arm model");
        let q = m.default_coordinates();
        let values = vec![0.5; m.muscles.len()];
        let s = build(
            &m,
            &q,
            &values,
            ColorMode::Activity,
            &BuildOptions::default(),
        )
        .expect("scene");
        assert_eq!(s.muscles.len(), m.muscles.len());
        let pose = Pose::new(&m, &q).expect("pose");
        for (i, d) in s.muscles.iter().enumerate() {
            let expect = muscle_path_world(&m, &pose, i);
            assert_eq!(d.points_world.len(), expect.len());
            for (a, b) in d.points_world.iter().zip(&expect) {
                assert!(a.as_dvec3().distance(*b) < 1e-6);
            }
        }
        let visuals = m.segments.iter().filter(|s| s.visual.is_some()).count();
        assert!(s.instances.len() >= visuals);
        assert_eq!(s.arrows.len(), m.default_loads.len());
        let tl = two_link();
        let s = build(
            &tl,
            &tl.default_coordinates(),
            &[0.0],
            ColorMode::Activity,
            &no_markers(),
        )
        .expect("scene");
        // 20 N down: 0.5 m x 20 / (20 + 100) with the default arrow scaling.
        assert!((s.arrows[0].vector_world.y - -0.5 * 20.0 / 120.0).abs() < 1e-6);
        assert!((s.arrows[0].origin - Vec3::new(0.0, 0.45, 0.0)).length() < 1e-6);
    }

    /// With the elbow at 90 degrees, the lower bone points forwards (+X)
    /// from the elbow, which sits 0.3 m below the shoulder.
    #[test]
    fn forearm_bone_follows_the_elbow_angle() {
        let m = two_link();
        let q = m
            .pose_from_degrees(&[("elbow".into(), 90.0)])
            .expect("pose");
        let s = build(&m, &q, &[0.0], ColorMode::Activity, &no_markers()).expect("scene");
        let forearm = &s.instances[1];
        let mesh_b = s.meshes[forearm.mesh].bounds();
        let world_tip = forearm
            .world_from_mesh
            .transform_point3(Vec3::new(0.0, mesh_b.max.y, 0.0));
        let world_base = forearm.world_from_mesh.transform_point3(Vec3::ZERO);
        assert!(
            (world_base - Vec3::new(0.0, 0.7, 0.0)).length() < 1e-5,
            "{world_base}"
        );
        let d = world_tip - world_base;
        assert!(d.x > 0.2 && d.y.abs() < 0.01, "forearm direction {d}");
    }

    /// A taller subject (2.0 m against the 1.77 m reference) gets longer
    /// default bones, by the ratio of heights within 1 %.
    #[test]
    fn taller_subject_has_longer_bones() {
        let m = two_link();
        let tall = scale_model(
            &m,
            &Subject {
                height_m: 2.0,
                mass_kg: 90.0,
                ..Subject::default()
            },
        )
        .expect("scaled");
        let bone_len = |model: &Model| {
            let q = model.default_coordinates();
            let s = build(model, &q, &[0.0], ColorMode::Activity, &no_markers()).expect("scene");
            let b = s.meshes[s.instances[0].mesh].bounds();
            b.max.y - b.min.y
        };
        let ratio = bone_len(&tall) / bone_len(&m);
        let expected = (2.0 / crate::model::scaling::REFERENCE_HEIGHT_M) as f32;
        assert!(
            (ratio - expected).abs() < 0.01 * expected,
            "ratio {ratio}, expected {expected}"
        );
    }

    /// Every visual of the built-in arm yields a valid mesh inside the
    /// scene, and a taller subject makes the whole arm scene taller.
    #[test]
    fn built_in_arm_visuals_build_and_scale() {
        let m = load_builtin("arm").expect("arm");
        let height = |model: &Model| {
            let q = model.default_coordinates();
            let s = build(
                model,
                &q,
                &vec![0.0; model.muscles.len()],
                ColorMode::Activity,
                &no_markers(),
            )
            .expect("scene");
            for mesh in &s.meshes {
                mesh.validate().expect("valid mesh");
            }
            s.bounds.max.y - s.bounds.min.y
        };
        let tall = scale_model(
            &m,
            &Subject {
                height_m: 2.0,
                mass_kg: 90.0,
                ..Subject::default()
            },
        )
        .expect("scaled");
        assert!(height(&tall) > 1.05 * height(&m));
    }

    /// A value vector of the wrong length is an error naming the model.
    #[test]
    fn wrong_value_count_is_an_error() {
        let m = two_link();
        let q = m.default_coordinates();
        let err = build(
            &m,
            &q,
            &[0.1, 0.2],
            ColorMode::Strength,
            &BuildOptions::default(),
        )
        .expect_err("must fail");
        assert!(err.to_string().contains("two_link"), "{err}");
    }

    /// Muscle colours come from the mode: strength 0.7 and activity 1.3
    /// give the two modes' distinct end colours.
    #[test]
    fn muscle_colours_follow_the_mode() {
        let m = two_link();
        let q = m.default_coordinates();
        let s = build(
            &m,
            &q,
            &[1.3],
            ColorMode::Activity,
            &BuildOptions::default(),
        )
        .expect("scene");
        assert_eq!(s.muscles[0].color, ColorMode::Activity.color(1.3));
        let s = build(
            &m,
            &q,
            &[0.7],
            ColorMode::Strength,
            &BuildOptions::default(),
        )
        .expect("scene");
        assert_eq!(s.muscles[0].color, ColorMode::Strength.color(0.7));
        assert_eq!(s.legend.as_ref().map(|l| l.min), Some(0.7));
    }
}
