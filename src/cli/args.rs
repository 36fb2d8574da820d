//! Parsers for command-line values shared by several subcommands.

use anyhow::{bail, Context, Result};
use myofatigue::recruitment::Criterion;

/// `NAME=DEG[,NAME=DEG...]`
pub fn parse_pose(text: &str) -> Result<Vec<(String, f64)>> {
    let mut out = Vec::new();
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, deg) = item
            .split_once('=')
            .with_context(|| format!("pose item '{item}' is not NAME=DEG"))?;
        let deg: f64 = deg
            .trim()
            .parse()
            .with_context(|| format!("pose item '{item}': '{deg}' is not a number of degrees"))?;
        if !deg.is_finite() {
            bail!("pose item '{item}': angle must be finite");
        }
        out.push((name.trim().to_string(), deg));
    }
    Ok(out)
}

/// `NODE=FX,FY,FZ` (newtons, world axes).
pub fn parse_load(text: &str) -> Result<(String, [f64; 3])> {
    let (node, rest) = text
        .split_once('=')
        .with_context(|| format!("load '{text}' is not NODE=FX,FY,FZ"))?;
    let parts: Vec<&str> = rest.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("load '{text}' needs three force components FX,FY,FZ (N)");
    }
    let mut f = [0.0f64; 3];
    for (k, p) in parts.iter().enumerate() {
        f[k] = p
            .parse()
            .with_context(|| format!("load '{text}': '{p}' is not a number"))?;
        if !f[k].is_finite() {
            bail!("load '{text}': force must be finite");
        }
    }
    Ok((node.trim().to_string(), f))
}

/// `poly:P` or `minmax`.
pub fn parse_criterion(text: &str) -> Result<Criterion> {
    let t = text.trim().to_ascii_lowercase();
    if t == "minmax" || t == "min-max" || t == "min/max" {
        return Ok(Criterion::MinMax);
    }
    if let Some(p) = t
        .strip_prefix("poly:")
        .or_else(|| t.strip_prefix("polynomial:"))
    {
        let p: f64 = p
            .parse()
            .with_context(|| format!("criterion '{text}': '{p}' is not a number"))?;
        if !(p.is_finite() && p > 1.0) {
            bail!("criterion '{text}': the polynomial exponent must be > 1");
        }
        return Ok(Criterion::Polynomial { p });
    }
    bail!("unknown criterion '{text}' (poly:P with P > 1, or minmax)")
}

/// Largest image side the `render` and `snapshot` commands accept: what
/// every desktop adapter can hold in one texture (the device's own limit is
/// checked again when the image is made).
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Parses `--size WIDTHxHEIGHT`, each side in `min..=MAX_IMAGE_SIDE`.
/// Frames above this many pixels take the software rasteriser (llvmpipe)
/// minutes: `warn_if_slow` says so before the work starts.
pub const SLOW_FRAME_PIXELS_ON_CPU: u64 = 4096 * 4096;

/// Prints a warning when a frame of `size` on the adapter `summary` will
/// take long (a CPU adapter and more than [`SLOW_FRAME_PIXELS_ON_CPU`]).
pub fn warn_if_slow(size: [u32; 2], summary: &myofatigue::render::AdapterSummary) {
    let pixels = u64::from(size[0]) * u64::from(size[1]);
    if summary.device_type == "Cpu" && pixels > SLOW_FRAME_PIXELS_ON_CPU {
        eprintln!(
            "warning: a {}x{} frame on the software rasteriser {} takes minutes (more than {} Mpx); a GPU, or a smaller --size, is faster",
            size[0],
            size[1],
            summary.name,
            SLOW_FRAME_PIXELS_ON_CPU / 1_000_000
        );
    }
}

pub fn parse_size(text: &str, min: [u32; 2], example: &str) -> Result<[u32; 2]> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .with_context(|| format!("--size {text}: expected WIDTHxHEIGHT, e.g. {example}"))?;
    let w: u32 = w
        .trim()
        .parse()
        .with_context(|| format!("--size {text}: bad width"))?;
    let h: u32 = h
        .trim()
        .parse()
        .with_context(|| format!("--size {text}: bad height"))?;
    let [min_w, min_h] = min;
    if w < min_w || h < min_h || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        bail!(
            "--size {text}: width and height must lie between {min_w}x{min_h} and {MAX_IMAGE_SIDE}x{MAX_IMAGE_SIDE}"
        );
    }
    Ok([w, h])
}
