//! What every validation stage shares: the source text and file name that
//! messages cite by line, and the name lookups built once the segments and
//! coordinates are known.

use crate::model::error::ModelError;
use crate::model::types::{Coordinate, Segment};
use std::collections::HashMap;
use std::ops::Range;

/// 1-based line of byte `offset` in `text` (clamped to its end); counts
/// bytes, so an offset inside a multi-byte character cannot panic.
pub(crate) fn line_at(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The text being read and the name messages give it.
pub(super) struct Ctx<'a> {
    pub text: &'a str,
    pub file: &'a str,
}

impl Ctx<'_> {
    pub fn line(&self, offset: usize) -> usize {
        line_at(self.text, offset)
    }
    pub fn err(&self, span: &Range<usize>, item: String, message: impl Into<String>) -> ModelError {
        ModelError::Invalid {
            file: self.file.to_string(),
            line: self.line(span.start),
            item,
            message: message.into(),
        }
    }
    /// Where one item's messages will point.
    pub fn at(&self, span: Range<usize>, item: String) -> At<'_> {
        At {
            ctx: self,
            span,
            item,
        }
    }
}

/// Where one item's messages point: its table's span and its name.
pub(super) struct At<'a> {
    pub ctx: &'a Ctx<'a>,
    pub span: Range<usize>,
    pub item: String,
}

impl At<'_> {
    /// An error about this item.
    pub fn err(&self, message: impl Into<String>) -> ModelError {
        self.ctx.err(&self.span, self.item.clone(), message)
    }
}

/// Name lookups shared by the later validation stages.
pub(super) struct Names {
    pub segments: HashMap<String, usize>,
    pub coordinates: HashMap<String, usize>,
}

impl Names {
    pub(super) fn new(segments: &[Segment], coordinates: &[Coordinate]) -> Self {
        Names {
            segments: segments
                .iter()
                .enumerate()
                .map(|(i, s)| (s.name.clone(), i))
                .collect(),
            coordinates: coordinates
                .iter()
                .enumerate()
                .map(|(i, c)| (c.name.clone(), i))
                .collect(),
        }
    }
    pub fn segment(&self, name: &str) -> Option<usize> {
        self.segments.get(name).copied()
    }
    pub fn coordinate(&self, name: &str) -> Option<usize> {
        self.coordinates.get(name).copied()
    }
}
