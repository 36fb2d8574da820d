//! Converting imported models to our TOML format: the file reads back with
//! the same lengths and moment arms, keeps the source's licence and
//! attribution, points at the meshes relative to itself and is written
//! atomically.

use myofatigue::import::{import_mjcf, resolve, ImportOptions, Imported};
use myofatigue::model::{
    kinematics::total_moment_arms, load_model_file, muscle_length, write_model_file, Model, Pose,
};
use std::path::{Path, PathBuf};

fn present(p: &str) -> bool {
    if Path::new(p).exists() {
        true
    } else {
        eprintln!("{p} not found: skipping");
        false
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mf_convert_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Lengths and total moment arms of two models agree within `tol` at
/// poses that move every independent coordinate.
fn assert_same(a: &Model, b: &Model, tol: f64) {
    assert_eq!(a.muscles.len(), b.muscles.len());
    assert_eq!(a.coordinates.len(), b.coordinates.len());
    let ind = a.independent_coordinates();
    for step in 0..4 {
        let mut q = a.default_coordinates();
        for (k, &i) in ind.iter().enumerate() {
            let c = &a.coordinates[i];
            let (lo, hi) = c.range_rad.unwrap_or((-0.5, 0.5));
            let t = ((k + step) % 4) as f64 / 4.0 + 0.1;
            q[i] = lo + (hi - lo) * t;
        }
        a.apply_couplings(&mut q, None, None);
        let pa = Pose::new(a, &q).unwrap();
        let pb = Pose::new(b, &q).unwrap();
        for i in 0..a.muscles.len() {
            assert_eq!(a.muscles[i].name, b.muscles[i].name);
            let (la, lb) = (muscle_length(a, &pa, i), muscle_length(b, &pb, i));
            assert!((la - lb).abs() < tol, "{}: {la} vs {lb}", a.muscles[i].name);
            for ((ca, ra), (cb, rb)) in total_moment_arms(a, &pa, i)
                .iter()
                .zip(total_moment_arms(b, &pb, i))
            {
                assert_eq!(*ca, cb);
                assert!(
                    (ra - rb).abs() < tol,
                    "{} about {ca}: {ra} vs {rb}",
                    a.muscles[i].name
                );
            }
            assert_eq!(a.muscles[i].strength_n, b.muscles[i].strength_n);
            assert_eq!(a.muscles[i].region, b.muscles[i].region);
        }
    }
}

fn convert(imp: &Imported, out: &Path) -> Model {
    let mut header = vec!["test conversion".to_string()];
    header.extend(imp.attribution.iter().cloned());
    write_model_file(&imp.model, out, &header).unwrap();
    load_model_file(out).unwrap_or_else(|e| panic!("{e}"))
}

/// MyoTorso converted to TOML reads back with the same lengths and moment
/// arms (1e-12 m) at four poses, its Apache-2.0 licence text and
/// attribution in the header and the `license` field, and mesh paths
/// relative to the file that lead to the STL files.
#[test]
fn converted_torso_reads_back_with_the_same_geometry_and_its_licence() {
    if !present("../shared/data/mjcf/torso") {
        return;
    }
    let imp = resolve("../shared/data/mjcf/torso").unwrap();
    let dir = scratch("torso");
    let out = dir.join("myotorso.toml");
    let back = convert(&imp, &out);
    assert_same(&imp.model, &back, 1e-12);
    let text = std::fs::read_to_string(&out).unwrap();
    let license = back.license.as_deref().unwrap();
    assert!(license.contains("Apache License"), "licence text kept");
    assert!(
        license.contains("TERMS AND CONDITIONS"),
        "full licence text kept"
    );
    assert!(license.contains("Walia"), "README attribution kept");
    assert!(text.starts_with("# test conversion"));
    assert!(
        text.contains("# Copyright 2024")
            || text.contains("#   Copyright 2024")
            || text.contains("Copyright 2024")
    );
    let torso = &back.segments[back.segment_index("torso").unwrap()];
    let mesh = torso.visual.as_ref().unwrap().mesh.as_ref().unwrap();
    assert!(mesh.is_relative(), "{}", mesh.display());
    assert!(
        out.parent().unwrap().join(mesh).is_file(),
        "{}",
        mesh.display()
    );
    // Written atomically: nothing else left in the folder.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The MyoArm manifest and the OpenSim arm convert and read back with the
/// same geometry (1e-12 m); the OpenSim hand load survives as a node with
/// its default load.
#[test]
fn converted_arm_models_read_back_with_the_same_geometry() {
    let dir = scratch("arms");
    if present("../shared/data/mjcf/arm") {
        let imp = import_mjcf(
            Path::new("tests/fixtures/myoarm.mjcf.toml"),
            &ImportOptions::default(),
        )
        .unwrap();
        let back = convert(&imp, &dir.join("myoarm.toml"));
        assert_same(&imp.model, &back, 1e-12);
    }
    if present("../shared/data/opensim") {
        let imp = resolve("../shared/data/opensim/arm2dof_Millard.osim").unwrap();
        let back = convert(&imp, &dir.join("arm2dof.toml"));
        assert_same(&imp.model, &back, 1e-12);
        assert_eq!(back.default_loads, imp.model.default_loads);
        assert_eq!(back.nodes, imp.model.nodes);
    }
    let imp = resolve("tests/fixtures/osim_features.osim").unwrap();
    let back = convert(&imp, &dir.join("features.toml"));
    assert_same(&imp.model, &back, 1e-12);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Writing into a folder that does not exist fails with the path named and
/// leaves no file behind.
#[test]
fn writing_into_a_missing_folder_names_the_path() {
    let imp = resolve("tests/fixtures/osim_features.osim").unwrap();
    let out = std::env::temp_dir()
        .join("mf_no_such_dir_xyz")
        .join("m.toml");
    let e = write_model_file(&imp.model, &out, &[]).unwrap_err();
    assert!(e.to_string().contains("mf_no_such_dir_xyz"), "{e}");
    assert!(!out.exists());
}
