//! An owned XML element tree with the file and line of every element, read
//! with `roxmltree`; MJCF `<include>` elements are spliced in while reading.
//! Attribute helpers turn bad values into errors naming file, line and item.

use crate::model::ModelError;
use glam::DVec3;
use std::path::{Path, PathBuf};

/// One element: tag, attributes in file order, children, and where it came from.
#[derive(Debug, Clone)]
pub struct Elem {
    pub tag: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Elem>,
    /// Text content (concatenated text children), trimmed.
    pub text: String,
    /// Index into [`XmlFiles::paths`].
    pub file: usize,
    pub line: usize,
}

/// The files an element tree was read from.
#[derive(Debug, Clone, Default)]
pub struct XmlFiles {
    pub paths: Vec<PathBuf>,
    /// Leading comments of each file (licence and attribution headers).
    pub comments: Vec<Vec<String>>,
}

impl XmlFiles {
    pub fn name(&self, file: usize) -> String {
        self.paths
            .get(file)
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "?".into())
    }
}

impl Elem {
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    pub fn children_named<'a>(&'a self, tag: &'a str) -> impl Iterator<Item = &'a Elem> + 'a {
        self.children.iter().filter(move |c| c.tag == tag)
    }

    pub fn child(&self, tag: &str) -> Option<&Elem> {
        self.children.iter().find(|c| c.tag == tag)
    }

    /// Text of a child element, trimmed.
    pub fn child_text(&self, tag: &str) -> Option<&str> {
        self.child(tag).map(|c| c.text.as_str())
    }
}

/// Error located at an element.
pub fn err_at(
    files: &XmlFiles,
    e: &Elem,
    item: impl Into<String>,
    message: impl Into<String>,
) -> ModelError {
    ModelError::Invalid {
        file: files.name(e.file),
        line: e.line,
        item: item.into(),
        message: message.into(),
    }
}

/// Parse numbers separated by whitespace.
pub fn parse_numbers(text: &str) -> Option<Vec<f64>> {
    text.split_whitespace()
        .map(|t| t.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect()
}

/// Read an attribute as exactly `n` numbers: MuJoCo refuses fixed-size
/// attributes with more data ("attribute 'pos' has too much data") or less.
pub fn numbers_attr(
    files: &XmlFiles,
    e: &Elem,
    item: &str,
    name: &str,
    value: &str,
    n: usize,
) -> Result<Vec<f64>, ModelError> {
    numbers_attr_between(files, e, item, name, value, n, n)
}

/// Read an attribute as `min..=max` finite numbers.
pub fn numbers_attr_between(
    files: &XmlFiles,
    e: &Elem,
    item: &str,
    name: &str,
    value: &str,
    min: usize,
    max: usize,
) -> Result<Vec<f64>, ModelError> {
    let v = parse_numbers(value).ok_or_else(|| {
        err_at(
            files,
            e,
            item,
            format!("{name}=\"{value}\" is not a list of finite numbers"),
        )
    })?;
    if v.len() < min || v.len() > max {
        let want = match (min, max) {
            (a, b) if a == b => format!("exactly {a}"),
            (a, usize::MAX) => format!("at least {a}"),
            (a, b) => format!("{a} to {b}"),
        };
        return Err(err_at(
            files,
            e,
            item,
            format!("{name}=\"{value}\" needs {want} numbers, has {}", v.len()),
        ));
    }
    Ok(v)
}

pub fn vec3_of(v: &[f64]) -> DVec3 {
    DVec3::new(
        v.first().copied().unwrap_or(0.0),
        v.get(1).copied().unwrap_or(0.0),
        v.get(2).copied().unwrap_or(0.0),
    )
}

/// Text of a child element as numbers.
pub fn child_numbers(
    files: &XmlFiles,
    e: &Elem,
    item: &str,
    tag: &str,
    n: usize,
) -> Result<Option<Vec<f64>>, ModelError> {
    match e.child(tag) {
        None => Ok(None),
        // OpenSim values keep the importer's earlier reading: the first
        // `n` of at least `n` numbers.
        Some(c) => numbers_attr_between(files, c, item, tag, &c.text, n, usize::MAX).map(Some),
    }
}

/// Deepest element nesting an XML model file may have (MyoArm's deepest
/// body chain is about 20).
pub const MAX_XML_DEPTH: usize = 256;

/// Line numbers of byte offsets, from the newlines of the text found in one
/// pass (`roxmltree::Document::text_pos_at` counts from the start of the
/// text on every call, which made loading quadratic in element count).
struct Lines {
    newlines: Vec<usize>,
}

impl Lines {
    fn new(text: &str) -> Self {
        Lines {
            newlines: text
                .bytes()
                .enumerate()
                .filter(|(_, b)| *b == b'\n')
                .map(|(i, _)| i)
                .collect(),
        }
    }

    /// 1-based line of a node's start.
    fn of(&self, node: roxmltree::Node) -> usize {
        let at = node.range().start;
        self.newlines.partition_point(|&n| n < at) + 1
    }
}

/// Read an XML file into an element tree. With `mjcf_includes`, every
/// `<include file=..>` is replaced by the children of the included file's
/// root (resolved relative to `include_base`, then to the including file's
/// folder); includes that cannot be read are reported in `missing` as
/// (file, line, path) and dropped.
pub fn read_tree(
    path: &Path,
    files: &mut XmlFiles,
    mjcf_includes: Option<&Path>,
    missing: &mut Vec<(String, usize, String)>,
) -> Result<Elem, ModelError> {
    read_tree_depth(path, files, mjcf_includes, missing, 0)
}

fn read_tree_depth(
    path: &Path,
    files: &mut XmlFiles,
    mjcf_includes: Option<&Path>,
    missing: &mut Vec<(String, usize, String)>,
    depth: usize,
) -> Result<Elem, ModelError> {
    let text = crate::input::read_text(path).map_err(|source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_tree(&text, path, files, mjcf_includes, missing, depth)
}

/// As [`read_tree`] on text already read (`path` names it in messages).
pub fn parse_tree(
    text: &str,
    path: &Path,
    files: &mut XmlFiles,
    mjcf_includes: Option<&Path>,
    missing: &mut Vec<(String, usize, String)>,
    depth: usize,
) -> Result<Elem, ModelError> {
    let file = files.paths.len();
    files.paths.push(path.to_path_buf());
    files.comments.push(Vec::new());
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        // These carry no position: the file ended early, so name its last line.
        let (line, message) = match e {
            roxmltree::Error::UnclosedRootNode | roxmltree::Error::UnexpectedEndOfStream => (
                text.lines().count().max(1),
                format!("{e} (the file ends here: truncated?)"),
            ),
            _ => (e.pos().row as usize, e.to_string()),
        };
        ModelError::Syntax {
            file: path.display().to_string(),
            line,
            message,
        }
    })?;
    // The converters walk the tree recursively: refuse nesting no model
    // needs before it can exhaust the stack. `ancestors` includes the node
    // itself, and stops being counted past the limit.
    let lines = Lines::new(text);
    if let Some(n) = doc.descendants().find(|n| {
        n.ancestors()
            .filter(|a| a.is_element())
            .nth(MAX_XML_DEPTH)
            .is_some()
    }) {
        return Err(ModelError::Syntax {
            file: path.display().to_string(),
            line: lines.of(n),
            message: format!("elements nested more than {MAX_XML_DEPTH} deep"),
        });
    }
    // Leading comments: before the root and directly inside it, before the
    // first element.
    let mut comments = Vec::new();
    for n in doc.root().children() {
        if n.is_comment() {
            comments.push(n.text().unwrap_or("").trim().to_string());
        }
    }
    for n in doc.root_element().children() {
        if n.is_element() {
            break;
        }
        if n.is_comment() {
            comments.push(n.text().unwrap_or("").trim().to_string());
        }
    }
    if let Some(slot) = files.comments.get_mut(file) {
        *slot = comments;
    }
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut ctx = Ctx {
        lines,
        files,
        mjcf_includes,
        missing,
        depth,
        dir,
    };
    convert(doc.root_element(), file, &mut ctx)
}

struct Ctx<'a, 'b> {
    lines: Lines,
    files: &'a mut XmlFiles,
    mjcf_includes: Option<&'b Path>,
    missing: &'a mut Vec<(String, usize, String)>,
    depth: usize,
    dir: PathBuf,
}

fn convert(node: roxmltree::Node, file: usize, ctx: &mut Ctx) -> Result<Elem, ModelError> {
    let mut elem = Elem {
        tag: node.tag_name().name().to_string(),
        attrs: node
            .attributes()
            .map(|a| (a.name().to_string(), a.value().to_string()))
            .collect(),
        children: Vec::new(),
        text: String::new(),
        file,
        line: ctx.lines.of(node),
    };
    let mut text = String::new();
    for child in node.children() {
        if child.is_text() {
            text.push_str(child.text().unwrap_or(""));
            continue;
        }
        if !child.is_element() {
            continue;
        }
        if child.tag_name().name() == "include" {
            if let Some(base) = ctx.mjcf_includes {
                let line = ctx.lines.of(child);
                let Some(rel) = child.attribute("file") else {
                    ctx.missing
                        .push((ctx.files.name(file), line, "(include without file)".into()));
                    continue;
                };
                // Include cycles would recurse forever; MJCF nests a few levels.
                if ctx.depth > 16 {
                    return Err(ModelError::Invalid {
                        file: ctx.files.name(file),
                        line,
                        item: format!("include '{rel}'"),
                        message: "includes nest too deep (a cycle?)".into(),
                    });
                }
                let candidates = [base.join(rel), ctx.dir.join(rel)];
                match candidates.iter().find(|p| p.is_file()) {
                    Some(p) => {
                        let sub = read_tree_depth(
                            p,
                            ctx.files,
                            ctx.mjcf_includes,
                            ctx.missing,
                            ctx.depth + 1,
                        )?;
                        elem.children.extend(sub.children);
                    }
                    None => ctx
                        .missing
                        .push((ctx.files.name(file), line, rel.to_string())),
                }
                continue;
            }
        }
        elem.children.push(convert(child, file, ctx)?);
    }
    elem.text = text.trim().to_string();
    Ok(elem)
}
