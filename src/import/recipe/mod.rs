//! Recipes for the built-in models: each built-in TOML in `assets/models/`
//! is made from the MyoSuite MJCF files in the shared data folder by a
//! sequence of small named steps on top of the MJCF importer and plain
//! edits of a [`Model`]: import, weld, merge, re-parametrise joints, replace
//! wrapping surfaces by via points, split broad muscles, assign regions and
//! strengths, write. `myofatigue model build-builtin --data DIR --out DIR`
//! runs them; `tests/import/builtin_recipe.rs` regenerates every built-in model
//! and compares it with the file in `assets/models/` byte for byte.
//!
//! # Adding a step
//!
//! A step is a [`Step`]: a name and a function `fn(&mut S) -> Result<(),
//! RecipeError>` on the recipe's state `S` (for the arm, [`arm::ArmState`],
//! which holds the imported source model, the model being made in
//! [`Build::model`], and the file's header and comments). To add one:
//!
//! 1. write the function next to the others in the recipe's file (keep it
//!    to one change of the model: a key, a section, a set of visuals);
//! 2. put `Step { name: "...", run: the_function }` into the recipe's
//!    `STEPS` table where it belongs (steps run in table order; `write`
//!    stays last);
//! 3. regenerate the files (`myofatigue model build-builtin --data
//!    ../shared/data --out assets/models`) and commit them with the step:
//!    the identity test then holds again.
//!
//! A key the model writer does not know yet needs the writer to know it
//! first (`model::write`); a comment above a table is a
//! [`Build::comment`], a line of the file header goes into
//! [`Build::header`].

pub mod arm;
mod source;
pub mod trunk;

use crate::model::{ground_segment, model_to_toml, scaling, Model, ModelError, WriteOptions};
use glam::DVec3;
use std::path::{Path, PathBuf};

/// What stops a recipe: the step that failed and why.
#[derive(Debug, thiserror::Error)]
pub enum RecipeError {
    #[error("recipe '{recipe}', step '{step}': {message}")]
    Step {
        recipe: String,
        step: String,
        message: String,
    },
    #[error("recipe '{recipe}', step '{step}': {source}")]
    Model {
        recipe: String,
        step: String,
        #[source]
        source: Box<ModelError>,
    },
    #[error("no recipe for a built-in model named '{0}' (known: {names})", names = RECIPES.join(", "))]
    Unknown(String),
}

/// An error inside a step, before the runner names the recipe and step.
#[derive(Debug)]
pub enum StepError {
    Message(String),
    Model(ModelError),
}

impl From<ModelError> for StepError {
    fn from(e: ModelError) -> Self {
        StepError::Model(e)
    }
}

impl From<String> for StepError {
    fn from(e: String) -> Self {
        StepError::Message(e)
    }
}

/// A named step of a recipe on its state `S`.
pub struct Step<S> {
    pub name: &'static str,
    pub run: fn(&mut S) -> Result<(), StepError>,
}

/// Run `steps` in order on `state`; an error names the recipe and step.
pub fn run_steps<S>(recipe: &str, steps: &[Step<S>], state: &mut S) -> Result<(), RecipeError> {
    for s in steps {
        (s.run)(state).map_err(|e| match e {
            StepError::Message(message) => RecipeError::Step {
                recipe: recipe.into(),
                step: s.name.into(),
                message,
            },
            StepError::Model(source) => RecipeError::Model {
                recipe: recipe.into(),
                step: s.name.into(),
                source: Box::new(source),
            },
        })?;
    }
    Ok(())
}

/// The built-in models a recipe makes, by name (the file is `NAME.toml`).
pub const RECIPES: &[&str] = &["arm", "trunk"];

/// What every recipe's state holds: where the data is, the model being
/// made, and the text that goes around it in the file.
#[derive(Debug, Clone)]
pub struct Build {
    /// The shared data folder (holding `mjcf/`).
    pub data: PathBuf,
    /// The model being made.
    pub model: Model,
    /// Comment lines at the top of the file (without `# `).
    pub header: Vec<String>,
    /// Comment lines put above a table: key `"muscles/NAME"`,
    /// `"segments/NAME"`, `"coordinates/NAME"`, `"nodes/NAME"` or
    /// `"default_loads/NODE"`; a single table by its name (`"reference"`).
    pub comments: Vec<(String, Vec<String>)>,
    /// The file text, once the `write` step has run.
    pub text: Option<String>,
}

impl Build {
    pub fn new(data: &Path, model: Model) -> Self {
        Build {
            data: data.to_path_buf(),
            model,
            header: Vec::new(),
            comments: Vec::new(),
            text: None,
        }
    }

    /// The file text the `write` step made, which ends every recipe.
    pub fn into_text(self, recipe: &str) -> Result<String, RecipeError> {
        self.text.ok_or_else(|| RecipeError::Step {
            recipe: recipe.into(),
            step: "write".into(),
            message: "no text was written".into(),
        })
    }

    /// Add comment lines above the table `key` (see [`Build::comments`]).
    pub fn comment(&mut self, key: impl Into<String>, lines: Vec<String>) {
        let key = key.into();
        match self.comments.iter_mut().find(|(k, _)| *k == key) {
            Some((_, l)) => l.extend(lines),
            None => self.comments.push((key, lines)),
        }
    }

    /// The `write` step: the model as TOML with the header and comments,
    /// checked to read back as a model.
    pub fn write(&mut self) -> Result<(), StepError> {
        let text = model_to_toml(
            &self.model,
            &WriteOptions {
                header: self.header.clone(),
                base_dir: None,
            },
        );
        let text = annotate(&text, &self.comments);
        crate::model::parse_model(&text, &format!("{}.toml", self.model.name))?;
        self.text = Some(text);
        Ok(())
    }
}

/// A model named `name` holding only the ground, with the file format's
/// defaults (y up, x anterior, standard gravity, the default reference
/// body): what a recipe's steps start from and fill.
pub fn empty_model(name: &str) -> Model {
    Model {
        name: name.into(),
        description: String::new(),
        sources: Vec::new(),
        license: None,
        source_path: None,
        gravity_m_s2: DVec3::new(0.0, -9.80665, 0.0),
        up: DVec3::Y,
        anterior: DVec3::X,
        reference: scaling::default_reference(),
        segments: vec![ground_segment()],
        coordinates: Vec::new(),
        nodes: Vec::new(),
        muscles: Vec::new(),
        wraps: Vec::new(),
        default_loads: Vec::new(),
        default_protocol: None,
    }
}

/// A step's failure with a message.
fn err(message: impl Into<String>) -> StepError {
    StepError::Message(message.into())
}

/// `v / |v|`, component by component (the converters' arithmetic, which
/// the files' last digits follow; glam's `normalize` multiplies by the
/// reciprocal instead).
fn unit(v: DVec3) -> DVec3 {
    let n = v.dot(v).sqrt();
    DVec3::new(v.x / n, v.y / n, v.z / n)
}

/// Put each table's comment lines above it: a `[[T]]` line followed by
/// `name = "N"` (or `node = "N"`) takes the comments of key `T/N`.
fn annotate(text: &str, comments: &[(String, Vec<String>)]) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = String::with_capacity(text.len() + 4096);
    for (i, line) in lines.iter().enumerate() {
        if let Some(table) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            if !table.starts_with('[') {
                if let Some((_, c)) = comments.iter().find(|(k, _)| k == table) {
                    push_comments(&mut out, c);
                }
            }
        }
        if let Some(table) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
            let next = lines.get(i + 1).copied().unwrap_or("");
            let name = next
                .strip_prefix("name = ")
                .or_else(|| next.strip_prefix("node = "))
                .and_then(|v| toml::from_str::<toml::Value>(&format!("v = {v}")).ok())
                .and_then(|v| v.get("v").and_then(|s| s.as_str()).map(str::to_string));
            if let Some(name) = name {
                let key = format!("{table}/{name}");
                if let Some((_, c)) = comments.iter().find(|(k, _)| *k == key) {
                    push_comments(&mut out, c);
                }
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

fn push_comments(out: &mut String, lines: &[String]) {
    for l in lines {
        out.push_str("# ");
        out.push_str(l);
        out.push('\n');
    }
}

/// `x` rounded to `decimals` decimal places (correctly rounded, as
/// Python's `round` does), negative zero made positive.
pub fn round_to(x: f64, decimals: usize) -> f64 {
    let v: f64 = format!("{x:.decimals$}").parse().unwrap_or(x);
    if v == 0.0 {
        0.0
    } else {
        v
    }
}

/// The text of the built-in model `name`, made from the data folder `data`
/// (holding `mjcf/`).
pub fn build_builtin(name: &str, data: &Path) -> Result<String, RecipeError> {
    match name {
        "arm" => arm::build(data),
        "trunk" => trunk::build(data),
        other => Err(RecipeError::Unknown(other.into())),
    }
}
