//! myofatigue: a workbench for muscle fatigue in musculoskeletal models.
//!
//! The layers follow `DESIGN.md`; data flows one way:
//! model -> dynamics -> recruitment -> fatigue -> sim, with `emg` beside them.
//! Nothing in these numeric layers knows about GPU or UI types.

pub mod app;
pub mod atomic;
pub mod cohort;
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
    &["cohort"],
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

    /// The module path of a file under `src` (`model/file/mod.rs` ->
    /// `["model", "file"]`), and whether it is a folder's `mod.rs` (or the
    /// crate root), whose `super` is one step shorter.
    fn module_path(rel: &Path) -> (Vec<String>, bool) {
        let mut parts: Vec<String> = rel
            .iter()
            .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
            .collect();
        let folder = matches!(
            parts.last().map(String::as_str),
            Some("mod" | "lib" | "main")
        );
        if folder {
            parts.pop();
        }
        (parts, folder)
    }

    /// The module paths a line names through `crate::` or `super::`,
    /// including each name of a `{a, b::c}` group that follows.
    fn named_paths(code: &str, own: &[String], folder: bool) -> Vec<Vec<String>> {
        let word = |s: &str| -> String {
            s.chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect()
        };
        let mut out = Vec::new();
        for start in ["crate::", "super::"] {
            for (at, _) in code.match_indices(start) {
                if at > 0
                    && code[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == ':')
                {
                    continue;
                }
                let mut rest = &code[at..];
                let mut base: Vec<String> = if start == "crate::" {
                    rest = &rest[7..];
                    Vec::new()
                } else {
                    let mut b = own.to_vec();
                    if !folder {
                        b.pop();
                    }
                    while let Some(r) = rest.strip_prefix("super::") {
                        rest = r;
                        b.pop();
                    }
                    // The first `super` of a file goes to its parent module,
                    // counted above by dropping the file's own name.
                    b
                };
                loop {
                    if let Some(group) = rest.strip_prefix('{') {
                        let inner = group.split('}').next().unwrap_or("");
                        for item in inner.split(',') {
                            let mut p = base.clone();
                            p.extend(item.trim().split("::").map(word).filter(|w| !w.is_empty()));
                            out.push(p);
                        }
                        break;
                    }
                    let w = word(rest);
                    if w.is_empty() {
                        out.push(base);
                        break;
                    }
                    rest = &rest[w.len()..];
                    base.push(w);
                    match rest.strip_prefix("::") {
                        Some(r) => rest = r,
                        None => {
                            out.push(base);
                            break;
                        }
                    }
                }
            }
        }
        out
    }

    /// Files that import each other in a circle (directly or through others):
    /// each strongly connected component of the file import graph. The ties
    /// still to untie are listed in docs/ARCHITECTURE.md; this list must
    /// match the code, so a new circle fails, and so does an untied one left
    /// on the list.
    #[test]
    fn files_import_each_other_in_no_circle_but_the_known_ones() {
        const KNOWN: &[&[&str]] = &[];
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        let rels: Vec<PathBuf> = files
            .iter()
            .map(|f| f.strip_prefix(&src).expect("under src").to_path_buf())
            .collect();
        let modules: Vec<(Vec<String>, bool)> = rels.iter().map(|r| module_path(r)).collect();
        let find = |path: &[String]| -> Option<usize> {
            (1..=path.len())
                .rev()
                .find_map(|n| modules.iter().position(|(m, _)| m.as_slice() == &path[..n]))
        };
        let mut edges: Vec<Vec<usize>> = vec![Vec::new(); files.len()];
        for (i, file) in files.iter().enumerate() {
            let text = std::fs::read_to_string(file).expect("readable");
            // Unit tests may reach anywhere in their own module.
            let code = text.split("#[cfg(test)]\nmod tests").next().unwrap_or("");
            let (own, folder) = &modules[i];
            for line in code.lines() {
                let line = line.split("//").next().unwrap_or("");
                for path in named_paths(line, own, *folder) {
                    if let Some(j) = find(&path) {
                        if j != i && !edges[i].contains(&j) {
                            edges[i].push(j);
                        }
                    }
                }
            }
        }
        // Strongly connected components (Tarjan), iteratively small enough
        // for a few hundred files to recurse.
        struct Tarjan<'a> {
            edges: &'a [Vec<usize>],
            index: Vec<Option<usize>>,
            low: Vec<usize>,
            stack: Vec<usize>,
            on_stack: Vec<bool>,
            next: usize,
            components: Vec<Vec<usize>>,
        }
        impl Tarjan<'_> {
            fn visit(&mut self, v: usize) {
                self.index[v] = Some(self.next);
                self.low[v] = self.next;
                self.next += 1;
                self.stack.push(v);
                self.on_stack[v] = true;
                for k in 0..self.edges[v].len() {
                    let w = self.edges[v][k];
                    match self.index[w] {
                        None => {
                            self.visit(w);
                            self.low[v] = self.low[v].min(self.low[w]);
                        }
                        Some(iw) if self.on_stack[w] => self.low[v] = self.low[v].min(iw),
                        Some(_) => {}
                    }
                }
                if Some(self.low[v]) == self.index[v] {
                    let mut c = Vec::new();
                    while let Some(w) = self.stack.pop() {
                        self.on_stack[w] = false;
                        c.push(w);
                        if w == v {
                            break;
                        }
                    }
                    if c.len() > 1 {
                        self.components.push(c);
                    }
                }
            }
        }
        let n = files.len();
        let mut t = Tarjan {
            edges: &edges,
            index: vec![None; n],
            low: vec![0; n],
            stack: Vec::new(),
            on_stack: vec![false; n],
            next: 0,
            components: Vec::new(),
        };
        for v in 0..n {
            if t.index[v].is_none() {
                t.visit(v);
            }
        }
        let mut found: Vec<Vec<String>> = t
            .components
            .iter()
            .map(|c| {
                let mut names: Vec<String> =
                    c.iter().map(|&i| rels[i].display().to_string()).collect();
                names.sort();
                names
            })
            .collect();
        found.sort();
        let mut known: Vec<Vec<String>> = KNOWN
            .iter()
            .map(|c| {
                let mut names: Vec<String> = c.iter().map(|s| s.to_string()).collect();
                names.sort();
                names
            })
            .collect();
        known.sort();
        assert_eq!(found, known, "files that import each other in a circle");
    }
}
