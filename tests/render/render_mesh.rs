//! Bone meshes from STL files in model `visual`s.

use crate::common;

use common::{count_near, render, renderer, to_u8};
use myofatigue::model::{load_model_file, scaling::scale_model, Subject};
use myofatigue::render::{CameraPreset, RenderStyle};
use myofatigue::scene::demo::BONE_COLOR;
use myofatigue::scene::{build, BuildOptions, ColorMode};
use std::path::{Path, PathBuf};

fn model_with_mesh(dir: &Path, mesh: &str, scale: &str) -> PathBuf {
    let text = format!(
        r#"format_version = 2
name = "mesh-test"
[[coordinates]]
name = "swing"
[[segments]]
name = "bone"
parent = "ground"
joint = {{ type = "revolute", coordinates = ["swing"] }}
mass_kg = 2.0
inertia_kg_m2 = [0.01, 0.01, 0.01, 0, 0, 0]
length_m = 0.3
long_axis = "y"
visual = {{ shape = "mesh", mesh = "{mesh}", mesh_scale = {scale} }}
"#
    );
    let path = dir.join("model.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("myofatigue-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// An ASCII STL tetrahedron next to the model file is read relative to it:
/// 4 triangles, unit vertex normals, scaled by `mesh_scale` and by the
/// subject's scaling.
#[test]
fn stl_meshes_are_read_relative_to_the_model_file_and_scaled() {
    let dir = temp_dir("stl");
    let stl = "solid t\n".to_string()
        + &[
            [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
            [[0, 0, 0], [0, 0, 1], [1, 0, 0]],
            [[0, 0, 0], [0, 1, 0], [0, 0, 1]],
            [[1, 0, 0], [0, 0, 1], [0, 1, 0]],
        ]
        .iter()
        .map(|f| {
            let v: Vec<String> = f
                .iter()
                .map(|p| format!("vertex {} {} {}", p[0], p[1], p[2]))
                .collect();
            format!(
                "facet normal 0 0 0\nouter loop\n{}\nendloop\nendfacet\n",
                v.join("\n")
            )
        })
        .collect::<String>()
        + "endsolid t\n";
    std::fs::write(dir.join("tet.stl"), stl).unwrap();
    let model = load_model_file(&model_with_mesh(&dir, "tet.stl", "[0.1, 0.2, 0.1]")).unwrap();
    let scene = build(
        &model,
        &[0.0],
        &[],
        ColorMode::Activity,
        &BuildOptions::default(),
    )
    .unwrap();
    let mesh = scene
        .meshes
        .iter()
        .find(|m| m.indices.len() == 12)
        .expect("tetrahedron mesh");
    assert!(mesh.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-5));
    let taller = scale_model(
        &model,
        &Subject {
            height_m: 1.77 * 1.2,
            ..Subject::default()
        },
    )
    .unwrap();
    let v = taller.segments[1].visual.as_ref().unwrap();
    assert!(
        (v.mesh_scale.y - 0.2 * 1.2).abs() < 1e-12,
        "{}",
        v.mesh_scale
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A missing or broken mesh file fails the scene with the file named.
#[test]
fn missing_or_broken_mesh_files_are_named() {
    let dir = temp_dir("stl-bad");
    let scene_error = |file: &str| {
        let model = load_model_file(&model_with_mesh(&dir, file, "[1, 1, 1]")).unwrap();
        build(
            &model,
            &[0.0],
            &[],
            ColorMode::Activity,
            &BuildOptions::default(),
        )
        .unwrap_err()
        .to_string()
    };
    let e = scene_error("nope.stl");
    assert!(e.contains("nope.stl"), "{e}");
    std::fs::write(dir.join("bad.stl"), "solid x\nfacet garbage\n").unwrap();
    let e = scene_error("bad.stl");
    assert!(e.contains("bad.stl"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The published humerus mesh (MyoSuite, binary STL) renders as a bone:
/// its 588 triangles and a frame with bone-coloured pixels.
#[test]
fn published_bone_mesh_renders() {
    let stl = Path::new("../shared/data/mjcf/meshes/humerus.stl");
    if !stl.exists() {
        eprintln!("notice: ../shared/data absent, skipping the published-mesh render");
        return;
    }
    let dir = temp_dir("stl-humerus");
    let abs = std::fs::canonicalize(stl).unwrap();
    let model =
        load_model_file(&model_with_mesh(&dir, abs.to_str().unwrap(), "[1, 1, 1]")).unwrap();
    let scene = build(
        &model,
        &[0.0],
        &[],
        ColorMode::Activity,
        &BuildOptions::default(),
    )
    .unwrap();
    // 29 484 bytes of binary STL: (29484 - 84) / 50 = 588 triangles.
    assert!(scene.meshes.iter().any(|m| m.indices.len() == 3 * 588));
    let mut r = renderer();
    let img = render(
        &mut r,
        &scene,
        CameraPreset::Front,
        (240, 320),
        &RenderStyle::default(),
    );
    let bone = count_near(&img, to_u8(BONE_COLOR), 60);
    assert!(bone > 1500, "{bone} bone pixels");
    std::fs::remove_dir_all(&dir).unwrap();
}
