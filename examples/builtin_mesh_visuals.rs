//! Computes the bone-mesh placements of the built-in arm from MyoSuite
//! (`import::mesh_placement`) and writes them into `assets/models/arm.toml`
//! as each segment's `more_visuals` (nothing else in the file changes).
//! The trunk's placements are a step of its recipe
//! (`import::recipe::trunk`, `myofatigue model build-builtin`), which
//! writes the whole file.
//!
//! ```text
//! cargo run --release --example builtin_mesh_visuals [-- ../shared/data/mjcf]
//! ```

use myofatigue::import::mesh_placement::{
    import_myosuite_sources, segment_mesh_visuals, with_mesh_visuals, ARM_MESH_MAP,
};
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/data/mjcf"));
    for (name, map) in [("arm", ARM_MESH_MAP)] {
        let sources = import_myosuite_sources(&dir, map)?;
        let refs: Vec<_> = sources.iter().collect();
        let builtin = myofatigue::model::load_builtin(name)?;
        let placements = segment_mesh_visuals(&builtin, &refs, map)?;
        for (seg, v) in &placements {
            println!("{name}/{seg}: {} meshes", v.len());
        }
        let path = PathBuf::from(format!("assets/models/{name}.toml"));
        let text = std::fs::read_to_string(&path)?;
        let new = with_mesh_visuals(&text, &placements)?;
        myofatigue::atomic::write_atomically(&path, |w| w.write_all(new.as_bytes()))?;
    }
    Ok(())
}
