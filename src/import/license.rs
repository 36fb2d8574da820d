//! Licence and attribution text that must travel with a derived model: the
//! source files' leading comments (copyright, authors, licence notice), the
//! attribution sections of a README next to them, and the full text of a
//! LICENSE file in their folder or the folders above.

use std::path::{Path, PathBuf};

/// Collected licence and attribution text.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Attribution {
    /// Short attribution lines (for a file header).
    pub lines: Vec<String>,
    /// Full licence text found next to the sources, if any.
    pub license_text: Option<String>,
    pub license_file: Option<PathBuf>,
}

impl Attribution {
    /// The text for a model's `license` field: attribution, then the licence.
    pub fn license_field(&self) -> Option<String> {
        if self.lines.is_empty() && self.license_text.is_none() {
            return None;
        }
        let mut out = self.lines.join("\n");
        if let Some(t) = &self.license_text {
            if !out.is_empty() {
                out.push_str("\n\n");
            }
            out.push_str("Licence text");
            if let Some(f) = &self.license_file {
                if let Some(name) = f.file_name() {
                    out.push_str(&format!(" ({})", name.to_string_lossy()));
                }
            }
            out.push_str(":\n\n");
            out.push_str(t.trim_end());
        }
        Some(out)
    }
}

const ATTRIBUTION_WORDS: &[&str] = &[
    "copyright",
    "license",
    "licence",
    "author",
    "model",
    "source",
    "modified",
];

/// Keep comments that look like licence or attribution notices.
pub fn from_comments(comments: &[String], out: &mut Attribution) {
    for c in comments {
        let lower = c.to_ascii_lowercase();
        if !ATTRIBUTION_WORDS.iter().any(|w| lower.contains(w)) {
            continue;
        }
        let text: Vec<String> = c
            .lines()
            .map(|l| {
                l.trim_end()
                    .trim_start_matches(['=', '-'])
                    .trim_end_matches(['=', '-'])
                    .trim_end()
                    .to_string()
            })
            .filter(|l| !l.trim().is_empty())
            .collect();
        for l in text {
            if !out.lines.contains(&l) {
                out.lines.push(l);
            }
        }
    }
}

/// Title and attribution sections (reference, source, citation, licence,
/// authors) of a README.
pub fn from_readme(path: &Path, out: &mut Attribution) {
    let Ok(text) = crate::input::read_text(path) else {
        return;
    };
    let mut keep = false;
    let mut lines = vec![format!("From {}:", path.display())];
    for l in text.lines() {
        if let Some(h) = l.strip_prefix('#') {
            let h = h.trim_start_matches('#').trim().to_ascii_lowercase();
            let level = l.chars().take_while(|&c| c == '#').count();
            if level == 1 {
                lines.push(l.trim().to_string());
                keep = false;
                continue;
            }
            keep = [
                "reference",
                "source",
                "citation",
                "licen",
                "author",
                "attribution",
            ]
            .iter()
            .any(|w| h.contains(w));
        }
        if keep && !l.trim().is_empty() {
            lines.push(l.trim_end().to_string());
        }
    }
    if lines.len() > 1 {
        out.lines.extend(lines);
    }
}

/// A LICENSE file in `dir` or up to two folders above.
pub fn find_license(dir: &Path, out: &mut Attribution) {
    for d in dir.ancestors().take(3) {
        for name in ["LICENSE", "LICENSE.txt", "LICENSE.md", "LICENCE", "COPYING"] {
            let p = d.join(name);
            if let Ok(t) = crate::input::read_text(&p) {
                out.license_text = Some(t);
                out.license_file = Some(p);
                return;
            }
        }
    }
}

/// Attribution for sources in `dirs` with the given leading comments.
pub fn collect(dirs: &[PathBuf], comments: &[Vec<String>]) -> Attribution {
    let mut a = Attribution::default();
    for c in comments {
        from_comments(c, &mut a);
    }
    let mut seen: Vec<PathBuf> = Vec::new();
    for d in dirs {
        if seen.contains(d) {
            continue;
        }
        seen.push(d.clone());
        from_readme(&d.join("README.md"), &mut a);
    }
    if let Some(d) = dirs.first() {
        find_license(d, &mut a);
    }
    a
}
