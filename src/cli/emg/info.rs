//! `myofatigue emg info`: what a recording holds.

use std::path::PathBuf;

use anyhow::Context;
use myofatigue::emg::io::c3d::parse_c3d;
use myofatigue::emg::io::text::short_column_len;
use myofatigue::emg::io::{file_kind, FileKind};
use serde::Serialize;

use super::ReadArgs;

/// Arguments of `myofatigue emg info`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Recording (delimited text or C3D).
    pub file: PathBuf,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct ChannelInfo {
    number: usize,
    label: String,
    unit: Option<String>,
    rate_hz: f64,
    samples: usize,
    duration_s: f64,
    missing: usize,
    /// Values before a run of empty cells to the end (a short column), if so.
    short_column_values: Option<usize>,
}

#[derive(Serialize)]
struct Markers {
    points: usize,
    frames: usize,
    rate_hz: f64,
}

#[derive(Serialize)]
struct Info {
    file: PathBuf,
    kind: &'static str,
    markers: Option<Markers>,
    channels: Vec<ChannelInfo>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let bytes = myofatigue::input::read_bytes(&args.file)
        .with_context(|| format!("reading {}", args.file.display()))?;
    let kind = file_kind(&args.file, &bytes);
    let (recording, markers) = match kind {
        FileKind::C3d => {
            let c3d = parse_c3d(&args.file, &bytes)
                .with_context(|| format!("reading recording {}", args.file.display()))?;
            let markers = Markers {
                points: c3d.point_count,
                frames: c3d.frames,
                rate_hz: c3d.point_rate_hz,
            };
            (c3d.into_recording(), Some(markers))
        }
        FileKind::Text => (super::read(&args.file, &args.read)?, None),
    };
    let info = Info {
        file: args.file.clone(),
        kind: match kind {
            FileKind::C3d => "c3d",
            FileKind::Text => "text",
        },
        markers,
        channels: recording
            .channels
            .iter()
            .enumerate()
            .map(|(i, c)| ChannelInfo {
                number: i + 1,
                label: c.label.clone(),
                unit: c.unit.clone(),
                rate_hz: c.rate_hz,
                samples: c.samples.len(),
                duration_s: c.duration_s(),
                missing: c.missing,
                short_column_values: short_column_len(&c.samples),
            })
            .collect(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&info)?);
        return Ok(());
    }
    println!("{} ({})", info.file.display(), info.kind);
    if let Some(m) = &info.markers {
        println!(
            "markers: {} points, {} frames at {} Hz",
            m.points, m.frames, m.rate_hz
        );
    }
    println!(
        "{:>3}  {:<32} {:>6} {:>10} {:>9} {:>10} {:>9}",
        "#", "label", "unit", "rate Hz", "samples", "duration s", "missing"
    );
    for c in &info.channels {
        println!(
            "{:>3}  {:<32} {:>6} {:>10} {:>9} {:>10.3} {:>9}",
            c.number,
            c.label,
            c.unit.as_deref().unwrap_or("-"),
            c.rate_hz,
            c.samples,
            c.duration_s,
            c.missing
        );
    }
    for c in &info.channels {
        if let Some(v) = c.short_column_values {
            println!(
                "note: channel {} has {v} values and then only empty cells; if it is a slower signal \
                 spanning the recording (about {:.2} Hz), read it with --stretch-short-columns",
                c.number,
                c.rate_hz * v as f64 / c.samples.max(1) as f64
            );
        }
    }
    Ok(())
}
