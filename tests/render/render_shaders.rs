//! Every WGSL shader parses and validates with naga, and the renderer
//! embeds exactly the shaders in `shaders/`.

use std::path::Path;

fn validate(name: &str, source: &str) -> Result<(), String> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| format!("{name}: parse error:\n{}", e.emit_to_string(source)))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .map_err(|e| format!("{name}: invalid:\n{}", e.emit_to_string(source)))?;
    Ok(())
}

/// Each file in `shaders/` parses and passes naga's full validation with no
/// optional capabilities (so it runs on every wgpu backend).
#[test]
fn every_shader_file_validates() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut count = 0;
    let mut errors = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("shaders folder") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "wgsl") {
            let source = std::fs::read_to_string(&path).expect("read shader");
            if let Err(e) = validate(&path.display().to_string(), &source) {
                errors.push(e);
            }
            count += 1;
        }
    }
    assert!(errors.is_empty(), "{}", errors.join("\n"));
    assert!(count >= 4, "only {count} shaders found");
}

/// The embedded shader list names every file in `shaders/` and its sources
/// are the files' current contents.
#[test]
fn embedded_shaders_are_the_files() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .expect("shaders folder")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".wgsl"))
        .collect();
    files.sort();
    let mut embedded: Vec<String> = myofatigue::render::SHADERS
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    embedded.sort();
    assert_eq!(files, embedded);
    for (name, source) in myofatigue::render::SHADERS {
        let on_disk = std::fs::read_to_string(dir.join(name)).expect("read");
        assert_eq!(on_disk, source, "{name}");
    }
}

/// The validator rejects a broken shader, so the test above can fail.
#[test]
fn a_broken_shader_is_rejected() {
    let broken = "@fragment fn fs_main() -> @location(0) vec4<f32> { return vec3<f32>(1.0); }";
    assert!(validate("broken", broken).is_err());
}
