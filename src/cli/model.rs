//! `myofatigue model`: inspect any supported model (`info`) and convert one
//! into our TOML format (`convert`).

use super::args::{heading, parse_pose};
use anyhow::{Context, Result};
use clap::{Args as ClapArgs, Subcommand};
use myofatigue::import::{resolve_with, ImportOptions, ImportReport, Imported, RegionMap};
use myofatigue::model::{
    kinematics::total_moment_arms, muscle_length, write_model_file, CoordinateKind, CouplingMode,
    Model, Pose, ScalarFunction,
};
use std::path::PathBuf;

/// Inspect or convert a model: built-in name, .toml, MJCF .xml, MJCF folder, .mjcf.toml or .osim.
#[derive(ClapArgs, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub command: ModelCommand,
}

#[derive(Subcommand, Debug)]
pub enum ModelCommand {
    /// Segments, coordinates, muscles with strengths, regions, lengths and moment arms at a pose, and what was not imported.
    Info(InfoArgs),
    /// Write the model in our TOML format (licence and attribution kept).
    Convert(ConvertArgs),
    /// Regenerate the built-in models (assets/models/*.toml) from the MyoSuite MJCF files by their recipes (a developer tool).
    #[command(hide = true)]
    BuildBuiltin(BuildBuiltinArgs),
}

#[derive(ClapArgs, Debug)]
pub struct BuildBuiltinArgs {
    /// The shared data folder (holding mjcf/).
    #[arg(long, default_value = "../shared/data")]
    pub data: PathBuf,
    /// Folder the files are written to (NAME.toml each).
    #[arg(long, default_value = "assets/models")]
    pub out: PathBuf,
    /// Only these built-in models (default: every one with a recipe).
    #[arg(value_name = "NAME")]
    pub names: Vec<String>,
}

#[derive(ClapArgs, Debug)]
pub struct InfoArgs {
    /// Body model: built-in name or file.
    ///
    /// Files: our .toml, MJCF .xml or folder of fragments, .mjcf.toml
    /// manifest, OpenSim .osim.
    #[arg(value_name = "MODEL")]
    pub model: String,
    /// Coordinate values NAME=DEG[,NAME=DEG...] (metres for translational coordinates).
    #[arg(long, default_value = "", help_heading = heading::PROTOCOL)]
    pub pose: String,
    /// Region rules (TOML: [[rules]] pattern, region) tried before the defaults.
    #[arg(long, help_heading = heading::MODEL)]
    pub regions: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long, help_heading = heading::OUTPUT)]
    pub json: bool,
}

#[derive(ClapArgs, Debug)]
pub struct ConvertArgs {
    /// Body model: built-in name or file.
    ///
    /// Files: our .toml, MJCF .xml or folder of fragments, .mjcf.toml
    /// manifest, OpenSim .osim.
    #[arg(value_name = "MODEL")]
    pub model: String,
    /// Region rules (TOML: [[rules]] pattern, region) tried before the defaults.
    #[arg(long, help_heading = heading::MODEL)]
    pub regions: Option<PathBuf>,
    /// Output file (.toml), written atomically.
    #[arg(long, help_heading = heading::OUTPUT)]
    pub out: PathBuf,
}

pub fn run(args: Args) -> Result<()> {
    match args.command {
        ModelCommand::Info(a) => info(a),
        ModelCommand::Convert(a) => convert(a),
        ModelCommand::BuildBuiltin(a) => build_builtin(a),
    }
}

fn build_builtin(a: BuildBuiltinArgs) -> Result<()> {
    let names: Vec<String> = if a.names.is_empty() {
        myofatigue::import::recipe::RECIPES
            .iter()
            .map(|s| s.to_string())
            .collect()
    } else {
        a.names
    };
    for name in &names {
        let text = myofatigue::import::recipe::build_builtin(name, &a.data)
            .with_context(|| format!("building the built-in model '{name}'"))?;
        let path = a.out.join(format!("{name}.toml"));
        myofatigue::atomic::write_atomically(&path, |w| {
            std::io::Write::write_all(w, text.as_bytes())
        })
        .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn load(spec: &str, regions: &Option<PathBuf>) -> Result<Imported> {
    let mut options = ImportOptions::default();
    if let Some(path) = regions {
        let text = myofatigue::input::read_text(path)
            .with_context(|| format!("reading region rules {}", path.display()))?;
        options.regions = RegionMap::from_toml(&text, &path.display().to_string())?;
    }
    // The library's error names the file (or the unknown built-in name).
    resolve_with(spec, &options).context("loading the model")
}

fn describe_function(f: &ScalarFunction, x: &str) -> String {
    match f {
        ScalarFunction::Polynomial(c) => {
            let terms: Vec<String> = c
                .iter()
                .enumerate()
                .filter(|(_, v)| **v != 0.0)
                .map(|(k, v)| match k {
                    0 => format!("{v}"),
                    1 => format!("{v}*{x}"),
                    _ => format!("{v}*{x}^{k}"),
                })
                .collect();
            if terms.is_empty() {
                "0".into()
            } else {
                terms.join(" + ")
            }
        }
        ScalarFunction::Spline(s) => format!("spline of {x} ({} knots)", s.x.len()),
        ScalarFunction::PiecewiseLinear { x: k, .. } => {
            format!("piecewise linear in {x} ({} knots)", k.len())
        }
    }
}

fn value_text(model: &Model, i: usize, v: f64) -> String {
    match model.coordinates[i].kind {
        CoordinateKind::Rotational => format!("{:.2} deg", v.to_degrees()),
        CoordinateKind::Translational => format!("{:.4} m", v),
    }
}

/// What `info` reports about a model at a pose, worked out once for the
/// text and the JSON output.
struct InfoFacts<'a> {
    model: &'a Model,
    report: &'a ImportReport,
    q: Vec<f64>,
    independent: Vec<usize>,
    /// Per muscle: its length at the pose (m).
    lengths: Vec<f64>,
    /// Per muscle: (coordinate, total moment arm) at the pose.
    arms: Vec<Vec<(usize, f64)>>,
    /// Independent coordinates no muscle spans at the pose.
    unspanned: Vec<&'a str>,
    locked_names: Vec<&'a str>,
    node_names: Vec<&'a str>,
}

impl<'a> InfoFacts<'a> {
    fn new(imported: &'a Imported, q: Vec<f64>) -> Result<Self> {
        let model = &imported.model;
        let pose = Pose::new(model, &q)?;
        let independent = model.independent_coordinates();
        let lengths: Vec<f64> = (0..model.muscles.len())
            .map(|i| muscle_length(model, &pose, i))
            .collect();
        let arms: Vec<Vec<(usize, f64)>> = (0..model.muscles.len())
            .map(|i| total_moment_arms(model, &pose, i))
            .collect();
        // Independent coordinates with no muscle's moment arm at the pose: a
        // load there needs the rig (--supported); locked ones hold themselves.
        let unspanned: Vec<&str> = independent
            .iter()
            .filter(|&&c| {
                !arms
                    .iter()
                    .flatten()
                    .any(|(k, r)| *k == c && r.abs() > 1e-7)
            })
            .map(|&c| model.coordinates[c].name.as_str())
            .collect();
        let locked_names: Vec<&str> = model
            .coordinates
            .iter()
            .filter(|c| c.locked)
            .map(|c| c.name.as_str())
            .collect();
        let node_names: Vec<&str> = model.nodes.iter().map(|n| n.name.as_str()).collect();
        Ok(InfoFacts {
            model,
            report: &imported.report,
            q,
            independent,
            lengths,
            arms,
            unspanned,
            locked_names,
            node_names,
        })
    }
}

fn info(args: InfoArgs) -> Result<()> {
    let imported = load(&args.model, &args.regions)?;
    let model = &imported.model;
    let q = model.pose_from_degrees(&parse_pose(&args.pose)?)?;
    for note in model.range_notes(&q) {
        eprintln!("note: {note}");
    }
    let facts = InfoFacts::new(&imported, q)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&info_json(&facts))?);
        return Ok(());
    }
    print_counts_and_segments(&facts);
    print_coordinates(&facts);
    print_frame_nodes_and_protocol(&facts);
    print_regions_and_muscles(&facts);
    print_import_report(facts.report);
    Ok(())
}

/// The whole `info --json` document.
fn info_json(f: &InfoFacts) -> serde_json::Value {
    let model = f.model;
    serde_json::json!({
        "name": model.name,
        "source": model.source_path.as_ref().map(|p| p.display().to_string()),
        "segments": json_segments(model),
        "coordinates": json_coordinates(model, &f.q),
        "independent_coordinates": f.independent.iter().map(|&i| model.coordinates[i].name.clone()).collect::<Vec<_>>(),
        "unspanned_coordinates": f.unspanned,
        "locked_coordinates": f.locked_names,
        "nodes": f.node_names,
        "up": model.up.to_array(),
        "anterior": model.anterior.to_array(),
        "default_protocol": model.default_protocol.as_ref().map(|p| serde_json::json!({
            "coordinate": p.coordinate,
            "node": p.node,
            "resist": p.resist.name(),
            "angle_deg": p.angle_deg,
            "load_percent": p.load_percent,
            "supported": p.supported,
            "duration_s": p.duration_s,
            "trial": p.trial,
        })),
        "regions": json_regions(model),
        "muscles": json_muscles(f),
        "wraps": model.wraps.len(),
        "unsupported": f.report.unsupported,
        "notes": f.report.notes,
    })
}

fn json_segments(model: &Model) -> Vec<serde_json::Value> {
    model
        .segments
        .iter()
        .skip(1)
        .map(|s| {
            serde_json::json!({
                "name": s.name,
                "parent": s.parent.and_then(|p| model.segments.get(p)).map(|p| p.name.clone()),
                "joint": format!("{:?}", s.joint.kind).to_lowercase(),
                "mass_kg": s.mass_kg,
                "mesh": s.visual.as_ref().and_then(|v| v.mesh.as_ref()).map(|m| m.display().to_string()),
            })
        })
        .collect()
}

fn json_coordinates(model: &Model, q: &[f64]) -> Vec<serde_json::Value> {
    model
        .coordinates
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let role = if c.locked {
                "locked"
            } else if c.coupling.is_some() {
                "coupled"
            } else {
                "independent"
            };
            serde_json::json!({
                "name": c.name,
                "kind": format!("{:?}", c.kind).to_lowercase(),
                "role": role,
                "value": q[i],
                "range": c.range_rad.map(|(lo, hi)| [lo, hi]),
                "driver": c.coupling.as_ref().map(|k| model.coordinates[k.driver].name.clone()),
                "coupling_mode": c.coupling.as_ref().map(|k| format!("{:?}", k.mode).to_lowercase()),
                "function": c.coupling.as_ref().map(|k| describe_function(&k.function, &model.coordinates[k.driver].name)),
            })
        })
        .collect()
}

fn json_muscles(f: &InfoFacts) -> Vec<serde_json::Value> {
    let model = f.model;
    model
        .muscles
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let arms: serde_json::Map<String, serde_json::Value> = f.arms[i]
                .iter()
                .map(|(c, r)| (model.coordinates[*c].name.clone(), serde_json::json!(r)))
                .collect();
            serde_json::json!({
                "name": m.name,
                "strength_n": m.strength_n,
                "region": m.region,
                "side": format!("{:?}", m.side).to_lowercase(),
                "length_m": f.lengths[i],
                "wraps": m.wraps.iter().map(|w| model.wraps[w.wrap].name.clone()).collect::<Vec<_>>(),
                "moment_arms_m": arms,
            })
        })
        .collect()
}

fn json_regions(model: &Model) -> Vec<serde_json::Value> {
    model
        .regions()
        .into_iter()
        .map(|r| {
            let members: Vec<&str> = model
                .muscles
                .iter()
                .filter(|m| m.region == r)
                .map(|m| m.name.as_str())
                .collect();
            serde_json::json!({"name": r, "muscles": members.len()})
        })
        .collect()
}

/// The first line (what the model has), its source and the segments.
fn print_counts_and_segments(f: &InfoFacts) {
    let model = f.model;
    let coupled = model
        .coordinates
        .iter()
        .filter(|c| c.coupling.is_some())
        .count();
    let locked = model.coordinates.iter().filter(|c| c.locked).count();
    println!(
        "model {}: {} segments, {} coordinates ({} independent, {} coupled, {} locked), {} muscles, {} wrapping surfaces",
        model.name,
        model.segments.len() - 1,
        model.coordinates.len(),
        f.independent.len(),
        coupled,
        locked,
        model.muscles.len(),
        model.wraps.len()
    );
    if let Some(p) = &model.source_path {
        println!("source: {}", p.display());
    }
    println!("\nsegments:");
    for s in model.segments.iter().skip(1) {
        let parent = s
            .parent
            .and_then(|p| model.segments.get(p))
            .map_or("-", |p| p.name.as_str());
        let mesh = s
            .visual
            .as_ref()
            .and_then(|v| v.mesh.as_ref())
            .and_then(|m| m.file_name())
            .map(|f| format!(", mesh {}", f.to_string_lossy()))
            .unwrap_or_default();
        println!(
            "  {:<20} parent {:<16} {:<10} {:>8.3} kg{mesh}",
            s.name,
            parent,
            format!("{:?}", s.joint.kind).to_lowercase(),
            s.mass_kg
        );
    }
}

/// Each coordinate (locked, coupled or independent at the pose), then the
/// unspanned and the locked ones.
fn print_coordinates(f: &InfoFacts) {
    let model = f.model;
    println!("\ncoordinates:");
    for (i, c) in model.coordinates.iter().enumerate() {
        let range = c
            .range_rad
            .map(|(lo, hi)| {
                format!(
                    " range [{}, {}]",
                    value_text(model, i, lo),
                    value_text(model, i, hi)
                )
            })
            .unwrap_or_default();
        if c.locked {
            println!(
                "  {:<22} locked at {}",
                c.name,
                value_text(model, i, c.default_rad)
            );
        } else if let Some(k) = &c.coupling {
            let driver = &model.coordinates[k.driver].name;
            let mode = match k.mode {
                CouplingMode::Constraint => "constraint",
                CouplingMode::Driver => "driver",
            };
            println!(
                "  {:<22} coupled ({mode}): {} = {}",
                c.name,
                c.name,
                describe_function(&k.function, driver)
            );
        } else {
            println!(
                "  {:<22} independent, at {}{range}",
                c.name,
                value_text(model, i, f.q[i])
            );
        }
    }
    if !f.unspanned.is_empty() {
        println!(
            "\ncoordinates no muscle spans at the pose ({}; a load there needs --supported): {}",
            f.unspanned.len(),
            f.unspanned.join(", ")
        );
    }
    if !f.locked_names.is_empty() {
        println!(
            "locked coordinates ({}; they hold themselves): {}",
            f.locked_names.len(),
            f.locked_names.join(", ")
        );
    }
}

/// The model's up and front, its load nodes and its default protocol.
fn print_frame_nodes_and_protocol(f: &InfoFacts) {
    let model = f.model;
    println!(
        "\nup {:?}, anterior {:?}",
        model.up.to_array(),
        model.anterior.to_array()
    );
    println!(
        "\nnodes ({}; --node NAME): {}",
        f.node_names.len(),
        f.node_names.join(", ")
    );
    match &model.default_protocol {
        Some(p) => println!(
            "\ndefault protocol: {} at {} deg, {} % resisted in {}, load at {}, supported [{}], {} s{}",
            p.coordinate,
            p.angle_deg,
            p.load_percent,
            p.resist.name(),
            p.node,
            p.supported.join(", "),
            p.duration_s,
            p.trial
                .as_ref()
                .map(|t| format!(" (the study trial {t})"))
                .unwrap_or_default()
        ),
        None => println!(
            "\ndefault protocol: none (simulate, snapshot and render --time need --coordinate and --node)"
        ),
    }
}

/// Strength per region, then each muscle's length and moment arms at the
/// pose.
fn print_regions_and_muscles(f: &InfoFacts) {
    let model = f.model;
    println!("\nregions:");
    for r in model.regions() {
        let (n, total) = model
            .muscles
            .iter()
            .filter(|m| m.region == r)
            .fold((0, 0.0), |(n, t), m| (n + 1, t + m.strength_n));
        println!("  {r:<16} {n:>4} muscles, {total:>9.1} N in total");
    }
    println!(
        "\nmuscles at the pose (length; moment arms about the independent coordinates, total derivatives through the couplings, mm; zeros left out):"
    );
    println!(
        "  {:<22} {:>10} {:<14} {:>10}  moment arms",
        "name", "F0 N", "region", "length mm"
    );
    for (i, m) in model.muscles.iter().enumerate() {
        let list: Vec<String> = f.arms[i]
            .iter()
            .filter(|(_, r)| r.abs() > 1e-7)
            .map(|(c, r)| format!("{}={:+.1}", model.coordinates[*c].name, r * 1000.0))
            .collect();
        println!(
            "  {:<22} {:>10.1} {:<14} {:>10.1}  {}",
            m.name,
            m.strength_n,
            m.region,
            f.lengths[i] * 1000.0,
            list.join(" ")
        );
    }
}

/// What the import did not carry over, and its notes.
fn print_import_report(report: &ImportReport) {
    if !report.unsupported.is_empty() {
        println!("\nnot supported ({}):", report.unsupported.len());
        for u in &report.unsupported {
            println!("  - {u}");
        }
    }
    if !report.notes.is_empty() {
        println!("\nnotes:");
        for n in &report.notes {
            println!("  - {n}");
        }
    }
}

fn convert(args: ConvertArgs) -> Result<()> {
    let imported = load(&args.model, &args.regions)?;
    let mut header = vec![
        format!(
            "Converted by myofatigue {} from {}",
            env!("CARGO_PKG_VERSION"),
            imported
                .model
                .source_path
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_else(|| args.model.clone())
        ),
        String::new(),
    ];
    if !imported.attribution.is_empty() {
        header.push(
            "Licence and attribution of the source (full licence text in the `license` field):"
                .into(),
        );
        header.extend(imported.attribution.iter().cloned());
        header.push(String::new());
    }
    if !imported.report.unsupported.is_empty() {
        header.push("Not carried over from the source:".into());
        header.extend(imported.report.unsupported.iter().map(|u| format!("- {u}")));
        header.push(String::new());
    }
    if !imported.report.notes.is_empty() {
        header.push("Import notes:".into());
        header.extend(imported.report.notes.iter().map(|u| format!("- {u}")));
    }
    // Entries may span lines (licence comments); one comment line each.
    let header: Vec<String> = header
        .iter()
        .flat_map(|h| {
            if h.is_empty() {
                vec![String::new()]
            } else {
                h.lines().map(str::to_string).collect()
            }
        })
        .collect();
    write_model_file(&imported.model, &args.out, &header)
        .with_context(|| format!("writing {}", args.out.display()))?;
    // A converted file must read back.
    myofatigue::model::load_model_file(&args.out)
        .with_context(|| format!("reading back {}", args.out.display()))?;
    println!(
        "wrote {} ({} segments, {} coordinates, {} muscles, {} wraps)",
        args.out.display(),
        imported.model.segments.len() - 1,
        imported.model.coordinates.len(),
        imported.model.muscles.len(),
        imported.model.wraps.len()
    );
    Ok(())
}
