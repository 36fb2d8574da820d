//! C3D files: the header, the parameter section and the analog samples.
//!
//! Why a reader of our own: the `c3dio` crate (0.8) reads the study's gait
//! file correctly (the tests compare both readers channel by channel), but it
//! panics on malformed input (index out of bounds in its force-plate,
//! parameter and point parsers, found by flipping random bytes of a valid
//! file), and this library must answer bad files with an error. The parts
//! EMG needs are small: the header, the parameter records, and the analog
//! block of each frame, in integer or float format, for Intel, DEC and MIPS
//! processors. Analog values are `(raw - ANALOG:OFFSET[i]) * ANALOG:SCALE[i]
//! * ANALOG:GEN_SCALE`, as the C3D format defines them, in the units of
//! `ANALOG:UNITS[i]` (the file's: force plates are often stored in volts,
//! their calibration to newtons lies in FORCE_PLATFORM parameters this
//! reader does not apply). `*2` parameters (`SCALE2`, `OFFSET2`, ...)
//! continue the arrays past 255 channels. With `ANALOG:FORMAT` =
//! `UNSIGNED` both samples and offsets are unsigned 16-bit integers.
//!
//! Missing scaling parameters: the format requires `ANALOG:SCALE` and
//! `ANALOG:OFFSET` for every channel up to `ANALOG:USED`, and one
//! `ANALOG:GEN_SCALE`; a file with analog channels that lacks any of them,
//! or holds fewer values than channels, is refused with an error naming the
//! parameter (no default is assumed: a guessed scale would give plausible
//! but wrong numbers).
//!
//! The parameter records form a chain, each pointing to the next: a
//! pointer back to an earlier record (a loop), before its own record, past
//! the section's end or past the file's end is an error naming the record's
//! byte offset, not an early stop that would lose the channels after it.
//! Names, labels and units are read as text with control characters and
//! bytes that are not UTF-8 escaped (`\x1b`), so no message or table prints
//! a file's raw bytes to a terminal.
//!
//! Limits: the frame count is the header's (16 bits unsigned) or
//! `POINT:FRAMES`, whichever is larger, so files of more than 65535 frames
//! that rely on `TRIAL:ACTUAL_END_FIELD` are read only up to 65535 frames.

use std::path::{Path, PathBuf};

use crate::emg::io::{escape_bytes, Channel, Recording};
use crate::emg::EmgError;

/// Byte order and float format of a C3D file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Processor {
    /// Little-endian, IEEE floats (code 84).
    Intel,
    /// Little-endian integers, VAX floats (code 85).
    Dec,
    /// Big-endian, IEEE floats (code 86).
    Mips,
}

/// What a C3D file holds, as far as EMG needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct C3dData {
    /// File read.
    pub source: PathBuf,
    /// Processor type of the file.
    pub processor: Processor,
    /// Number of 3D points (markers) per frame.
    pub point_count: usize,
    /// Point (marker) frame rate in Hz.
    pub point_rate_hz: f64,
    /// Number of frames.
    pub frames: usize,
    /// Whether samples are stored as floats (negative `POINT:SCALE`).
    pub float_format: bool,
    /// Analog samples per channel per frame.
    pub analog_per_frame: usize,
    /// Analog rate in Hz.
    pub analog_rate_hz: f64,
    /// Analog channels, scaled.
    pub analog: Vec<Channel>,
    /// The scaling of each analog channel, in channel order.
    pub analog_scaling: Vec<AnalogScaling>,
}

/// How one analog channel's stored values became its samples:
/// `value = (raw - offset) * scale * gen_scale`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AnalogScaling {
    /// `ANALOG:OFFSET` of the channel (unsigned when `ANALOG:FORMAT` is `UNSIGNED`).
    pub offset: f64,
    /// `ANALOG:SCALE` of the channel.
    pub scale: f64,
    /// `ANALOG:GEN_SCALE` (common to all channels).
    pub gen_scale: f64,
}

impl C3dData {
    /// The analog channels as a [`Recording`].
    pub fn into_recording(self) -> Recording {
        Recording {
            source: self.source,
            channels: self.analog,
            rate_source: crate::emg::io::RateSource::C3d,
        }
    }
}

struct Param {
    group: String,
    name: String,
    kind: i8,
    dims: Vec<usize>,
    data: Vec<u8>,
}

struct Reader<'a> {
    path: &'a Path,
    bytes: &'a [u8],
    processor: Processor,
}

impl Reader<'_> {
    fn err(&self, part: &str, message: impl Into<String>) -> EmgError {
        EmgError::C3dFormat {
            path: self.path.to_path_buf(),
            part: part.to_string(),
            message: message.into(),
        }
    }

    fn slice(&self, at: usize, len: usize, part: &str) -> Result<&[u8], EmgError> {
        at.checked_add(len)
            .and_then(|end| self.bytes.get(at..end))
            .ok_or_else(|| {
                self.err(
                    part,
                    format!("file ends before byte {}", at as u128 + len as u128),
                )
            })
    }

    fn u8(&self, at: usize, part: &str) -> Result<u8, EmgError> {
        Ok(self.slice(at, 1, part)?.first().copied().unwrap_or(0))
    }

    fn i16(&self, at: usize, part: &str) -> Result<i16, EmgError> {
        let b = self.slice(at, 2, part)?;
        Ok(decode_i16(self.processor, [b[0], b[1]]))
    }

    fn u16(&self, at: usize, part: &str) -> Result<u16, EmgError> {
        Ok(self.i16(at, part)? as u16)
    }

    fn f32(&self, at: usize, part: &str) -> Result<f32, EmgError> {
        let b = self.slice(at, 4, part)?;
        Ok(decode_f32(self.processor, [b[0], b[1], b[2], b[3]]))
    }
}

fn decode_i16(p: Processor, b: [u8; 2]) -> i16 {
    match p {
        Processor::Intel | Processor::Dec => i16::from_le_bytes(b),
        Processor::Mips => i16::from_be_bytes(b),
    }
}

fn decode_f32(p: Processor, b: [u8; 4]) -> f32 {
    match p {
        Processor::Intel => f32::from_le_bytes(b),
        Processor::Mips => f32::from_be_bytes(b),
        // VAX F-float: 16-bit words swapped, exponent bias 128 with a 0.1f
        // mantissa, i.e. four times the IEEE value of the swapped bytes.
        Processor::Dec => f32::from_le_bytes([b[2], b[3], b[0], b[1]]) / 4.0,
    }
}

/// Parses a C3D file already in memory.
pub fn parse_c3d(path: &Path, bytes: &[u8]) -> Result<C3dData, EmgError> {
    let (r, params) = open(path, bytes)?;
    let points = PointLayout::read(&r, &params)?;
    let analog = AnalogLayout::read(&r, &params, points.rate_hz)?;
    let analog_scaling = analog_scaling(&r, &params, &analog)?;
    let data = DataSection::locate(&r, &points, &analog)?;
    let columns = decode_analog(&r, &points, &analog, &data, &analog_scaling)?;
    let channels = columns
        .into_iter()
        .enumerate()
        .map(|(c, samples)| {
            let label = analog
                .labels
                .get(c)
                .filter(|l| !l.is_empty())
                .cloned()
                .unwrap_or_else(|| format!("A{}", c + 1));
            let mut ch = Channel::new(label, analog.rate_hz, samples);
            ch.unit = analog.units.get(c).filter(|u| !u.is_empty()).cloned();
            ch
        })
        .collect();
    Ok(C3dData {
        source: path.to_path_buf(),
        processor: r.processor,
        point_count: points.count,
        point_rate_hz: points.rate_hz,
        frames: points.frames,
        float_format: points.float_format,
        analog_per_frame: analog.per_frame,
        analog_rate_hz: analog.rate_hz,
        analog: channels,
        analog_scaling,
    })
}

/// The header's first bytes and the processor type; then the parameters.
fn open<'a>(path: &'a Path, bytes: &'a [u8]) -> Result<(Reader<'a>, Vec<Param>), EmgError> {
    let mut r = Reader {
        path,
        bytes,
        processor: Processor::Intel,
    };
    let param_block = r.u8(0, "header")? as usize;
    if r.u8(1, "header")? != 0x50 {
        return Err(r.err("header", "not a C3D file (second byte is not 0x50)"));
    }
    if param_block == 0 {
        return Err(r.err("header", "parameter section block number is 0"));
    }
    let param_start = (param_block - 1) * 512;
    r.processor = match r.u8(param_start + 3, "parameter section")? {
        84 => Processor::Intel,
        85 => Processor::Dec,
        86 => Processor::Mips,
        other => {
            return Err(r.err(
                "parameter section",
                format!("unknown processor type {other} (expected 84, 85 or 86)"),
            ))
        }
    };
    let params = read_parameters(&r, param_start)?;
    Ok((r, params))
}

/// The parameter `group:name`, compared without case as the format asks.
fn find<'p>(params: &'p [Param], group: &str, name: &str) -> Option<&'p Param> {
    params
        .iter()
        .find(|p| p.group.eq_ignore_ascii_case(group) && p.name.eq_ignore_ascii_case(name))
}

/// The 3D point data's layout: the POINT parameters, the header where absent.
struct PointLayout {
    count: usize,
    float_format: bool,
    rate_hz: f64,
    data_start: usize,
    frames: usize,
}

impl PointLayout {
    fn read(r: &Reader, params: &[Param]) -> Result<Self, EmgError> {
        let header_points = r.u16(2, "header")? as usize;
        let first_frame = r.u16(6, "header")? as usize;
        let last_frame = r.u16(8, "header")? as usize;
        let header_scale = r.f32(12, "header")?;
        let header_data_start = r.u16(16, "header")? as usize;
        let header_rate = r.f32(20, "header")?;

        let count = match find(params, "POINT", "USED") {
            Some(p) => int_scalar(r, p)? as u16 as usize,
            None => header_points,
        };
        let scale = match find(params, "POINT", "SCALE") {
            Some(p) => float_values(r, p)?.first().copied().unwrap_or(header_scale),
            None => header_scale,
        };
        let rate_hz = match find(params, "POINT", "RATE") {
            Some(p) => float_values(r, p)?.first().copied().unwrap_or(header_rate) as f64,
            None => header_rate as f64,
        };
        let data_start = match find(params, "POINT", "DATA_START") {
            Some(p) => int_scalar(r, p)? as u16 as usize,
            None => header_data_start,
        };
        let mut frames = (last_frame + 1).saturating_sub(first_frame.max(1));
        if let Some(p) = find(params, "POINT", "FRAMES") {
            frames = frames.max(int_scalar(r, p)? as u16 as usize);
        }
        Ok(PointLayout {
            count,
            float_format: scale < 0.0,
            rate_hz,
            data_start,
            frames,
        })
    }

    /// Bytes per stored value: 4 in floating-point files, 2 in integer ones.
    fn word(&self) -> usize {
        if self.float_format {
            4
        } else {
            2
        }
    }
}

/// The analog channels' layout and names: the ANALOG parameters.
struct AnalogLayout {
    used: usize,
    per_frame: usize,
    rate_hz: f64,
    labels: Vec<String>,
    units: Vec<String>,
    unsigned: bool,
}

impl AnalogLayout {
    fn read(r: &Reader, params: &[Param], point_rate_hz: f64) -> Result<Self, EmgError> {
        let header_analog_total = r.u16(4, "header")? as usize;
        let used = match find(params, "ANALOG", "USED") {
            Some(p) => int_scalar(r, p)? as u16 as usize,
            None => 0,
        };
        let per_frame = if used == 0 {
            0
        } else if !header_analog_total.is_multiple_of(used) {
            return Err(r.err(
                "header",
                format!("{header_analog_total} analog samples per frame do not divide among ANALOG:USED = {used} channels"),
            ));
        } else {
            header_analog_total / used
        };
        let rate_hz = match find(params, "ANALOG", "RATE") {
            Some(p) => float_values(r, p)?.first().copied().unwrap_or(0.0) as f64,
            None => point_rate_hz * per_frame as f64,
        };
        if used > 0 && !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(r.err("ANALOG:RATE", format!("{rate_hz} is not a positive rate")));
        }
        let pair = |a: &str, b: &str| [find(params, "ANALOG", a), find(params, "ANALOG", b)];
        let labels = concat_strings(r, &pair("LABELS", "LABELS2"))?;
        let units = concat_strings(r, &pair("UNITS", "UNITS2"))?;
        let unsigned = match find(params, "ANALOG", "FORMAT") {
            Some(p) => string_values(p)
                .first()
                .is_some_and(|s| s.eq_ignore_ascii_case("UNSIGNED")),
            None => false,
        };
        Ok(AnalogLayout {
            used,
            per_frame,
            rate_hz,
            labels,
            units,
            unsigned,
        })
    }
}

/// Each analog channel's offset and scales: ANALOG:SCALE, OFFSET and
/// GEN_SCALE, which the format requires whenever there are analog channels.
fn analog_scaling(
    r: &Reader,
    params: &[Param],
    analog: &AnalogLayout,
) -> Result<Vec<AnalogScaling>, EmgError> {
    let analog_used = analog.used;
    if analog_used == 0 {
        return Ok(Vec::new());
    }
    let required = |name: &str| {
        r.err(
            &format!("ANALOG:{name}"),
            format!(
                "missing, but the file has {analog_used} analog channels (ANALOG:USED) and the \
                 C3D format requires it to scale them"
            ),
        )
    };
    let mut scales: Vec<f64> = Vec::new();
    let mut offsets: Vec<f64> = Vec::new();
    let scale_params = [
        find(params, "ANALOG", "SCALE"),
        find(params, "ANALOG", "SCALE2"),
    ];
    if scale_params[0].is_none() {
        return Err(required("SCALE"));
    }
    for p in scale_params.into_iter().flatten() {
        scales.extend(float_values(r, p)?.into_iter().map(f64::from));
    }
    let offset_params = [
        find(params, "ANALOG", "OFFSET"),
        find(params, "ANALOG", "OFFSET2"),
    ];
    if offset_params[0].is_none() {
        return Err(required("OFFSET"));
    }
    for p in offset_params.into_iter().flatten() {
        offsets.extend(int_values(r, p)?.into_iter().map(|v| {
            if analog.unsigned {
                f64::from(v as u16)
            } else {
                f64::from(v)
            }
        }));
    }
    let gen_scale = match find(params, "ANALOG", "GEN_SCALE") {
        Some(p) => float_values(r, p)?
            .first()
            .copied()
            .map(f64::from)
            .ok_or_else(|| param_err(r, p, "has no value"))?,
        None => return Err(required("GEN_SCALE")),
    };
    for (name, got) in [("SCALE", scales.len()), ("OFFSET", offsets.len())] {
        if got < analog_used {
            return Err(r.err(
                &format!("ANALOG:{name}"),
                format!(
                    "{got} values for {analog_used} analog channels (ANALOG:USED); the C3D \
                     format requires one per channel"
                ),
            ));
        }
    }
    Ok(scales
        .iter()
        .zip(&offsets)
        .take(analog_used)
        .map(|(&scale, &offset)| AnalogScaling {
            offset,
            scale,
            gen_scale,
        })
        .collect())
}

/// Where the data section starts and how long a frame is, checked against
/// the file's size before anything is allocated from the counts.
struct DataSection {
    offset: usize,
    frame_bytes: usize,
}

impl DataSection {
    fn locate(r: &Reader, points: &PointLayout, analog: &AnalogLayout) -> Result<Self, EmgError> {
        let word = points.word();
        let frame_bytes = points
            .count
            .checked_mul(4 * word)
            .and_then(|p| {
                analog
                    .used
                    .checked_mul(analog.per_frame)
                    .and_then(|a| a.checked_mul(word))
                    .and_then(|a| a.checked_add(p))
            })
            .ok_or_else(|| r.err("header", "frame size overflows"))?;
        if points.data_start == 0 {
            return Err(r.err("POINT:DATA_START", "data start block is 0"));
        }
        let offset = (points.data_start - 1) * 512;
        let frames = points.frames;
        let needed = frames
            .checked_mul(frame_bytes)
            .and_then(|n| n.checked_add(offset))
            .ok_or_else(|| r.err("header", "data size overflows"))?;
        if needed > r.bytes.len() {
            let held = r.bytes.len().saturating_sub(offset) / frame_bytes.max(1);
            return Err(r.err(
                "data section",
                format!("truncated: {frames} frames expected, the file holds {held}"),
            ));
        }
        Ok(DataSection {
            offset,
            frame_bytes,
        })
    }
}

/// The analog samples of every frame, scaled to the channels' units; a
/// value that does not scale to a finite number becomes NaN.
fn decode_analog(
    r: &Reader,
    points: &PointLayout,
    analog: &AnalogLayout,
    data: &DataSection,
    scaling: &[AnalogScaling],
) -> Result<Vec<Vec<f64>>, EmgError> {
    let word = points.word();
    let analog_used = analog.used;
    let samples_per_channel = points.frames * analog.per_frame;
    let mut columns: Vec<Vec<f64>> = (0..analog_used)
        .map(|_| Vec::with_capacity(samples_per_channel))
        .collect();
    let factors: Vec<(f64, f64)> = scaling
        .iter()
        .map(|a| (a.offset, a.scale * a.gen_scale))
        .collect();
    for frame in 0..points.frames {
        let analog_at = data.offset + frame * data.frame_bytes + points.count * 4 * word;
        let block = r.slice(
            analog_at,
            analog_used * analog.per_frame * word,
            "data section",
        )?;
        for (s, chunk) in block.chunks_exact(word).enumerate() {
            let channel = s % analog_used;
            let raw = if points.float_format {
                decode_f32(r.processor, [chunk[0], chunk[1], chunk[2], chunk[3]]) as f64
            } else {
                let v = decode_i16(r.processor, [chunk[0], chunk[1]]);
                if analog.unsigned {
                    v as u16 as f64
                } else {
                    v as f64
                }
            };
            if let (Some(col), Some(&(offset, scale))) =
                (columns.get_mut(channel), factors.get(channel))
            {
                let value = (raw - offset) * scale;
                col.push(if value.is_finite() { value } else { f64::NAN });
            }
        }
    }
    Ok(columns)
}

fn read_parameters(r: &Reader, start: usize) -> Result<Vec<Param>, EmgError> {
    let part = "parameter section";
    // The section's end: its block count (byte 3), or the file's end when
    // the count is 0 (some writers leave it so).
    let blocks = r.u8(start + 2, part)? as usize;
    let end = if blocks == 0 {
        r.bytes.len()
    } else {
        start + blocks * 512
    };
    let mut groups: Vec<(u8, String)> = Vec::new();
    let mut raw: Vec<(u8, Param)> = Vec::new();
    let mut visited = std::collections::HashSet::new();
    let mut at = start + 4;
    // Each record points to the next, always forward (checked below), so
    // the chain ends; a record needs at least five bytes, which bounds their
    // number as well.
    let most = end.saturating_sub(start) / 5 + 1;
    for _ in 0..most {
        visited.insert(at);
        let name_len = (r.u8(at, part)? as i8).unsigned_abs() as usize;
        if name_len == 0 {
            return Ok(named_groups(groups, raw));
        }
        let record = |what: &str| format!("{part}, record at byte {at} ({what})");
        let id = r.u8(at + 1, &record("its id"))? as i8;
        let name_bytes = r.slice(at + 2, name_len, &record("its name"))?;
        let name = escape_bytes(name_bytes.trim_ascii());
        let what = if id < 0 {
            format!("group {name}")
        } else {
            format!("parameter {name}")
        };
        let offset_at = at + 2 + name_len;
        let next = r.i16(offset_at, &record(&what))?;
        let body = offset_at + 2;
        if id < 0 {
            groups.push((id.unsigned_abs(), name));
        } else if id > 0 {
            let kind = r.u8(body, &what)? as i8;
            let ndims = r.u8(body + 1, &what)? as usize;
            let dims: Vec<usize> = r
                .slice(body + 2, ndims, &what)?
                .iter()
                .map(|&d| d as usize)
                .collect();
            let elem = match kind {
                -1 | 1 => 1,
                2 => 2,
                4 => 4,
                other => return Err(r.err(&what, format!("unknown data type {other}"))),
            };
            let bytes = dims
                .iter()
                .try_fold(elem, |n: usize, &d| n.checked_mul(d))
                .ok_or_else(|| {
                    r.err(
                        &what,
                        format!("dimensions {dims:?} hold more bytes than any file"),
                    )
                })?;
            let data = r.slice(body + 2 + ndims, bytes, &what)?.to_vec();
            raw.push((
                id as u8,
                Param {
                    group: String::new(),
                    name,
                    kind,
                    dims,
                    data,
                },
            ));
        }
        if next == 0 {
            // The last record.
            return Ok(named_groups(groups, raw));
        }
        let target = offset_at as i64 + i64::from(next);
        let here = format!("the record at byte {at} ({what}) points to byte {target}");
        if target <= at as i64 {
            let why = if visited.contains(&(target as usize)) {
                "an earlier record: the records loop"
            } else {
                "at or before itself"
            };
            return Err(r.err(part, format!("{here}, {why}")));
        }
        if target as u64 >= end as u64 {
            let why = if blocks == 0 {
                format!("past the end of the file ({} bytes)", r.bytes.len())
            } else {
                format!("past the section's end at byte {end} ({blocks} blocks)")
            };
            return Err(r.err(part, format!("{here}, {why}")));
        }
        at = target as usize;
    }
    Err(r.err(
        part,
        format!("more than {most} records, more than the section can hold"),
    ))
}

/// Parameters with their group's name.
fn named_groups(groups: Vec<(u8, String)>, raw: Vec<(u8, Param)>) -> Vec<Param> {
    raw.into_iter()
        .map(|(id, mut p)| {
            p.group = groups
                .iter()
                .find(|(g, _)| *g == id)
                .map(|(_, n)| n.clone())
                .unwrap_or_default();
            p
        })
        .collect()
}

fn param_err(r: &Reader, p: &Param, message: &str) -> EmgError {
    r.err(&format!("{}:{}", p.group, p.name), message)
}

fn int_values(r: &Reader, p: &Param) -> Result<Vec<i16>, EmgError> {
    match p.kind {
        2 => Ok(p
            .data
            .chunks_exact(2)
            .map(|b| decode_i16(r.processor, [b[0], b[1]]))
            .collect()),
        1 => Ok(p.data.iter().map(|&b| b as i16).collect()),
        _ => Err(param_err(r, p, "expected integer values")),
    }
}

fn int_scalar(r: &Reader, p: &Param) -> Result<i16, EmgError> {
    int_values(r, p)?
        .first()
        .copied()
        .ok_or_else(|| param_err(r, p, "has no value"))
}

fn float_values(r: &Reader, p: &Param) -> Result<Vec<f32>, EmgError> {
    match p.kind {
        4 => Ok(p
            .data
            .chunks_exact(4)
            .map(|b| decode_f32(r.processor, [b[0], b[1], b[2], b[3]]))
            .collect()),
        2 => Ok(int_values(r, p)?.into_iter().map(f32::from).collect()),
        _ => Err(param_err(r, p, "expected float values")),
    }
}

/// Character arrays: the first dimension is the string length.
fn string_values(p: &Param) -> Vec<String> {
    if p.kind != -1 {
        return Vec::new();
    }
    let len = p.dims.first().copied().unwrap_or(p.data.len()).max(1);
    p.data
        .chunks(len)
        .map(|c| escape_bytes(c.trim_ascii()))
        .collect()
}

fn concat_strings(r: &Reader, params: &[Option<&Param>]) -> Result<Vec<String>, EmgError> {
    let mut out = Vec::new();
    for p in params.iter().flatten() {
        if p.kind != -1 {
            return Err(param_err(r, p, "expected characters"));
        }
        out.extend(string_values(p));
    }
    Ok(out)
}
