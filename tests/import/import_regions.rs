//! Regions of imported muscles from name patterns, the default map for
//! MyoSuite and OpenSim names, user maps, unmatched muscles, and nodes added
//! on request.

use glam::DVec3;
use myofatigue::import::{
    endurance_joint_of, glob_match, resolve_with, ImportOptions, NodeSpec, RegionMap, OTHER_REGION,
};
use myofatigue::model::Pose;

/// `*` matches any run, `?` one character, case-insensitively, anchored at
/// both ends.
#[test]
fn glob_patterns_match_whole_names_case_insensitively() {
    assert!(glob_match("MF*", "MF_m1s_r"));
    assert!(glob_match("il_l*", "IL_L3_l"));
    assert!(!glob_match("IL_L*", "IL_R5_r"));
    assert!(glob_match("SUP", "sup"));
    assert!(!glob_match("SUP", "SUPSP"));
    assert!(glob_match("*_r", "BIClong_r"));
    assert!(glob_match("B?C*", "BIClong"));
    assert!(glob_match("*", ""));
    assert!(!glob_match("?", ""));
    assert!(glob_match("a*b*c", "axxbyyc"));
    assert!(!glob_match("a*b*c", "axxbyy"));
}

/// The default map sends MyoSuite and OpenSim names to the study's regions
/// (documented choices: quadratus lumborum with the lower back, psoas on its
/// own, supraspinatus to the shoulder but supinator to the forearm), with
/// endurance joints from the region.
#[test]
fn default_map_follows_the_documented_choices() {
    let map = RegionMap::default();
    let region = |n: &str| map.lookup(n).map(|(r, _)| r.to_string());
    for (name, want) in [
        ("MF_m3t.2_r", "lower_back"),
        ("IL_L2_l", "lower_back"),
        ("LTpL_L5_r", "lower_back"),
        ("QL_mid_L3-12.1_r", "lower_back"),
        ("ercspn_r", "lower_back"),
        ("LTpT_R9_l", "lower_back"),
        ("IL_R7_r", "lower_back"),
        ("TRAP_clav3_r", "upper_back"),
        ("RHOM_maj_l", "shoulder_girdle"),
        ("rect_abd_l", "abdomen"),
        ("EO4_r", "abdomen"),
        ("intobl_l", "obliquus_internus"),
        ("IO2_r", "obliquus_internus"),
        ("Ps_L2_TP_r", "psoas"),
        ("psoas_r", "psoas"),
        ("BIClong", "arm_flexor"),
        ("BRD", "arm_flexor"),
        ("TRImed", "arm_extensor"),
        ("DELTant", "shoulder"),
        ("SUPSP", "shoulder"),
        ("SUP", "forearm"),
        ("ECRB", "wrist_extensor"),
        ("FDS3", "hand"),
    ] {
        assert_eq!(region(name).as_deref(), Some(want), "{name}");
    }
    assert_eq!(map.lookup("gastroc_r"), None);
    assert_eq!(endurance_joint_of("arm_flexor"), Some("elbow"));
    assert_eq!(endurance_joint_of("lower_back"), Some("trunk"));
    assert_eq!(endurance_joint_of("other"), None);
}

/// A user map (TOML) is tried before the defaults, or replaces them; muscles
/// no rule matches get region `other` and are named in a note.
#[test]
fn user_maps_override_and_unmatched_muscles_are_reported() {
    let text = r#"
[[rules]]
pattern = "BIC*"
region = "biceps"
endurance_joint = "elbow"
"#;
    let map = RegionMap::from_toml(text, "regions.toml").unwrap();
    assert_eq!(map.lookup("BIClong"), Some(("biceps", Some("elbow"))));
    assert_eq!(map.lookup("BRA").map(|r| r.0), Some("arm_flexor"));
    let only = RegionMap::from_toml(&format!("keep_defaults = false\n{text}"), "r.toml").unwrap();
    assert_eq!(only.lookup("BRA"), None);
    let options = ImportOptions {
        regions: only,
        ..Default::default()
    };
    let imp = resolve_with("tests/fixtures/osim_features.osim", &options).unwrap();
    assert!(imp.model.muscles.iter().all(|m| m.region == OTHER_REGION));
    assert!(
        imp.report
            .notes
            .iter()
            .any(|n| n.contains("vasti") && n.contains("'other'")),
        "{:?}",
        imp.report.notes
    );
    let bad = RegionMap::from_toml("[[rules]]\npattern = \"x\"\nregoin = \"y\"\n", "bad.toml")
        .unwrap_err();
    assert!(bad.to_string().starts_with("bad.toml:3"), "{bad}");
}

/// A node asked for lands on its body at the given point (in the body's
/// own frame, re-expressed in the segment frame).
#[test]
fn requested_nodes_are_added_on_their_bodies() {
    let options = ImportOptions {
        nodes: vec![
            NodeSpec {
                name: "ankle_marker".into(),
                body: "shank".into(),
                position_m: DVec3::new(0.0, -0.43, 0.0),
            },
            NodeSpec {
                name: "nowhere".into(),
                body: "femur".into(),
                position_m: DVec3::ZERO,
            },
        ],
        ..Default::default()
    };
    let imp = resolve_with("tests/fixtures/osim_features.osim", &options).unwrap();
    let m = &imp.model;
    let n = &m.nodes[m.node_index("ankle_marker").unwrap()];
    let p = Pose::new(m, &m.default_coordinates()).unwrap();
    let foot = m.segment_index("foot").unwrap();
    // The ankle frame is at (0, -0.43, 0) of the shank: the foot's origin.
    let marker = p.point_world(n.segment, n.position_m);
    assert!((marker - p.world_from_segment[foot].translation).length() < 1e-12);
    assert!(imp
        .report
        .unsupported
        .iter()
        .any(|u| u.contains("'nowhere'")));
}
