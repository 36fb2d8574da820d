//! Reading the model file format (TOML, documented in `assets/models/README.md`).
//!
//! Parsing is two-stage: serde reads the raw tables (`raw`, with their byte
//! spans so every message can name a line), then validation resolves names
//! into indices and checks everything a solver would otherwise trip over:
//! `segments` (reference body, segments, joints, visuals), `coordinates`,
//! `muscles` (nodes, wraps, muscles, default loads) and `protocol` (view
//! directions, default protocol). Imports point one way: this file uses the
//! stages, the stages use `context` and `values`, and all of them use `raw`;
//! no stage uses this file or another stage (what one stage hands the next
//! goes through `validate` here).

mod context;
mod coordinates;
mod muscles;
mod protocol;
mod raw;
mod segments;
mod values;

pub(crate) use context::line_at;
pub use protocol::{anterior_for, up_from_gravity};
pub(crate) use segments::ground_segment;

use super::error::ModelError;
use super::types::*;
use context::{Ctx, Names};
use coordinates::validate_coordinates;
use muscles::{validate_loads, validate_muscles, validate_nodes, validate_wraps};
use protocol::{validate_default_protocol, validate_up};
use raw::RawModel;
use segments::{validate_reference, validate_segments};
use std::path::Path;
use values::finite3;

/// Highest format version this build reads. Version 2 added wraps,
/// translational coordinates, custom joints, coupling modes and functions,
/// conditional and moving path points and mesh placement; version 1 files
/// read unchanged.
pub const FORMAT_VERSION: u32 = 2;

/// Read and validate a model file.
pub fn load_model_file(path: &Path) -> Result<Model, ModelError> {
    let text = crate::input::read_text(path).map_err(|source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut model = parse_model(&text, &path.display().to_string())?;
    model.source_path = Some(path.to_path_buf());
    Ok(model)
}

/// Parse and validate model text; `file` names the source in messages.
pub fn parse_model(text: &str, file: &str) -> Result<Model, ModelError> {
    let ctx = Ctx { text, file };
    let raw: RawModel = toml::from_str(text).map_err(|e| ModelError::Syntax {
        file: file.to_string(),
        line: e.span().map(|s| ctx.line(s.start)).unwrap_or(1),
        message: e.message().trim().to_string(),
    })?;
    validate(raw, &ctx)
}

fn validate(raw: RawModel, ctx: &Ctx) -> Result<Model, ModelError> {
    let version = *raw.format_version.get_ref();
    if version == 0 || version > FORMAT_VERSION {
        return Err(ctx.err(
            &raw.format_version.span(),
            "format_version".into(),
            format!("unsupported format version {version} (this build reads 1..={FORMAT_VERSION})"),
        ));
    }
    let gravity = finite3(*raw.gravity_m_s2.get_ref()).ok_or_else(|| {
        ctx.err(
            &raw.gravity_m_s2.span(),
            "gravity_m_s2".into(),
            "values must be finite",
        )
    })?;
    let reference = validate_reference(&raw, ctx)?;
    let seg = validate_segments(&raw, ctx)?;
    let coordinates = validate_coordinates(&raw, ctx, &seg.coord_segment)?;
    let names = Names::new(&seg.segments, &coordinates);
    let nodes = validate_nodes(&raw, ctx, &names)?;
    let wraps = validate_wraps(&raw, ctx, &names)?;
    let muscles = validate_muscles(&raw, ctx, &names, &coordinates, &wraps)?;
    let default_loads = validate_loads(&raw, ctx, &nodes)?;
    let (up, anterior) = validate_up(&raw, ctx)?;
    let default_protocol = validate_default_protocol(&raw, ctx, &coordinates, &nodes)?;
    Ok(Model {
        name: raw.name,
        description: raw.description,
        sources: raw.sources,
        license: raw.license,
        source_path: None,
        gravity_m_s2: gravity,
        up,
        anterior,
        reference,
        segments: seg.segments,
        coordinates,
        nodes,
        muscles,
        wraps,
        default_loads,
        default_protocol,
    })
}
