//! Bone meshes: the built-in arm and trunk draw MyoSuite's bones (snapshots
//! at 320x240, thresholds in `tests/common/snapshot.rs`, refresh with
//! `UPDATE_SNAPSHOTS=1`), placed by `import::mesh_placement` and scaled
//! with the subject; `--bones procedural` keeps the old shapes; OpenSim
//! `.vtp` geometry beside a model is drawn; muscles hidden behind bones
//! still show.

mod common;

use common::snapshot::assert_snapshot;
use common::{render, renderer};
use glam::{Mat4, Vec3};
use myofatigue::import::mesh_placement::{
    import_myosuite_sources, segment_mesh_visuals, ARM_MESH_MAP, TRUNK_MESH_MAP,
};
use myofatigue::model::scaling::scale_model;
use myofatigue::model::{load_builtin, Model, Node, Pose, Subject, VisualShape};
use myofatigue::render::{CameraPreset, RenderStyle};
use myofatigue::scene::{
    build, shapes, BoneStyle, BuildOptions, ColorMode, MeshInstance, MuscleDraw, Scene,
};
use std::path::Path;

const SIZE: (u32, u32) = (320, 240);
const MJCF: &str = "../shared/data/mjcf";

fn spread(n: usize) -> Vec<f32> {
    (0..n)
        .map(|i| 1.2 * i as f32 / (n.max(2) - 1) as f32)
        .collect()
}

fn scene_of(model: &Model, bones: BoneStyle) -> Scene {
    let q = model.default_coordinates();
    let options = BuildOptions {
        bones,
        ..BuildOptions::default()
    };
    build(
        model,
        &q,
        &spread(model.muscles.len()),
        ColorMode::Activity,
        &options,
    )
    .expect("scene")
}

fn triangles(scene: &Scene) -> usize {
    scene
        .instances
        .iter()
        .map(|i| scene.meshes[i.mesh].triangle_count())
        .sum()
}

fn assert_bones_snapshot(model: &str, camera: CameraPreset, name: &str) {
    let m = load_builtin(model).expect("built-in");
    let scene = scene_of(&m, BoneStyle::Meshes);
    let mut r = renderer();
    let img = render(&mut r, &scene, camera, SIZE, &RenderStyle::default());
    assert_snapshot(name, &img);
}

/// The built-in arm with its bone meshes, from the front.
#[test]
fn arm_meshes_front_matches_snapshot() {
    assert_bones_snapshot("arm", CameraPreset::Front, "arm_meshes_activity_front");
}

/// The built-in arm with its bone meshes, from the side.
#[test]
fn arm_meshes_side_matches_snapshot() {
    assert_bones_snapshot("arm", CameraPreset::Side, "arm_meshes_activity_side");
}

/// The built-in trunk with its bone meshes, from the front.
#[test]
fn trunk_meshes_front_matches_snapshot() {
    assert_bones_snapshot("trunk", CameraPreset::Front, "trunk_meshes_activity_front");
}

/// The built-in trunk with its bone meshes, from the side.
#[test]
fn trunk_meshes_side_matches_snapshot() {
    assert_bones_snapshot("trunk", CameraPreset::Side, "trunk_meshes_activity_side");
}

/// The built-in trunk from behind: the back muscles over the spine.
#[test]
fn trunk_meshes_back_matches_snapshot() {
    assert_bones_snapshot("trunk", CameraPreset::Back, "trunk_meshes_activity_back");
}

/// Every mapped segment of both built-in models draws shipped meshes (the
/// mesh scenes carry thousands of bone triangles), and the procedural
/// style draws none of them.
#[test]
fn built_in_models_draw_their_meshes_or_the_procedural_shapes() {
    for (name, map) in [("arm", ARM_MESH_MAP), ("trunk", TRUNK_MESH_MAP)] {
        let m = load_builtin(name).expect("built-in");
        for entry in map {
            let s = &m.segments[m.segment_index(entry.segment).expect("segment")];
            let meshes = s
                .more_visuals
                .iter()
                .filter(|v| v.shape == VisualShape::Mesh)
                .count();
            assert!(meshes > 0, "{name}/{}: no mesh visuals", entry.segment);
        }
        let with = triangles(&scene_of(&m, BoneStyle::Meshes));
        let without = scene_of(&m, BoneStyle::Procedural);
        let shipped: usize = m
            .segments
            .iter()
            .flat_map(|s| &s.more_visuals)
            .filter(|v| v.shape == VisualShape::Mesh)
            .count();
        assert!(with > 5000 && shipped > 5, "{name}: {with} triangles");
        // Procedural: one procedural piece per visual hint or default bone,
        // never a shipped mesh (no instance has the humerus' 588 triangles).
        assert!(
            without
                .instances
                .iter()
                .all(|i| without.meshes[i.mesh].triangle_count() != 588),
            "{name}: procedural scene draws a mesh"
        );
    }
}

/// The placements shipped in `assets/models/*.toml` are those
/// `segment_mesh_visuals` computes from MyoSuite now (within 1e-8 m and
/// 1e-8 of the rotation and scale; the files keep nine decimals).
#[test]
fn shipped_placements_are_the_computed_ones() {
    if !Path::new(MJCF).is_dir() {
        eprintln!("{MJCF} absent: skipped");
        return;
    }
    for (name, map) in [("arm", ARM_MESH_MAP), ("trunk", TRUNK_MESH_MAP)] {
        let sources = import_myosuite_sources(Path::new(MJCF), map).expect("sources");
        let refs: Vec<&Model> = sources.iter().collect();
        let m = load_builtin(name).expect("built-in");
        let placed = segment_mesh_visuals(&m, &refs, map).expect("placements");
        for (seg, visuals) in placed {
            let s = &m.segments[m.segment_index(&seg).expect("segment")];
            assert_eq!(s.more_visuals.len(), visuals.len(), "{name}/{seg}");
            for (a, b) in s.more_visuals.iter().zip(&visuals) {
                assert_eq!(a.mesh, b.mesh, "{name}/{seg}");
                assert!(
                    a.mesh_position_m.distance(b.mesh_position_m) < 1e-8,
                    "{name}/{seg}"
                );
                assert!(
                    a.mesh_rotation.dot(b.mesh_rotation).abs() > 1.0 - 1e-8,
                    "{name}/{seg}"
                );
                assert!(
                    (a.mesh_scale - b.mesh_scale).abs().max_element() < 1e-8,
                    "{name}/{seg}"
                );
            }
        }
    }
}

/// World-space box of a segment's shipped meshes at the default pose.
fn mesh_box(model: &Model, segment: &str) -> (Vec3, Vec3) {
    let scene = scene_of(model, BoneStyle::Meshes);
    let pose = Pose::new(model, &model.default_coordinates()).expect("pose");
    let i = model.segment_index(segment).expect("segment");
    let world = glam::DMat4::from(pose.world_from_segment[i]).as_mat4();
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    let n = model.segments[i].more_visuals.len();
    // The segment's instances carry its world transform times a placement.
    for inst in &scene.instances {
        let local = world.inverse() * inst.world_from_mesh;
        let placed_here = model.segments[i].more_visuals.iter().any(|v| {
            let p = Mat4::from_scale_rotation_translation(
                v.mesh_scale.as_vec3(),
                v.mesh_rotation.as_quat(),
                v.mesh_position_m.as_vec3(),
            );
            p.abs_diff_eq(local, 1e-5)
        });
        if placed_here {
            for p in &scene.meshes[inst.mesh].positions {
                let w = inst.world_from_mesh.transform_point3(*p);
                lo = lo.min(w);
                hi = hi.max(w);
            }
        }
    }
    assert!(n > 0 && lo.x < hi.x, "{segment}: no meshes found");
    (lo, hi)
}

fn inside(p: Vec3, (lo, hi): (Vec3, Vec3), margin: f32) -> bool {
    (p - (lo - Vec3::splat(margin))).min_element() >= 0.0
        && ((hi + Vec3::splat(margin)) - p).min_element() >= 0.0
}

/// The bones sit on the joints: the shoulder and elbow centres of the arm
/// lie within 5 mm of the humerus mesh's box, the elbow within the ulna's,
/// the wrist within the radius'; on the trunk, the left humerus mirrors
/// the right (box centres z -> -z within 1 mm).
#[test]
fn meshes_sit_on_their_joints() {
    let arm = load_builtin("arm").expect("arm");
    let pose = Pose::new(&arm, &arm.default_coordinates()).expect("pose");
    let centre = |seg: &str| {
        let i = arm.segment_index(seg).expect("segment");
        pose.point_world(i, glam::DVec3::ZERO).as_vec3()
    };
    let humerus = mesh_box(&arm, "humerus");
    assert!(inside(centre("humerus"), humerus, 0.005), "{humerus:?}");
    assert!(inside(centre("ulna"), humerus, 0.005), "{humerus:?}");
    assert!(inside(centre("ulna"), mesh_box(&arm, "ulna"), 0.005));
    assert!(inside(centre("hand"), mesh_box(&arm, "radius"), 0.005));
    let trunk = load_builtin("trunk").expect("trunk");
    let (rl, rh) = mesh_box(&trunk, "humerus_r");
    let (ll, lh) = mesh_box(&trunk, "humerus_l");
    let mirror = |v: Vec3| Vec3::new(v.x, v.y, -v.z);
    let d = (0.5 * (rl + rh)) - mirror(0.5 * (ll + lh));
    assert!(d.length() < 1e-3, "left humerus off the mirror by {d}");
}

/// A scaled subject's mesh vertex lands where the scaled segment puts the
/// same material point: a node placed on a humerus vertex before scaling,
/// scaled with the model, coincides with the scaled mesh's vertex (1e-6 m).
#[test]
fn mesh_vertices_scale_with_their_segment() {
    let mut arm = load_builtin("arm").expect("arm");
    let h = arm.segment_index("humerus").expect("humerus");
    let v = arm.segments[h].more_visuals[0].clone();
    let mesh = myofatigue::scene::mesh_file::load(&myofatigue::scene::mesh_file::resolve_mesh(
        v.mesh.as_deref().expect("mesh"),
        None,
    ))
    .expect("shipped mesh");
    let vertex = mesh.positions[mesh.positions.len() / 2].as_dvec3();
    let in_segment = v.mesh_position_m + v.mesh_rotation * (v.mesh_scale * vertex);
    arm.nodes.push(Node {
        name: "probe".into(),
        segment: h,
        position_m: in_segment,
    });
    let subject = Subject {
        height_m: 1.95,
        mass_kg: 70.0,
        ..Subject::default()
    };
    let scaled = scale_model(&arm, &subject).expect("scaled");
    let sv = &scaled.segments[h].more_visuals[0];
    let moved = sv.mesh_position_m + sv.mesh_rotation * (sv.mesh_scale * vertex);
    let probe = &scaled.nodes[scaled.node_index("probe").expect("probe")];
    assert!(
        moved.distance(probe.position_m) < 1e-6,
        "mesh vertex {moved} vs scaled point {}",
        probe.position_m
    );
    assert!(
        moved.distance(in_segment) > 1e-3,
        "the subject should move the vertex"
    );
}

/// The OpenSim fixture: the humerus draws `Geometry/humerus.vtp` (the
/// shipped humerus, 588 triangles, same vertices within 1e-6 m), the
/// missing radius mesh is reported and the model still renders.
#[test]
fn opensim_vtp_geometry_is_drawn_and_missing_files_reported() {
    let path = "tests/fixtures/opensim/arm2dof_meshes.osim";
    let imported = myofatigue::import::resolve(path).expect("imports");
    let report = imported.report.unsupported.join("\n");
    assert!(report.contains("missing_radius.vtp"), "{report}");
    let m = &imported.model;
    let hum = &m.segments[m.segment_index("humerus").expect("humerus")];
    let v = hum.visual.as_ref().expect("mesh visual");
    assert!(v
        .mesh
        .as_ref()
        .is_some_and(|p| p.ends_with("Geometry/humerus.vtp")));
    let rad = &m.segments[m.segment_index("radius").expect("radius")];
    assert!(
        rad.visual.as_ref().is_some_and(
            |v| v.mesh.is_none() && v.shape == myofatigue::model::VisualShape::LongBone
        ),
        "a missing mesh is left out, a procedural bone drawn instead"
    );
    let vtp =
        myofatigue::scene::mesh_file::load_mesh(v.mesh.as_ref().expect("path")).expect("vtp reads");
    let stl = myofatigue::scene::mesh_file::load(&myofatigue::scene::mesh_file::resolve_mesh(
        Path::new("meshes/humerus.stl"),
        None,
    ))
    .expect("stl");
    assert_eq!(vtp.triangle_count(), stl.triangle_count());
    let (a, b) = (vtp.bounds(), stl.bounds());
    assert!((a.min - b.min).length() < 1e-6 && (a.max - b.max).length() < 1e-6);
    let scene = build(
        m,
        &m.default_coordinates(),
        &vec![0.5; m.muscles.len()],
        ColorMode::Activity,
        &BuildOptions::default(),
    )
    .expect("scene");
    assert!(triangles(&scene) >= 588);
}

/// A muscle wholly inside a bone still shows: the frame with the muscle
/// differs from the frame without it in many pixels (the faint second
/// pass), from every camera preset.
#[test]
fn muscles_hidden_by_bones_still_show() {
    let mut bone = Scene::default();
    let id = bone.add_mesh(shapes::box_mesh(Vec3::splat(0.1)));
    bone.instances.push(MeshInstance {
        mesh: id,
        world_from_mesh: Mat4::IDENTITY,
        color: myofatigue::scene::demo::BONE_COLOR,
    });
    let mut with = bone.clone();
    with.muscles.push(MuscleDraw {
        name: "hidden".into(),
        points_world: vec![Vec3::new(0.0, -0.06, 0.0), Vec3::new(0.0, 0.06, 0.0)],
        radius_m: 0.03,
        value: 1.0,
        color: ColorMode::Activity.color(1.0),
        highlighted: false,
    });
    bone.update_bounds();
    with.bounds = bone.bounds;
    let mut r = renderer();
    for preset in [
        CameraPreset::Front,
        CameraPreset::Side,
        CameraPreset::Back,
        CameraPreset::Top,
    ] {
        let a = render(&mut r, &bone, preset, SIZE, &RenderStyle::default());
        let b = render(&mut r, &with, preset, SIZE, &RenderStyle::default());
        let differ = a
            .pixels()
            .zip(b.pixels())
            .filter(|(p, q)| (0..3).any(|k| p.0[k].abs_diff(q.0[k]) > 24))
            .count();
        assert!(differ > 400, "{preset:?}: {differ} pixels show the muscle");
    }
}
