//! Loading and validating model files: every error names file, line and item;
//! broken files never panic.

use myofatigue::model::{parse_model, ModelError};

const FIXTURE: &str = include_str!("../fixtures/arm2dof.toml");

fn err_of(text: &str) -> String {
    match parse_model(text, "broken.toml") {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle present")
        + 1
}

/// The fixture loads with its 2 coordinates, 2 segments (+ ground), 1 node and 6 muscles.
#[test]
fn fixture_loads_with_its_parts() {
    let m = parse_model(FIXTURE, "arm2dof.toml").unwrap();
    assert_eq!(m.coordinates.len(), 2);
    assert_eq!(m.segments.len(), 3);
    assert_eq!(m.segments[0].name, "ground");
    assert_eq!(m.nodes.len(), 1);
    assert_eq!(m.muscles.len(), 6);
    assert_eq!(m.muscles[0].strength_n, 624.3);
    assert_eq!(m.regions(), vec!["arm_flexor", "arm_extensor", "shoulder"]);
}

/// A strength may be given as PCSA times specific tension times a scale
/// (SCIENCE.md section 1): 10 cm^2 x 25 N/cm^2 x 2 = 500 N exactly; f0_n with
/// a scale is scaled too (987.3 x 0.5).
#[test]
fn strength_from_pcsa_specific_tension_and_scale() {
    let text = FIXTURE.replacen(
        "f0_n = 987.3",
        "pcsa_cm2 = 10.0\nspecific_tension_n_cm2 = 25.0\nstrength_scale = 2.0",
        1,
    );
    let m = parse_model(&text, "pcsa.toml").unwrap();
    let bra = m.muscles.iter().find(|m| m.name == "BRA").unwrap();
    assert_eq!(bra.strength_n, 500.0);
    let text = FIXTURE.replacen("f0_n = 987.3", "f0_n = 987.3\nstrength_scale = 0.5", 1);
    let m = parse_model(&text, "scaled.toml").unwrap();
    let bra = m.muscles.iter().find(|m| m.name == "BRA").unwrap();
    assert_eq!(bra.strength_n, 987.3 * 0.5);
}

/// A duplicated muscle name is reported with the file, the line of the
/// second muscle table and the muscle's name.
#[test]
fn duplicate_muscle_names_are_reported_with_line_and_name() {
    let text = FIXTURE.replace("name = \"BRA\"", "name = \"BIClong\"");
    let msg = err_of(&text);
    let line = text
        .match_indices("name = \"BIClong\"")
        .nth(1)
        .map(|(i, _)| text[..i].lines().count())
        .unwrap();
    assert!(msg.starts_with("broken.toml:"), "{msg}");
    assert!(
        msg.contains("muscle 'BIClong'") && msg.contains("duplicate"),
        "{msg}"
    );
    let reported: usize = msg.split(':').nth(1).unwrap().parse().unwrap();
    assert!(
        reported <= line + 1 && reported + 3 >= line,
        "reported line {reported}, muscle at {line}: {msg}"
    );
}

/// Unknown segment in a path point, a muscle with one point, a non-positive
/// mass and a non-finite number each give a clear message naming the item.
#[test]
fn semantic_errors_name_the_item() {
    let cases: Vec<(String, &str)> = vec![
        (
            FIXTURE.replace(
                "{ segment = \"radius\", position_m = [0.012",
                "{ segment = \"ulna\", position_m = [0.012",
            ),
            "unknown segment 'ulna'",
        ),
        (
            FIXTURE.replace(
                "path = [\n  { segment = \"humerus\", position_m = [0.01, -0.15, 0.0] },\n",
                "path = [\n",
            ),
            "at least two path points",
        ),
        (
            FIXTURE.replace("mass_kg = 1.2", "mass_kg = 0.0"),
            "mass_kg must be positive",
        ),
        (
            FIXTURE.replace("mass_kg = 1.2", "mass_kg = -3"),
            "segment 'radius'",
        ),
        (
            FIXTURE.replace("f0_n = 987.3", "f0_n = nan"),
            "muscle 'BRA'",
        ),
        (
            FIXTURE.replace(
                "position_m = [0.0, -0.25, 0.0]",
                "position_m = [0.0, inf, 0.0]",
            ),
            "node 'hand'",
        ),
        (
            FIXTURE.replace("parent = \"humerus\"", "parent = \"femur\""),
            "unknown parent segment 'femur'",
        ),
        (
            FIXTURE.replace(
                "coordinates = [\"elbow_flex\"]",
                "coordinates = [\"wrist\"]",
            ),
            "unknown coordinate 'wrist'",
        ),
        (
            FIXTURE.replace("node = \"hand\"", "node = \"foot\""),
            "unknown node",
        ),
        (
            FIXTURE.replace("format_version = 1", "format_version = 7"),
            "unsupported format version",
        ),
        (
            FIXTURE.replace(
                "long_axis = \"y\"\nlength_group = \"forearm\"",
                "long_axis = \"w\"\nlength_group = \"forearm\"",
            ),
            "broken.toml:",
        ),
        (
            FIXTURE.replace(
                "region = \"shoulder\"\nendurance_joint = \"shoulder\"\nf0_n = 259.9",
                "region = \"shoulder\"\nf0_n = 259.9\ncolour = 3",
            ),
            "unknown field `colour`",
        ),
    ];
    for (text, needle) in cases {
        let msg = err_of(&text);
        assert!(msg.contains(needle), "expected '{needle}' in: {msg}");
        assert!(msg.starts_with("broken.toml:"), "no file/line in: {msg}");
    }
}

/// The line reported for a non-positive mass is the line of that segment's table.
#[test]
fn bad_mass_is_reported_on_its_segment_line() {
    let text = FIXTURE.replace("mass_kg = 1.2", "mass_kg = 0.0");
    let msg = err_of(&text);
    let reported: usize = msg.split(':').nth(1).unwrap().parse().unwrap();
    let header = line_of(&text, "name = \"radius\"");
    let mass = line_of(&text, "mass_kg = 0.0");
    assert!(
        reported >= header.saturating_sub(1) && reported <= mass,
        "{reported} not in {header}..{mass}: {msg}"
    );
}

/// Joints forming a cycle (a segment whose parent chain never reaches ground) are refused.
#[test]
fn joint_cycles_are_refused() {
    let text = FIXTURE.replace("parent = \"ground\"\njoint = { type = \"revolute\", position_in_parent_m = [0.0, 1.0, 0.0]", "parent = \"radius\"\njoint = { type = \"revolute\", position_in_parent_m = [0.0, 1.0, 0.0]");
    let msg = err_of(&text);
    assert!(msg.contains("cycle"), "{msg}");
}

/// Syntax errors carry the line of the fault.
#[test]
fn syntax_errors_carry_a_line() {
    let text = FIXTURE.replace("mass_kg = 2.0", "mass_kg = = 2.0");
    let msg = err_of(&text);
    let expected = line_of(&text, "mass_kg = = 2.0");
    assert!(
        msg.starts_with(&format!("broken.toml:{expected}:")),
        "{msg}"
    );
}

/// A missing file names the path.
#[test]
fn missing_file_names_the_path() {
    let e =
        myofatigue::model::load_model_file(std::path::Path::new("no/such/model.toml")).unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }));
    assert!(e.to_string().contains("no/such/model.toml"));
}

/// Fuzz-style: every truncation of the fixture, and thousands of single-byte
/// corruptions (deterministic xorshift), load or fail with an error: never a panic.
#[test]
fn truncated_and_corrupted_files_never_panic() {
    let bytes = FIXTURE.as_bytes();
    for cut in (0..bytes.len()).step_by(7) {
        if let Ok(text) = std::str::from_utf8(&bytes[..cut]) {
            let _ = parse_model(text, "cut.toml");
        }
    }
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let alphabet = b"[]{}=\",.-0123456789eE+ \nabcxyz#";
    let mut errors = 0;
    for _ in 0..3000 {
        let mut b = bytes.to_vec();
        for _ in 0..(1 + next() % 4) {
            let pos = (next() as usize) % b.len();
            b[pos] = alphabet[(next() as usize) % alphabet.len()];
        }
        if let Ok(text) = String::from_utf8(b) {
            if parse_model(&text, "fuzz.toml").is_err() {
                errors += 1;
            }
        }
    }
    assert!(
        errors > 1000,
        "corruptions should mostly be caught, got {errors}"
    );
}
