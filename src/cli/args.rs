//! Parsers for command-line values shared by several subcommands.

use anyhow::{bail, Context, Result};
use clap::builder::PossibleValue;
use clap::ValueEnum;
use myofatigue::fatigue::{
    FatigueModelKind, JointClass, Ma2009Params, StudyParams, ThreeCompartmentParams,
};
use myofatigue::model::Sex;
use myofatigue::protocol::{LoadedPhase, ResistDirection, TrunkPad};
use myofatigue::recruitment::Criterion;
use myofatigue::render::CameraPreset;
use myofatigue::sim::trials::StudyTrial;
use std::path::Path;
use std::sync::OnceLock;

/// Headings that group the flags in `--help`; the same flag sits under the
/// same heading in every subcommand.
pub mod heading {
    pub const MODEL: &str = "Model";
    pub const SUBJECT: &str = "Subject";
    pub const PROTOCOL: &str = "Protocol";
    pub const FATIGUE: &str = "Fatigue";
    pub const MUSCLE: &str = "Muscle";
    pub const RECRUITMENT: &str = "Recruitment";
    pub const VIEW: &str = "View";
    pub const OUTPUT: &str = "Output";
    pub const EMG: &str = "EMG";
}

/// A switch given as `on` or `off` (`--min-activation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OnOffArg {
    On,
    Off,
}

impl OnOffArg {
    /// Whether it is `on`.
    pub fn on(self) -> bool {
        self == OnOffArg::On
    }

    /// `on` or `off`.
    pub fn text(self) -> &'static str {
        if self.on() {
            "on"
        } else {
            "off"
        }
    }
}

/// `--fatigue`: the fatigue model, with its default parameters (`--params`
/// changes them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FatigueArg {
    /// The study's EMG-based model.
    Study,
    /// Ma et al. 2009.
    Ma2009,
    /// Three compartments with rest recovery.
    #[value(name = "3cc-r")]
    ThreeCcR,
    /// No fatigue.
    None,
}

impl FatigueArg {
    /// The model with its default parameters.
    pub fn kind(self) -> FatigueModelKind {
        match self {
            FatigueArg::Study => FatigueModelKind::Study(StudyParams::default()),
            FatigueArg::Ma2009 => FatigueModelKind::Ma2009(Ma2009Params::default()),
            FatigueArg::ThreeCcR => {
                FatigueModelKind::ThreeCompartment(ThreeCompartmentParams::default())
            }
            FatigueArg::None => FatigueModelKind::None,
        }
    }
}

/// `--protocol`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ProtocolArg {
    /// Held at --angle under --load.
    Isometric,
    /// Held at --angle under --loads, each for --phase seconds.
    Alternating,
    /// Moved over --range at --velocity under --load.
    Dynamic,
    /// Angles and force over time from --bc FILE.
    Measured,
}

/// `--resist`: which muscles hold the load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ResistArg {
    /// The flexors (a weight in the hand).
    Flexion,
    /// The extensors (pushing down on a pad).
    Extension,
}

impl From<ResistArg> for ResistDirection {
    fn from(arg: ResistArg) -> Self {
        match arg {
            ResistArg::Flexion => ResistDirection::Flexion,
            ResistArg::Extension => ResistDirection::Extension,
        }
    }
}

/// `--loaded-phase`: when a dynamic protocol carries its load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LoadedPhaseArg {
    /// Throughout (a dumbbell).
    Both,
    /// While the coordinate increases.
    Flexion,
    /// While the coordinate decreases.
    Extension,
}

impl From<LoadedPhaseArg> for LoadedPhase {
    fn from(arg: LoadedPhaseArg) -> Self {
        match arg {
            LoadedPhaseArg::Both => LoadedPhase::Both,
            LoadedPhaseArg::Flexion => LoadedPhase::Flexion,
            LoadedPhaseArg::Extension => LoadedPhase::Extension,
        }
    }
}

/// `--sex` of the subject.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SexArg {
    #[value(alias = "m", alias = "man")]
    Male,
    #[value(alias = "f", alias = "woman")]
    Female,
}

impl From<SexArg> for Sex {
    fn from(arg: SexArg) -> Self {
        match arg {
            SexArg::Male => Sex::Male,
            SexArg::Female => Sex::Female,
        }
    }
}

/// `--color`: what the muscle colours show (render, snapshot).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorArg {
    /// Activity f/N: 0..1 on viridis, above 1 (overload) in magenta.
    Activity,
    /// Remaining strength F_cem/F_max: 0.7..1 on plasma.
    Strength,
}

/// A library enum with `ALL` and `name()` offered as a `ValueEnum`: the
/// names stay the library's own (one list, not a copy that can drift).
macro_rules! named_value_enum {
    ($(#[$doc:meta])* $arg:ident($inner:ty)) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $arg(pub $inner);

        impl ValueEnum for $arg {
            fn value_variants<'a>() -> &'a [Self] {
                static ALL: OnceLock<Vec<$arg>> = OnceLock::new();
                ALL.get_or_init(|| <$inner>::ALL.into_iter().map($arg).collect())
            }
            fn to_possible_value(&self) -> Option<PossibleValue> {
                Some(PossibleValue::new(self.0.name()))
            }
        }
    };
}

named_value_enum!(
    /// `--trial`: one of the study's trials.
    TrialArg(StudyTrial)
);
named_value_enum!(
    /// `--pad`: where the trunk rig's pad presses.
    PadArg(TrunkPad)
);
named_value_enum!(
    /// `--camera`: a named viewpoint.
    CameraArg(CameraPreset)
);
named_value_enum!(
    /// `--joint`: the joint class of a muscle.
    JointArg(JointClass)
);

/// Image formats `render` and `snapshot` write, by extension.
pub const IMAGE_EXTENSIONS: &[&str] = &["png"];

/// Refuses an `--out` image whose extension names a format we do not write
/// (`x.jpg` used to get PNG bytes), before any work is done.
pub fn check_image_extension(out: &Path) -> Result<()> {
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext {
        Some(e) if IMAGE_EXTENSIONS.contains(&e.as_str()) => Ok(()),
        Some(e) => bail!(
            "--out {}: cannot write .{e} images (known extensions: {})",
            out.display(),
            IMAGE_EXTENSIONS.join(", ")
        ),
        None => bail!(
            "--out {}: the name needs an image extension (known extensions: {})",
            out.display(),
            IMAGE_EXTENSIONS.join(", ")
        ),
    }
}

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

/// `--force NODE=FX,FY,FZ` (newtons, world axes).
pub fn parse_force(text: &str) -> Result<(String, [f64; 3])> {
    let (node, rest) = text
        .split_once('=')
        .with_context(|| format!("--force {text}: expected NODE=FX,FY,FZ"))?;
    let parts: Vec<&str> = rest.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("--force {text}: needs three force components FX,FY,FZ (N)");
    }
    let mut f = [0.0f64; 3];
    for (k, p) in parts.iter().enumerate() {
        f[k] = p
            .parse()
            .with_context(|| format!("--force {text}: '{p}' is not a number"))?;
        if !f[k].is_finite() {
            bail!("--force {text}: force must be finite");
        }
    }
    Ok((node.trim().to_string(), f))
}

/// `poly:P` or `minmax`: the value parser of `--criterion` (parameterised,
/// so not a `ValueEnum`; clap prints the message after the flag's name).
pub fn parse_criterion(text: &str) -> Result<Criterion, String> {
    let t = text.trim().to_ascii_lowercase();
    if t == "minmax" || t == "min-max" || t == "min/max" {
        return Ok(Criterion::MinMax);
    }
    if let Some(p) = t
        .strip_prefix("poly:")
        .or_else(|| t.strip_prefix("polynomial:"))
    {
        let p: f64 = p.parse().map_err(|_| {
            format!(
                "unknown criterion '{text}': '{p}' is not a number (poly:P with P > 1, or minmax)"
            )
        })?;
        if !(p.is_finite() && p > 1.0) {
            return Err(format!(
                "criterion '{text}': the polynomial exponent must be > 1"
            ));
        }
        return Ok(Criterion::Polynomial { p });
    }
    Err(format!(
        "unknown criterion '{text}' (poly:P with P > 1, or minmax)"
    ))
}

/// A criterion as `--criterion` spells it.
pub fn criterion_text(criterion: &Criterion) -> String {
    match criterion {
        Criterion::Polynomial { p } => format!("poly:{p}"),
        Criterion::MinMax => "minmax".to_string(),
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `.png` in any case is written; other extensions, and none, are
    /// refused with the list of known ones.
    #[test]
    fn image_extension_is_checked() {
        for ok in ["a.png", "dir/b.PNG", "c.Png"] {
            assert!(check_image_extension(Path::new(ok)).is_ok(), "{ok}");
        }
        for bad in ["a.jpg", "b.jpeg", "c", "d.png.tmp"] {
            let err = check_image_extension(Path::new(bad)).expect_err(bad);
            let text = err.to_string();
            assert!(text.contains(bad) && text.contains("png"), "{text}");
        }
    }

    /// Criteria parse to the solver's values and print back as parsed.
    #[test]
    fn criteria_parse_and_print_back() {
        assert_eq!(
            parse_criterion("poly:2.5"),
            Ok(Criterion::Polynomial { p: 2.5 })
        );
        assert_eq!(parse_criterion("MinMax"), Ok(Criterion::MinMax));
        for text in ["poly:3", "minmax"] {
            let c = parse_criterion(text).expect(text);
            assert_eq!(criterion_text(&c), text);
        }
        for bad in ["poly:1", "poly:x", "l2", "poly:inf"] {
            assert!(parse_criterion(bad).is_err(), "{bad}");
        }
    }

    /// The value enums built from library lists offer every library value
    /// under its library name.
    #[test]
    fn named_value_enums_offer_every_library_value() {
        let names = |values: Vec<Option<PossibleValue>>| -> Vec<String> {
            values
                .into_iter()
                .map(|v| v.expect("a name").get_name().to_string())
                .collect()
        };
        assert_eq!(
            names(
                TrialArg::value_variants()
                    .iter()
                    .map(|v| v.to_possible_value())
                    .collect()
            ),
            StudyTrial::ALL.map(|t| t.name().to_string()).to_vec()
        );
        assert_eq!(
            names(
                CameraArg::value_variants()
                    .iter()
                    .map(|v| v.to_possible_value())
                    .collect()
            ),
            CameraPreset::ALL.map(|t| t.name().to_string()).to_vec()
        );
        assert_eq!(JointArg::value_variants().len(), JointClass::ALL.len());
        assert_eq!(PadArg::value_variants().len(), TrunkPad::ALL.len());
        // The fatigue names are the library's own names of the models.
        for arg in FatigueArg::value_variants() {
            let name = arg.to_possible_value().expect("a name");
            assert_eq!(arg.kind().name(), name.get_name());
        }
    }
}
