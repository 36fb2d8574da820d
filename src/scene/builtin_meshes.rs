//! The bone meshes shipped with the built-in models (`assets/meshes/`,
//! decimated from MyoSuite by `examples/decimate_meshes.rs`), embedded at
//! compile time like the models themselves. Built-in models name them
//! `meshes/<file>`.

/// File name and bytes (binary STL) of every shipped mesh.
const MESHES: &[(&str, &[u8])] = &[
    ("1mc.stl", include_bytes!("../../assets/meshes/1mc.stl")),
    (
        "2distph.stl",
        include_bytes!("../../assets/meshes/2distph.stl"),
    ),
    ("2mc.stl", include_bytes!("../../assets/meshes/2mc.stl")),
    (
        "2midph.stl",
        include_bytes!("../../assets/meshes/2midph.stl"),
    ),
    (
        "2proxph.stl",
        include_bytes!("../../assets/meshes/2proxph.stl"),
    ),
    (
        "3distph.stl",
        include_bytes!("../../assets/meshes/3distph.stl"),
    ),
    ("3mc.stl", include_bytes!("../../assets/meshes/3mc.stl")),
    (
        "3midph.stl",
        include_bytes!("../../assets/meshes/3midph.stl"),
    ),
    (
        "3proxph.stl",
        include_bytes!("../../assets/meshes/3proxph.stl"),
    ),
    (
        "4distph.stl",
        include_bytes!("../../assets/meshes/4distph.stl"),
    ),
    ("4mc.stl", include_bytes!("../../assets/meshes/4mc.stl")),
    (
        "4midph.stl",
        include_bytes!("../../assets/meshes/4midph.stl"),
    ),
    (
        "4proxph.stl",
        include_bytes!("../../assets/meshes/4proxph.stl"),
    ),
    (
        "5distph.stl",
        include_bytes!("../../assets/meshes/5distph.stl"),
    ),
    ("5mc.stl", include_bytes!("../../assets/meshes/5mc.stl")),
    (
        "5midph.stl",
        include_bytes!("../../assets/meshes/5midph.stl"),
    ),
    (
        "5proxph.stl",
        include_bytes!("../../assets/meshes/5proxph.stl"),
    ),
    (
        "capitate.stl",
        include_bytes!("../../assets/meshes/capitate.stl"),
    ),
    (
        "clavicle.stl",
        include_bytes!("../../assets/meshes/clavicle.stl"),
    ),
    (
        "hamate.stl",
        include_bytes!("../../assets/meshes/hamate.stl"),
    ),
    (
        "humerus.stl",
        include_bytes!("../../assets/meshes/humerus.stl"),
    ),
    (
        "lumbar1.stl",
        include_bytes!("../../assets/meshes/lumbar1.stl"),
    ),
    (
        "lumbar2.stl",
        include_bytes!("../../assets/meshes/lumbar2.stl"),
    ),
    (
        "lumbar3.stl",
        include_bytes!("../../assets/meshes/lumbar3.stl"),
    ),
    (
        "lumbar4.stl",
        include_bytes!("../../assets/meshes/lumbar4.stl"),
    ),
    (
        "lumbar5.stl",
        include_bytes!("../../assets/meshes/lumbar5.stl"),
    ),
    (
        "lunate.stl",
        include_bytes!("../../assets/meshes/lunate.stl"),
    ),
    (
        "pisiform.stl",
        include_bytes!("../../assets/meshes/pisiform.stl"),
    ),
    (
        "radius.stl",
        include_bytes!("../../assets/meshes/radius.stl"),
    ),
    (
        "sacrum.stl",
        include_bytes!("../../assets/meshes/sacrum.stl"),
    ),
    (
        "scaphoid.stl",
        include_bytes!("../../assets/meshes/scaphoid.stl"),
    ),
    (
        "scapula.stl",
        include_bytes!("../../assets/meshes/scapula.stl"),
    ),
    (
        "thoracic10_s.stl",
        include_bytes!("../../assets/meshes/thoracic10_s.stl"),
    ),
    (
        "thoracic11_s.stl",
        include_bytes!("../../assets/meshes/thoracic11_s.stl"),
    ),
    (
        "thoracic12_s.stl",
        include_bytes!("../../assets/meshes/thoracic12_s.stl"),
    ),
    (
        "thoracic1_s.stl",
        include_bytes!("../../assets/meshes/thoracic1_s.stl"),
    ),
    (
        "thoracic2_s.stl",
        include_bytes!("../../assets/meshes/thoracic2_s.stl"),
    ),
    (
        "thoracic3_s.stl",
        include_bytes!("../../assets/meshes/thoracic3_s.stl"),
    ),
    (
        "thoracic4_s.stl",
        include_bytes!("../../assets/meshes/thoracic4_s.stl"),
    ),
    (
        "thoracic5_s.stl",
        include_bytes!("../../assets/meshes/thoracic5_s.stl"),
    ),
    (
        "thoracic6_s.stl",
        include_bytes!("../../assets/meshes/thoracic6_s.stl"),
    ),
    (
        "thoracic7_s.stl",
        include_bytes!("../../assets/meshes/thoracic7_s.stl"),
    ),
    (
        "thoracic8_s.stl",
        include_bytes!("../../assets/meshes/thoracic8_s.stl"),
    ),
    (
        "thoracic9_s.stl",
        include_bytes!("../../assets/meshes/thoracic9_s.stl"),
    ),
    (
        "thorax.stl",
        include_bytes!("../../assets/meshes/thorax.stl"),
    ),
    (
        "thumbdist.stl",
        include_bytes!("../../assets/meshes/thumbdist.stl"),
    ),
    (
        "thumbprox.stl",
        include_bytes!("../../assets/meshes/thumbprox.stl"),
    ),
    (
        "trapezium.stl",
        include_bytes!("../../assets/meshes/trapezium.stl"),
    ),
    (
        "trapezoid.stl",
        include_bytes!("../../assets/meshes/trapezoid.stl"),
    ),
    (
        "triquetrum.stl",
        include_bytes!("../../assets/meshes/triquetrum.stl"),
    ),
    ("ulna.stl", include_bytes!("../../assets/meshes/ulna.stl")),
];

/// The bytes of the shipped mesh a model names `meshes/<file>` (or just
/// `<file>`), if there is one.
pub fn builtin_mesh(path: &std::path::Path) -> Option<&'static [u8]> {
    let mut parts = path.components();
    let file = parts.next_back()?.as_os_str().to_str()?;
    match parts.next_back() {
        None => {}
        Some(dir) if dir.as_os_str() == "meshes" && parts.next_back().is_none() => {}
        Some(_) => return None,
    }
    MESHES.iter().find(|(n, _)| *n == file).map(|(_, b)| *b)
}

/// Names of the shipped meshes.
pub fn builtin_mesh_names() -> impl Iterator<Item = &'static str> {
    MESHES.iter().map(|(n, _)| *n)
}
