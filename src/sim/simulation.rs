//! The stepping simulation: model, subject, protocol, fatigue model and
//! recruitment settings in one object, stepped on demand.

use super::config::{MaxTorque, SimConfig};
use super::error::{SimError, SolveFor};
use super::history::{History, RunKind, RunRecord, StepRecord};
use super::loads::LoadGeometry;
use super::max_torque::max_external_torque_n_m;
use std::collections::HashMap;
use std::sync::Mutex;

use crate::dynamics::{equilibrium_kept, Equilibrium, MotionState, RowNames};
use crate::fatigue::{FatigueModel, JointClass, MuscleFatigueInput, MuscleFatigueState};
use crate::import::resolve_source;
use crate::model::{scaling::scale_model, Model, MomentArmCache, NodeLoad, Pose};
use crate::protocol::{DrivenCoordinate, LoadDemand, ProtocolKind, ProtocolSample};
use crate::recruitment::{Recruiter, RecruitmentSolution};

/// Angle step of the maximum-torque table of dynamic protocols (degrees).
const MAX_TORQUE_TABLE_STEP_DEG: f64 = 5.0;
/// Most steps one run may take: 2 million is 5.5 h at the study's
/// dt = 0.01 s, while every step keeps a record of every muscle of both
/// runs (about 2.5 kB on the arm, 14 kB on the trunk).
pub const MAX_STEPS: usize = 2_000_000;

/// The boundary conditions of one step: the motion, the external loads at
/// the nodes, their torque about the driven coordinate (N m) and the load in
/// percent of the maximum.
#[derive(Debug)]
struct Boundary {
    state: MotionState,
    loads: Vec<NodeLoad>,
    torque_n_m: f64,
    load_percent: f64,
}

/// One run of the pair: its fatigue model, per-muscle states and recruiter.
struct Run {
    model: Box<dyn FatigueModel>,
    /// The muscles as `model` reads them (`FatigueModel::resolved_input`).
    inputs: Vec<MuscleFatigueInput>,
    states: Vec<MuscleFatigueState>,
    recruiter: Recruiter,
    /// The strengths of this step's problem (reused buffer).
    strengths: Vec<f64>,
    /// The last solution (its vectors reused by every solve) and the
    /// strengths it was solved for, valid while `solved` and the
    /// equilibrium (pose, loads) stays the same: a run whose strengths do
    /// not change either (the control run of a hold) poses the same problem
    /// again, and gets the same answer without a solve.
    solution: RecruitmentSolution,
    solved_for: Vec<f64>,
    solved: bool,
    /// Whether the recruiter's last problem was solved without an error and
    /// had the current equilibrium's moment arms: the next one's are then
    /// known to be the same (`Recruiter::solve_into_same_moment_arms`).
    arms_posed: bool,
}

/// A fatigue simulation with its control run and history.
pub struct Simulation {
    config: SimConfig,
    /// The model scaled to the subject.
    model: Model,
    inputs: Vec<MuscleFatigueInput>,
    driven_coordinate: usize,
    load_nodes: Vec<usize>,
    /// Coordinates whose moments the muscles balance (model's balanced
    /// coordinates minus those the protocol's rig supports).
    balanced_rows: Vec<usize>,
    /// The names of those rows and of the muscles, shared by every step's
    /// equilibrium.
    row_names: RowNames,
    /// (angle rad, maximum external torque N m), sorted by angle.
    max_torque_table: Vec<(f64, f64)>,
    fatigued: Run,
    control: Run,
    step_index: usize,
    n_steps: usize,
    history: History,
    /// The last step's boundary conditions and their equilibrium: an
    /// isometric trial holds pose and load, so its moment arms and required
    /// moments are computed once, not every step.
    last_equilibrium: Option<(MotionState, Vec<NodeLoad>, Equilibrium)>,
    /// The last step's prescription (driven coordinates and load) and the
    /// boundary conditions made of it.
    last_boundary: Option<(Vec<DrivenCoordinate>, LoadDemand, Boundary)>,
    /// Each muscle's moment arms at the pose they were last computed for:
    /// a trial that moves one joint computes only the muscles crossing it
    /// again.
    moment_arms: MomentArmCache,
    /// Each muscle's index in `history.regions`.
    muscle_region: Vec<usize>,
    /// Model index of the balanced coordinate whose moment contributions
    /// the records keep: `History::moment_coordinate`.
    moment_coordinate: Option<usize>,
    /// What the user should know about this set-up that is not an error:
    /// protocol angles beyond a coordinate's range.
    notes: Vec<String>,
}

/// Coordinates whose moment contributions by region a simulation records,
/// in order of preference: the trunk's flexion at L5/S1, else the
/// protocol's driven coordinate (the elbow for the arm), whichever the
/// muscles balance first.
const MOMENT_COORDINATES: [&str; 1] = ["L5_S1_flexion"];

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("model", &self.model.name)
            .field("t_s", &self.time_s())
            .finish()
    }
}

fn joint_class(model: &Model, i: usize) -> Result<JointClass, SimError> {
    let m = &model.muscles[i];
    match &m.endurance_joint {
        None => Ok(JointClass::General),
        Some(name) => name.parse().map_err(|source| SimError::MuscleFatigue {
            muscle: m.name.clone(),
            source,
        }),
    }
}

/// The angles (deg) of a protocol's maximum-torque table: its one angle, or
/// its range in steps of at most `MAX_TORQUE_TABLE_STEP_DEG`; none for a
/// measured protocol.
fn table_angles_deg(kind: &ProtocolKind) -> Option<Vec<f64>> {
    Some(match kind {
        ProtocolKind::Isometric { angle_deg, .. } | ProtocolKind::Alternating { angle_deg, .. } => {
            vec![*angle_deg]
        }
        ProtocolKind::Dynamic {
            from_deg, to_deg, ..
        } => {
            let (lo, hi) = (from_deg.min(*to_deg), from_deg.max(*to_deg));
            let n = ((hi - lo) / MAX_TORQUE_TABLE_STEP_DEG).ceil().max(1.0) as usize;
            (0..=n)
                .map(|k| lo + (hi - lo) * k as f64 / n as f64)
                .collect()
        }
        ProtocolKind::Measured(_) => return None,
    })
}

/// Most tables a [`MaxTorqueTables`] keeps.
const MAX_TABLES_KEPT: usize = 256;

/// Maximum-torque tables shared between simulations (see
/// [`Simulation::with_model_and_tables`]); safe to share between threads.
#[derive(Debug, Default)]
pub struct MaxTorqueTables {
    tables: Mutex<HashMap<String, Vec<(f64, f64)>>>,
}

impl MaxTorqueTables {
    fn get(&self, key: &str) -> Option<Vec<(f64, f64)>> {
        self.tables.lock().ok()?.get(key).cloned()
    }

    fn insert(&self, key: String, table: Vec<(f64, f64)>) {
        if let Ok(mut tables) = self.tables.lock() {
            // A key spells out every strength (kilobytes on the trunk): a
            // study of thousands of subjects keeps only the recent ones
            // (runs are taken roughly subject by subject).
            if tables.len() >= MAX_TABLES_KEPT {
                tables.clear();
            }
            tables.insert(key, table);
        }
    }

    /// How many tables it holds.
    pub fn len(&self) -> usize {
        self.tables.lock().map(|t| t.len()).unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Simulation {
    /// Load and scale the model, check the protocol against it and prepare
    /// both runs. The model is given by name or path in `config.model`.
    pub fn new(config: SimConfig) -> Result<Simulation, SimError> {
        let base = resolve_source(&config.model)?;
        Self::with_model(config, &base)
    }

    /// As [`Simulation::new`] with an already loaded (unscaled) model.
    pub fn with_model(config: SimConfig, base: &Model) -> Result<Simulation, SimError> {
        let mut sim = Self::assemble(config, base)?;
        sim.max_torque_table = sim.build_max_torque_table()?;
        Ok(sim)
    }

    /// As [`Simulation::with_model`], taking the maximum-torque table from
    /// `tables` when a simulation of the same subject, model and pose range
    /// made it before (and adding it there otherwise). A cohort's trials at
    /// several loads share one table per subject and trial: the search is
    /// a few dozen min/max programmes per angle, up to a tenth of a run.
    /// `tables` must only ever see simulations of the same `base` models
    /// (its key names the model by `config.model`).
    pub fn with_model_and_tables(
        config: SimConfig,
        base: &Model,
        tables: &MaxTorqueTables,
    ) -> Result<Simulation, SimError> {
        let mut sim = Self::assemble(config, base)?;
        let key = sim.max_torque_key();
        sim.max_torque_table = match tables.get(&key) {
            Some(table) => table,
            None => {
                let table = sim.build_max_torque_table()?;
                tables.insert(key, table.clone());
                table
            }
        };
        Ok(sim)
    }

    /// Everything `build_max_torque_table` reads, as text: the model and
    /// subject it was scaled from, the angles, the pose around them, the
    /// load's node and direction, the strengths and the balanced rows.
    fn max_torque_key(&self) -> String {
        let p = &self.config.protocol;
        let f_max: Vec<f64> = self.inputs.iter().map(|m| m.f_max_n).collect();
        format!(
            "{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
            self.config.model,
            self.config.subject,
            self.config.max_torque,
            table_angles_deg(&p.kind),
            self.base_coordinates(),
            self.driven_coordinate,
            self.load_nodes,
            p.resist,
            p.node,
            f_max,
            self.balanced_rows,
        )
    }

    /// The simulation without its maximum-torque table.
    fn assemble(mut config: SimConfig, base: &Model) -> Result<Simulation, SimError> {
        config.protocol.validate()?;
        config.fatigue.validate()?;
        if !(config.dt_s.is_finite() && config.dt_s > 0.0 && config.dt_s <= 1.0) {
            return Err(SimError::TimeStep { dt_s: config.dt_s });
        }
        let model = scale_model(base, &config.subject)?;
        if let ProtocolKind::Measured(m) = &mut config.protocol.kind {
            // Names the model lacks are mapped through the aliases (OpenSim's
            // arm26 to the built-in arm) or refused, naming file and column.
            let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
            let translational: Vec<&str> = model
                .coordinates
                .iter()
                .filter(|c| c.kind == crate::model::CoordinateKind::Translational)
                .map(|c| c.name.as_str())
                .collect();
            m.map_to_model(&model.name, &names, &translational)?;
        }
        let p = &config.protocol;
        let driven_coordinate = model.coordinate_index(&p.coordinate).ok_or_else(|| {
            SimError::DrivenCoordinateMissing {
                coordinate: p.coordinate.clone(),
                model: model.name.clone(),
            }
        })?;
        let load_nodes = p
            .load_node_names()
            .map(|name| {
                model
                    .node_index(name)
                    .ok_or_else(|| SimError::LoadNodeMissing {
                        node: name.to_string(),
                        model: model.name.clone(),
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        for (name, _) in &p.fixed_deg {
            if model.coordinate_index(name).is_none() {
                return Err(SimError::FixedCoordinateMissing {
                    coordinate: name.clone(),
                    model: model.name.clone(),
                });
            }
        }
        let mut supported = Vec::new();
        for name in &p.supported {
            // The elbow rig's supports for a model without a shoulder support
            // nothing (the elbow protocols run unchanged); any other name
            // the model lacks is a mistake (`--supported NOPE` used to be
            // ignored, and the shoulder then took the load).
            match model.coordinate_index(name) {
                Some(i) => supported.push(i),
                None if crate::protocol::ELBOW_RIG_SUPPORTS.contains(&name.as_str()) => {}
                None => {
                    return Err(SimError::SupportedCoordinateMissing {
                        coordinate: name.clone(),
                        model: model.name.clone(),
                        available: model
                            .coordinates
                            .iter()
                            .map(|c| c.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", "),
                    })
                }
            }
        }
        if supported.contains(&driven_coordinate) {
            return Err(SimError::DrivenCoordinateSupported {
                coordinate: p.coordinate.clone(),
            });
        }
        let balanced_rows: Vec<usize> = model
            .balanced_coordinates()
            .into_iter()
            .filter(|i| !supported.contains(i))
            .collect();
        let mut inputs = Vec::with_capacity(model.muscles.len());
        for (i, m) in model.muscles.iter().enumerate() {
            inputs.push(MuscleFatigueInput {
                name: m.name.clone(),
                f_max_n: m.strength_n,
                joint: joint_class(&model, i)?,
                rate_per_percent: m.fatigue_rate_per_percent,
                region: m.region.clone(),
            });
        }
        let build_run = |fm: Box<dyn FatigueModel>| -> Result<Run, SimError> {
            for input in &inputs {
                fm.validate_muscle(input)
                    .map_err(|source| SimError::MuscleFatigue {
                        muscle: input.name.clone(),
                        source,
                    })?;
            }
            let states = inputs.iter().map(|m| fm.initial_state(m)).collect();
            let resolved = inputs.iter().map(|m| fm.resolved_input(m)).collect();
            let recruiter = Recruiter::new(config.recruitment_options()).map_err(|source| {
                SimError::Recruitment {
                    t_s: 0.0,
                    run: SolveFor::SetUp,
                    source,
                }
            })?;
            Ok(Run {
                model: fm,
                inputs: resolved,
                states,
                recruiter,
                strengths: Vec::new(),
                solution: RecruitmentSolution::default(),
                solved_for: Vec::new(),
                solved: false,
                arms_posed: false,
            })
        };
        let fatigued = build_run(config.fatigue.build())?;
        // No fatigue, with the configured model's c for the state of fatigue (E14).
        let control = build_run(Box::new(config.fatigue.control_model()))?;
        let regions = model.regions();
        let muscle_region: Vec<usize> = model
            .muscles
            .iter()
            .map(|m| regions.iter().position(|r| *r == m.region).unwrap_or(0))
            .collect();
        let moment_coordinate = MOMENT_COORDINATES
            .iter()
            .copied()
            .chain([config.protocol.coordinate.as_str()])
            .find_map(|name| {
                let c = model.coordinates.iter().position(|c| c.name == name)?;
                balanced_rows.contains(&c).then_some(c)
            });
        let history = History {
            muscle_names: model.muscles.iter().map(|m| m.name.clone()).collect(),
            muscle_regions: model.muscles.iter().map(|m| m.region.clone()).collect(),
            f_max_n: inputs.iter().map(|m| m.f_max_n).collect(),
            coordinate_names: model.coordinates.iter().map(|c| c.name.clone()).collect(),
            moment_coordinate: moment_coordinate.map(|c| model.coordinates[c].name.clone()),
            regions,
            record_every: 1,
            ..History::default()
        };
        let mut history = history;
        history.set_budget_bytes(super::history::DEFAULT_HISTORY_BUDGET_BYTES);
        let steps = (p.duration_s / config.dt_s).round().max(1.0);
        if steps > MAX_STEPS as f64 {
            return Err(SimError::TooManySteps {
                duration_s: p.duration_s,
                dt_s: config.dt_s,
                steps,
                max: MAX_STEPS,
            });
        }
        let n_steps = steps as usize;
        // Steps 0 to n_steps.
        history.expect_steps(n_steps + 1);
        let notes = model.extent_notes(&p.coordinate_extents());
        let row_names = RowNames::new(&model, &balanced_rows);
        let moment_arms = MomentArmCache::new(&model);
        Ok(Simulation {
            config,
            model,
            inputs,
            driven_coordinate,
            load_nodes,
            row_names,
            balanced_rows,
            max_torque_table: Vec::new(),
            fatigued,
            control,
            step_index: 0,
            n_steps,
            history,
            last_equilibrium: None,
            last_boundary: None,
            moment_arms,
            muscle_region,
            moment_coordinate,
            notes,
        })
    }

    fn build_max_torque_table(&self) -> Result<Vec<(f64, f64)>, SimError> {
        if let MaxTorque::Given { torque_n_m } = self.config.max_torque {
            if !(torque_n_m.is_finite() && torque_n_m > 0.0) {
                return Err(SimError::MaxTorqueNotPositive { torque_n_m });
            }
            return Ok(vec![(0.0, torque_n_m)]);
        }
        // Measured trials give the force itself; no percentage to convert.
        let Some(angles_deg) = table_angles_deg(&self.config.protocol.kind) else {
            return Ok(vec![]);
        };
        let f_max: Vec<f64> = self.inputs.iter().map(|m| m.f_max_n).collect();
        let mut table = Vec::with_capacity(angles_deg.len());
        for deg in angles_deg {
            let (q, pose) = self.pose_at(deg.to_radians())?;
            let geometry = self.geometry(&pose)?;
            let t =
                max_external_torque_n_m(&self.model, &q, &geometry, &f_max, &self.balanced_rows)?;
            table.push((deg.to_radians(), t));
        }
        Ok(table)
    }

    /// The coordinates and pose with the driven coordinate at `angle_rad`,
    /// the others at their defaults or the protocol's fixed values, and the
    /// couplings applied.
    fn pose_at(&self, angle_rad: f64) -> Result<(Vec<f64>, Pose), SimError> {
        let mut q = self.base_coordinates();
        q[self.driven_coordinate] = angle_rad;
        self.model.apply_couplings(&mut q, None, None);
        let pose = Pose::new(&self.model, &q)?;
        Ok((q, pose))
    }

    /// Coordinates at their defaults with the protocol's fixed values.
    fn base_coordinates(&self) -> Vec<f64> {
        let mut q = self.model.default_coordinates();
        for (name, deg) in &self.config.protocol.fixed_deg {
            if let Some(i) = self.model.coordinate_index(name) {
                q[i] = deg.to_radians();
            }
        }
        q
    }

    fn geometry(&self, pose: &Pose) -> Result<LoadGeometry, SimError> {
        LoadGeometry::new(
            &self.model,
            pose,
            self.driven_coordinate,
            &self.load_nodes,
            self.config.protocol.resist,
        )
    }

    /// Maximum force at the load node at a driven angle (N): the maximum
    /// external torque over the node's lever arm about the driven
    /// coordinate; what a dynamometer at that node reads as the MVC.
    pub fn max_force_at(&self, angle_rad: f64) -> Result<f64, SimError> {
        let (_, pose) = self.pose_at(angle_rad)?;
        let lever_m = self.geometry(&pose)?.lever_m.abs();
        if !(lever_m.is_finite() && lever_m > 0.0) {
            return Err(SimError::NoLeverArm);
        }
        Ok(self.max_torque_at(angle_rad) / lever_m)
    }

    /// Maximum external torque at a driven angle (linear in the table).
    pub fn max_torque_at(&self, angle_rad: f64) -> f64 {
        let t = &self.max_torque_table;
        match t.len() {
            0 => 0.0,
            1 => t[0].1,
            _ => {
                let k = t
                    .partition_point(|(a, _)| *a < angle_rad)
                    .clamp(1, t.len() - 1);
                let ((a0, t0), (a1, t1)) = (t[k - 1], t[k]);
                let w = ((angle_rad - a0) / (a1 - a0)).clamp(0.0, 1.0);
                t0 + (t1 - t0) * w
            }
        }
    }

    /// Indices of the nodes the protocol loads (one, or several sharing
    /// the force equally).
    pub fn load_nodes(&self) -> &[usize] {
        &self.load_nodes
    }
    pub fn config(&self) -> &SimConfig {
        &self.config
    }
    /// The model scaled to the subject.
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// Notes on the set-up that are not errors (angles beyond a
    /// coordinate's range, used as given): shown by the command line and
    /// the workbench.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    pub fn history(&self) -> &History {
        &self.history
    }
    pub fn dt_s(&self) -> f64 {
        self.config.dt_s
    }
    /// Time of the next step.
    pub fn time_s(&self) -> f64 {
        self.step_index as f64 * self.config.dt_s
    }
    /// Whether the protocol's duration has been recorded.
    pub fn is_finished(&self) -> bool {
        self.step_index > self.n_steps
    }
    /// Number of records a full run holds (t = 0 .. duration).
    pub fn total_steps(&self) -> usize {
        self.n_steps + 1
    }
    pub fn fatigue_states(&self) -> &[MuscleFatigueState] {
        &self.fatigued.states
    }

    /// Pose, motion and external load of the protocol's `sample`.
    fn boundary_conditions(&self, sample: &ProtocolSample) -> Result<Boundary, SimError> {
        let mut q = self.base_coordinates();
        let nc = q.len();
        let (mut qd, mut qdd) = (vec![0.0; nc], vec![0.0; nc]);
        for d in &sample.driven {
            let Some(i) = self.model.coordinate_index(&d.name) else {
                continue;
            };
            q[i] = d.q_rad;
            qd[i] = d.qd_rad_s;
            qdd[i] = d.qdd_rad_s2;
        }
        self.model
            .apply_couplings(&mut q, Some(&mut qd), Some(&mut qdd));
        let pose = Pose::new(&self.model, &q)?;
        let geometry = self.geometry(&pose)?;
        let angle = q[self.driven_coordinate];
        let max_t = self.max_torque_at(angle);
        let lever = geometry.lever_m.abs();
        let (force, percent) = match sample.load {
            LoadDemand::PercentOfMax(p) => (max_t * p / 100.0 / lever, p),
            LoadDemand::Torque(t) => (t / lever, if max_t > 0.0 { 100.0 * t / max_t } else { 0.0 }),
            LoadDemand::Force(f) => (
                f,
                if max_t > 0.0 {
                    100.0 * f * lever / max_t
                } else {
                    0.0
                },
            ),
        };
        let loads = geometry.load_for_force(force);
        let torque = geometry.lever_m * force.abs();
        Ok(Boundary {
            state: MotionState { q, qd, qdd },
            loads,
            torque_n_m: torque,
            load_percent: percent,
        })
    }

    /// Advance one step: record time t, then move both runs' fatigue to t + dt.
    /// A failing step leaves the simulation as it was.
    pub fn step(&mut self) -> Result<&StepRecord, SimError> {
        let t_s = self.time_s();
        // The same prescription (a hold) is the same pose and load: the
        // model's kinematics are not computed again.
        let sample = self.config.protocol.sample(t_s);
        let same_sample = self
            .last_boundary
            .as_ref()
            .is_some_and(|(driven, load, _)| *driven == sample.driven && *load == sample.load);
        if !same_sample {
            let boundary = self.boundary_conditions(&sample)?;
            self.last_boundary = Some((sample.driven, sample.load, boundary));
        }
        let Some((_, _, boundary)) = &self.last_boundary else {
            return Err(SimError::NoEquilibrium);
        };
        let (state, loads) = (&boundary.state, &boundary.loads);
        let (torque, percent) = (boundary.torque_n_m, boundary.load_percent);
        let reuse = self
            .last_equilibrium
            .as_ref()
            .is_some_and(|(s, l, _)| s == state && l == loads);
        if !reuse {
            let eq = equilibrium_kept(
                &self.model,
                state,
                loads,
                &self.balanced_rows,
                &self.row_names,
                &mut self.moment_arms,
            )?;
            self.last_equilibrium = Some((state.clone(), loads.clone(), eq));
            for run in [&mut self.fatigued, &mut self.control] {
                run.solved = false;
                run.arms_posed = false;
            }
        }
        let eq = match &self.last_equilibrium {
            Some((_, _, eq)) => eq,
            None => return Err(SimError::NoEquilibrium),
        };
        let n_regions = self.history.regions.len();
        let muscle_region = &self.muscle_region;
        let moment_row = self
            .moment_coordinate
            .and_then(|c| eq.coordinates.iter().position(|&r| r == c));
        let dt = self.config.dt_s;
        // The recruitment applies them only when `min_activation` is on;
        // the floor force follows the current strength F_cem.
        let floors = self.model.min_activations();
        let solve = |run: &mut Run, kind: RunKind| -> Result<RunRecord, SimError> {
            run.strengths.clear();
            run.strengths.extend(run.states.iter().map(|s| s.f_cem_n));
            // The same equilibrium and the same strengths: the same problem,
            // so the same solution (no solver runs; the record keeps the
            // solve's iterations, as a history recorded before this reuse
            // does).
            if !(run.solved && run.solved_for == run.strengths) {
                run.solved = false;
                let problem = eq.problem(&run.strengths, &floors);
                let solved = if run.arms_posed {
                    run.recruiter
                        .solve_into_same_moment_arms(&problem, &mut run.solution)
                } else {
                    run.recruiter.solve_into(&problem, &mut run.solution)
                };
                run.arms_posed = solved.is_ok();
                solved.map_err(|source| SimError::Recruitment {
                    t_s,
                    run: SolveFor::Run(kind),
                    source,
                })?;
                run.solved_for.clone_from(&run.strengths);
                run.solved = true;
            }
            let sol = &run.solution;
            let mut region_force_n = vec![0.0; n_regions];
            for (f, &k) in sol.forces_n.iter().zip(muscle_region) {
                region_force_n[k] += f;
            }
            let mut region_moment_n_m = Vec::new();
            if let Some(row) = moment_row {
                let n_m = sol.forces_n.len();
                let arms = &eq.moment_arms_m[row * n_m..(row + 1) * n_m];
                region_moment_n_m.resize(n_regions, 0.0);
                for ((f, r), &k) in sol.forces_n.iter().zip(arms).zip(muscle_region) {
                    region_moment_n_m[k] += r * f;
                }
            }
            Ok(RunRecord {
                force_n: sol.forces_n.clone(),
                activity: sol.activities.clone(),
                f_cem_n: run.strengths.clone(),
                state_of_fatigue_percent: run
                    .states
                    .iter()
                    .map(|s| s.state_of_fatigue_percent)
                    .collect(),
                region_force_n,
                region_moment_n_m,
                residual_rel: sol.residual_rel,
                iterations: sol.iterations,
                fallback: sol.fallback,
            })
        };
        let fat_rec = solve(&mut self.fatigued, RunKind::Fatigued)?;
        let ctl_rec = solve(&mut self.control, RunKind::Control)?;
        for run in [&mut self.fatigued, &mut self.control] {
            for ((input, st), &f) in run
                .inputs
                .iter()
                .zip(run.states.iter_mut())
                .zip(run.solution.forces_n.iter())
            {
                run.model.step(input, st, f, dt);
                crate::fatigue::keep_minimum_strength(input, st);
            }
        }
        let force = loads
            .iter()
            .fold(glam::DVec3::ZERO, |sum, l| sum + l.force_n)
            .to_array();
        self.history.push(StepRecord {
            t_s,
            q_rad: state.q.clone(),
            external_force_n: force,
            external_torque_n_m: torque,
            load_percent: percent,
            fatigued: fat_rec,
            control: ctl_rec,
        });
        self.step_index += 1;
        // `records` was just pushed, so `last` exists.
        self.history.records.last().ok_or(SimError::NoStepRecorded)
    }

    /// Up to `n` steps, stopping at the end of the protocol; returns how many ran.
    pub fn step_n(&mut self, n: usize) -> Result<usize, SimError> {
        let mut done = 0;
        while done < n && !self.is_finished() {
            self.step()?;
            done += 1;
        }
        Ok(done)
    }

    /// Step to the end of the protocol.
    pub fn run_to_end(&mut self) -> Result<usize, SimError> {
        self.step_n(usize::MAX)
    }

    /// Bounds the memory the history's records take (bytes, 0: unbounded;
    /// default [`DEFAULT_HISTORY_BUDGET_BYTES`](super::history::DEFAULT_HISTORY_BUDGET_BYTES)):
    /// a longer run keeps every second, fourth, ... step (see
    /// [`History::set_budget_bytes`]). Takes effect from the next step.
    pub fn set_history_budget_bytes(&mut self, bytes: usize) {
        self.history.set_budget_bytes(bytes);
    }

    /// Back to t = 0 with fresh muscles and an empty history.
    pub fn reset(&mut self) {
        for run in [&mut self.fatigued, &mut self.control] {
            run.states = self
                .inputs
                .iter()
                .map(|m| run.model.initial_state(m))
                .collect();
            run.solved = false;
            run.arms_posed = false;
            run.recruiter.forget_previous_solves();
        }
        self.history.clear_records();
        self.step_index = 0;
    }
}
