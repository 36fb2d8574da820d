//! `myofatigue solve`: one recruitment at one pose and load.

use super::args::{criterion_text, heading, parse_criterion, parse_force, parse_pose, OnOffArg};
use anyhow::{Context, Result};
use clap::Args as ClapArgs;
use glam::DVec3;
use myofatigue::dynamics::{equilibrium, MotionState};
use myofatigue::import::resolve_model;
use myofatigue::model::{LoadFrame, NodeLoad};
use myofatigue::recruitment::{solve, Criterion, RecruitmentOptions, RecruitmentProblem};

/// Solve the muscle recruitment at one static pose under node loads.
#[derive(ClapArgs, Debug, Clone)]
pub struct Args {
    /// Body model: built-in name (arm, trunk) or file.
    ///
    /// Files: our .toml, MJCF .xml or folder of fragments, .mjcf.toml
    /// manifest, OpenSim .osim.
    #[arg(long, default_value = "arm", help_heading = heading::MODEL)]
    pub model: String,
    /// Coordinate values in degrees, NAME=DEG[,NAME=DEG...]; others keep their defaults.
    #[arg(long, default_value = "", help_heading = heading::PROTOCOL)]
    pub pose: String,
    /// External force NODE=FX,FY,FZ (N, world axes; repeatable).
    ///
    /// Without any, the model's default loads apply.
    #[arg(long = "force", alias = "load", help_heading = heading::PROTOCOL)]
    pub forces: Vec<String>,
    /// Recruitment criterion: poly:P (P > 1) or minmax.
    #[arg(long, default_value = "poly:3", value_parser = parse_criterion, help_heading = heading::RECRUITMENT)]
    pub criterion: Criterion,
    /// Enforce f <= N (activity at most 1); off reports overload instead.
    #[arg(long, help_heading = heading::RECRUITMENT)]
    pub upper_bound: bool,
    /// The model's minimum activations as lower bounds.
    ///
    /// On keeps each muscle's activity at or above its minimum activation
    /// (OpenSim minimum_activation, a MuJoCo ctrlrange lower end): force >=
    /// a_min x current strength. Off ignores them.
    #[arg(long, value_enum, ignore_case = true, default_value = "on", value_name = "on|off", hide_possible_values = true, help_heading = heading::RECRUITMENT)]
    pub min_activation: OnOffArg,
    /// Print JSON instead of a table.
    #[arg(long, help_heading = heading::OUTPUT)]
    pub json: bool,
}

impl Default for Args {
    fn default() -> Self {
        Args {
            model: "arm".into(),
            pose: String::new(),
            forces: vec![],
            criterion: Criterion::default(),
            upper_bound: false,
            min_activation: OnOffArg::On,
            json: false,
        }
    }
}

pub fn run(args: Args) -> Result<()> {
    let model = resolve_model(&args.model).context("loading the model")?;
    let q = model.pose_from_degrees(&parse_pose(&args.pose)?)?;
    for note in model.range_notes(&q) {
        eprintln!("note: {note}");
    }
    let loads: Vec<NodeLoad> = if args.forces.is_empty() {
        model.default_loads.clone()
    } else {
        let mut v = Vec::new();
        for text in &args.forces {
            let (node, f) = parse_force(text)?;
            let i = model.node_index(&node).with_context(|| {
                format!(
                    "--force {text}: model '{}' has no node '{node}'",
                    model.name
                )
            })?;
            v.push(NodeLoad {
                node: i,
                force_n: DVec3::from_array(f),
                torque_n_m: DVec3::ZERO,
                frame: LoadFrame::Global,
            });
        }
        v
    };
    let eq = equilibrium(&model, &MotionState::at_rest(q.clone()), &loads)?;
    let strengths: Vec<f64> = model.muscles.iter().map(|m| m.strength_n).collect();
    let options = RecruitmentOptions {
        criterion: args.criterion,
        upper_bound: args.upper_bound,
        min_activation: args.min_activation.on(),
        ..Default::default()
    };
    let floors = model.min_activations();
    let problem = RecruitmentProblem {
        coordinate_names: &eq.coordinate_names,
        muscle_names: &eq.muscle_names,
        moment_arms_m: &eq.moment_arms_m,
        required_n_m: &eq.required_n_m,
        strengths_n: &strengths,
        min_activities: &floors,
    };
    let sol = solve(&problem, &options)
        .with_context(|| format!("recruitment on model '{}'", model.name))?;
    if args.json {
        let muscles: Vec<_> = model
            .muscles
            .iter()
            .enumerate()
            .map(|(i, m)| serde_json::json!({"name": m.name, "force_n": sol.forces_n[i], "activity": sol.activities[i]}))
            .collect();
        let coords: Vec<_> = eq
            .coordinate_names
            .iter()
            .zip(&eq.required_n_m)
            .map(|(n, t)| serde_json::json!({"name": n, "required_n_m": t}))
            .collect();
        let out = serde_json::json!({
            "status": sol.status.to_string(),
            "residual": sol.residual_rel,
            "iterations": sol.iterations,
            "objective": sol.objective,
            "coordinates": coords,
            "muscles": muscles,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    // The minimum activation is named only where the model has one.
    let floor_text = if model.has_min_activations() {
        format!(", minimum activation {}", args.min_activation.text())
    } else {
        String::new()
    };
    println!(
        "model {} ({} muscles), criterion {}, upper bound {}{floor_text}",
        model.name,
        model.muscles.len(),
        criterion_text(&args.criterion),
        if args.upper_bound { "on" } else { "off" }
    );
    println!(
        "pose: {}",
        model
            .coordinates
            .iter()
            .zip(&q)
            .map(|(c, v)| format!("{}={:.1}", c.name, v.to_degrees()))
            .collect::<Vec<_>>()
            .join(" ")
    );
    println!("{:<24} {:>14}", "coordinate", "required N m");
    for (n, t) in eq.coordinate_names.iter().zip(&eq.required_n_m) {
        println!("{n:<24} {t:>14.4}");
    }
    println!();
    println!("{:<24} {:>12} {:>10}", "muscle", "force N", "activity");
    for (i, m) in model.muscles.iter().enumerate() {
        let flag = if sol.activities[i] > 1.0 {
            "  overload"
        } else {
            ""
        };
        println!(
            "{:<24} {:>12.3} {:>10.4}{flag}",
            m.name, sol.forces_n[i], sol.activities[i]
        );
    }
    println!();
    println!(
        "status: {}, iterations: {}, relative residual: {:.2e}",
        sol.status, sol.iterations, sol.residual_rel
    );
    Ok(())
}
