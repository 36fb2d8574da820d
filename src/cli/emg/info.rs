//! `myofatigue emg info`: what a recording holds.

use std::path::PathBuf;

use anyhow::Context;
use myofatigue::emg::io::{file_kind, FileKind, RateSource};
use myofatigue::emg::io::{parse_c3d, AnalogScaling};
use myofatigue::emg::io::{parse_text, short_column_len};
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
    #[arg(long, help_heading = "Output")]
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
    /// C3D: how the stored values were scaled into `unit`.
    scaling: Option<AnalogScaling>,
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
    /// Where the sampling rate came from.
    rate_source: RateSource,
    /// Its words, as the text report prints them.
    rate_source_text: String,
    markers: Option<Markers>,
    channels: Vec<ChannelInfo>,
}

/// Runs the subcommand. The file is read once; its bytes go to the C3D
/// or the text parser by [`file_kind`].
pub fn run(args: Args) -> anyhow::Result<()> {
    let bytes = myofatigue::input::read_bytes(&args.file)
        .with_context(|| format!("reading {}", args.file.display()))?;
    let kind = file_kind(&args.file, &bytes);
    let (recording, markers, scaling) = match kind {
        FileKind::C3d => {
            let c3d = parse_c3d(&args.file, &bytes)
                .with_context(|| format!("reading recording {}", args.file.display()))?;
            let markers = Markers {
                points: c3d.point_count,
                frames: c3d.frames,
                rate_hz: c3d.point_rate_hz,
            };
            let scaling = c3d.analog_scaling.clone();
            (c3d.into_recording(), Some(markers), scaling)
        }
        FileKind::Text => (
            parse_text(&args.file, &bytes, &args.read.options())
                .with_context(|| format!("reading recording {}", args.file.display()))?,
            None,
            Vec::new(),
        ),
    };
    drop(bytes);
    let info = Info {
        file: args.file.clone(),
        kind: match kind {
            FileKind::C3d => "c3d",
            FileKind::Text => "text",
        },
        rate_source: recording.rate_source,
        rate_source_text: recording.rate_source.describe(),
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
                scaling: scaling.get(i).copied(),
            })
            .collect(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&info)?);
        return Ok(());
    }
    println!("{} ({})", info.file.display(), info.kind);
    println!("sampling rate: {}", info.rate_source_text);
    if let Some(m) = &info.markers {
        println!(
            "markers: {} points, {} frames at {} Hz",
            m.points, m.frames, m.rate_hz
        );
    }
    let scaled = info.channels.iter().any(|c| c.scaling.is_some());
    let scaling_head = if scaled {
        format!(" {:>12} {:>8}", "scale", "offset")
    } else {
        String::new()
    };
    println!(
        "{:>3}  {:<32} {:>6} {:>10} {:>9} {:>10} {:>9}{scaling_head}",
        "#", "label", "unit", "rate Hz", "samples", "duration s", "missing"
    );
    for c in &info.channels {
        let scaling = match c.scaling {
            Some(a) => format!(" {:>12.6e} {:>8}", a.scale * a.gen_scale, a.offset),
            None => String::new(),
        };
        println!(
            "{:>3}  {:<32} {:>6} {:>10} {:>9} {:>10.3} {:>9}{scaling}",
            c.number,
            c.label,
            c.unit.as_deref().unwrap_or("-"),
            c.rate_hz,
            c.samples,
            c.duration_s,
            c.missing
        );
    }
    if scaled {
        println!(
            "values are (raw - offset) * scale, scale = ANALOG:SCALE * ANALOG:GEN_SCALE, in the units of ANALOG:UNITS"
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
