//! myofatigue: a workbench for muscle fatigue in musculoskeletal models.
//!
//! The layers follow `DESIGN.md`; data flows one way:
//! model -> dynamics -> recruitment -> fatigue -> sim, with `emg` beside them.
//! Nothing in these numeric layers knows about GPU or UI types.

pub mod app;
pub mod atomic;
pub mod dynamics;
pub mod emg;
pub mod fatigue;
pub mod import;
pub mod input;
pub mod model;
pub mod protocol;
pub mod recruitment;
pub mod render;
pub mod scene;
pub mod sim;

/// An error and its causes in one line, each cause said once: a cause whose
/// text the line already holds (an error that repeats its source) is left
/// out. What the workbench shows; the command line does the same with
/// anyhow's chain.
pub fn error_chain(err: &dyn std::error::Error) -> String {
    let mut line = String::new();
    let mut cause: Option<&dyn std::error::Error> = Some(err);
    while let Some(e) = cause {
        let text = e.to_string();
        if !line.contains(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
        cause = e.source();
    }
    line
}

/// The layers of `docs/ARCHITECTURE.md`, lowest first: a module may name
/// (`crate::...`) only modules of a lower layer, or of its own layer where
/// the table groups several.
#[cfg(test)]
const LAYERS: &[&[&str]] = &[
    &["atomic", "input"],
    &["recruitment", "fatigue", "emg"],
    &["model", "protocol"],
    &["dynamics"],
    &["import"],
    &["sim"],
    &["scene"],
    &["render"],
    &["app"],
];

#[cfg(test)]
mod layering {
    use super::LAYERS;
    use std::path::{Path, PathBuf};

    fn layer_of(module: &str) -> Option<usize> {
        LAYERS.iter().position(|l| l.contains(&module))
    }

    fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).expect("src is readable").flatten() {
            let path = entry.path();
            if path.is_dir() {
                rust_files(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }

    /// No module names a module of a higher layer (comments aside): every
    /// `crate::<module>` in the library's code points down or sideways
    /// within its layer, and every library module has a layer.
    #[test]
    fn imports_point_down_only() {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        let mut upward = Vec::new();
        for file in &files {
            let rel = file.strip_prefix(&src).expect("under src");
            let top = rel
                .components()
                .next()
                .and_then(|c| c.as_os_str().to_str())
                .map(|s| s.trim_end_matches(".rs").to_string())
                .unwrap_or_default();
            if matches!(top.as_str(), "lib" | "main" | "cli") {
                continue;
            }
            let own = layer_of(&top).unwrap_or_else(|| panic!("module {top} has no layer"));
            let text = std::fs::read_to_string(file).expect("readable");
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for (at, _) in code.match_indices("crate::") {
                    let name: String = code[at + 7..]
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if let Some(theirs) = layer_of(&name) {
                        if theirs > own {
                            upward.push(format!("{}:{}: {top} names {name}", rel.display(), n + 1));
                        }
                    }
                }
            }
        }
        assert!(
            upward.is_empty(),
            "imports that point up:\n{}",
            upward.join("\n")
        );
    }
}
