//! Layer `cohort`: a study's population simulated subject by subject.
//!
//! A [`CohortPlan`] names the subjects (a table, or draws from published
//! means +- SD) and the trials; [`Cohort::load`] reads it and lists the
//! runs (subject x trial x load, each a fatigued and a control run);
//! [`Cohort::run`] runs those of a [`Shard`] in parallel on a rayon pool,
//! writing each finished run atomically into the results folder, so an
//! interrupted cohort resumes where it stopped; [`store::gather`] and
//! [`store::write_tables`] join shards into the Parquet tables; [`report`]
//! summarises them against the published figures.

mod error;
pub mod plan;
pub mod report;
mod runs;
pub mod store;
pub mod subjects;

pub use error::CohortError;
pub use plan::{CohortPlan, Outputs, SubjectSource, TrialSpec};
pub use runs::{
    all_runs, run_config, run_one, MuscleRow, RegionRow, RunCache, RunMeasures, RunResult, RunSpec,
    Shard,
};
pub use store::Manifest;
pub use subjects::CohortSubject;

use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// The shipped elbow plan (`assets/cohorts/elbow.toml`), built in so that
/// `validate` runs it wherever the program is installed.
pub const ELBOW_PLAN: &str = include_str!("../../assets/cohorts/elbow.toml");
/// The shipped trunk plan (`assets/cohorts/trunk.toml`).
pub const TRUNK_PLAN: &str = include_str!("../../assets/cohorts/trunk.toml");

/// A plan read, with its subjects and runs.
#[derive(Debug, Clone)]
pub struct Cohort {
    pub plan: CohortPlan,
    /// The plan's text as read (copied into results folders).
    pub plan_text: String,
    /// SHA-256 of the plan text and its subjects table.
    pub plan_sha256: String,
    pub subjects: Vec<CohortSubject>,
    pub runs: Vec<RunSpec>,
}

/// How [`Cohort::run`] runs.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub shard: Shard,
    /// Worker threads; `None` for one per core.
    pub threads: Option<usize>,
    /// Continue a folder that already holds finished runs.
    pub resume: bool,
}

/// What one finished (or failed) run reports to the caller's progress.
pub enum RunEvent<'a> {
    Done(&'a RunResult),
    Failed(&'a CohortError),
}

/// The outcome of [`Cohort::run`].
#[derive(Debug)]
pub struct RunSummaryReport {
    /// Runs of the shard.
    pub shard_runs: usize,
    /// Runs found finished in the folder before this call.
    pub resumed: usize,
    /// Runs finished by this call.
    pub finished: usize,
    /// Runs that failed, with why (the others were kept).
    pub failed: Vec<CohortError>,
    /// The tables written (when every run of the shard is done).
    pub tables: Vec<PathBuf>,
}

impl Cohort {
    /// Reads a plan, its subjects table or draws, and lists its runs.
    pub fn load(path: &Path) -> Result<Cohort, CohortError> {
        let plan_text = crate::input::read_text(path).map_err(|source| CohortError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(plan_text, path)
    }

    /// As [`Cohort::load`] from a plan's text (`path` names it in messages
    /// and anchors the paths it names).
    pub fn parse(plan_text: String, path: &Path) -> Result<Cohort, CohortError> {
        let plan = CohortPlan::parse(&plan_text, path)?;
        let (subjects, table_bytes) = match &plan.subjects {
            SubjectSource::Table(table) => {
                let bytes =
                    crate::input::read_bytes(table).map_err(|source| CohortError::Read {
                        path: table.clone(),
                        source,
                    })?;
                let text = String::from_utf8(bytes.clone()).map_err(|e| CohortError::Table {
                    path: table.clone(),
                    line: 0,
                    why: format!("is not UTF-8 text: {e}"),
                })?;
                (subjects::parse_table(&text, table)?, Some(bytes))
            }
            SubjectSource::Draw(spec) => (subjects::draw_subjects(spec, plan.seed), None),
        };
        let plan_sha256 = store::plan_sha256(&plan_text, table_bytes.as_deref());
        let runs = all_runs(&plan, subjects.len());
        Ok(Cohort {
            plan,
            plan_text,
            plan_sha256,
            subjects,
            runs,
        })
    }

    /// The manifest of a results folder holding `shard` of this cohort.
    pub fn manifest(&self, shard: Shard) -> Manifest {
        Manifest {
            format: store::FORMAT,
            cohort: self.plan.name.clone(),
            plan_sha256: self.plan_sha256.clone(),
            runs: self.runs.len(),
            shard: shard.to_string(),
        }
    }

    /// How long `run` simulates (s): its trial's duration, or the
    /// subject's endurance time; `NaN` where the subject lacks it (the run
    /// will report that) or a boundary file sets it.
    pub fn simulated_seconds(&self, run: &RunSpec) -> f64 {
        let subject = &self.subjects[run.subject];
        if subject.boundary.contains_key(&run.name) {
            return f64::NAN;
        }
        match &self.plan.trials[run.trial] {
            TrialSpec::Elbow {
                duration: plan::Duration::Seconds(s),
                ..
            } => *s,
            TrialSpec::Elbow { group, .. } => subject
                .endurance(*group, run.load_percent)
                .map_or(f64::NAN, |m| m * 60.0),
            TrialSpec::Trunk { duration_s, .. } => *duration_s,
            TrialSpec::Protocol { protocol, .. } => protocol.duration_s,
        }
    }

    /// The runs of `shard`.
    pub fn shard_runs(&self, shard: Shard) -> Vec<&RunSpec> {
        self.runs.iter().filter(|r| shard.holds(r.index)).collect()
    }

    /// Runs the shard's runs not yet in `dir`, in parallel, writing each
    /// as it finishes; when all are done, writes `dir/cohort.parquet` and
    /// its side tables. A failed run is reported and the others go on.
    pub fn run(
        &self,
        dir: &Path,
        options: &RunOptions,
        on_event: &(dyn Fn(RunEvent<'_>) + Sync),
    ) -> Result<RunSummaryReport, CohortError> {
        let manifest = self.manifest(options.shard);
        let done = store::open_dir(dir, &manifest, &self.plan_text, options.resume)?;
        let shard_runs = self.shard_runs(options.shard);
        if let Some(extra) = done
            .keys()
            .find(|i| !options.shard.holds(**i) || **i >= self.runs.len())
        {
            return Err(CohortError::Results {
                path: dir.to_path_buf(),
                why: format!(
                    "holds run {extra}, which is not part of shard {}",
                    options.shard
                ),
            });
        }
        let pending: Vec<&RunSpec> = shard_runs
            .iter()
            .copied()
            .filter(|r| !done.contains_key(&r.index))
            .collect();
        let mut builder = rayon::ThreadPoolBuilder::new();
        if let Some(n) = options.threads {
            builder = builder.num_threads(n.max(1));
        }
        let pool = builder
            .build()
            .map_err(|e| CohortError::Report(format!("cannot start worker threads: {e}")))?;
        let cache = RunCache::default();
        let histories = self.plan.outputs == Outputs::Histories;
        let outcomes: Vec<Result<(), CohortError>> = pool.install(|| {
            pending
                .par_iter()
                .map(|run| {
                    let outcome = self.run_and_write(dir, run, &cache, histories);
                    match &outcome {
                        Ok(result) => on_event(RunEvent::Done(result)),
                        Err(e) => on_event(RunEvent::Failed(e)),
                    }
                    outcome.map(|_| ())
                })
                .collect()
        });
        let finished = outcomes.iter().filter(|o| o.is_ok()).count();
        let failed: Vec<CohortError> = outcomes.into_iter().filter_map(Result::err).collect();
        let mut tables = Vec::new();
        if failed.is_empty() {
            let results = store::finished_runs(dir)?
                .values()
                .map(|p| store::read_run(p))
                .collect::<Result<Vec<_>, _>>()?;
            // The shard's own manifest counts the whole cohort's runs; its
            // tables hold the shard's (all of them when unsharded).
            let mut table_manifest = manifest.clone();
            table_manifest.runs = results.len();
            tables = store::write_tables(
                &dir.join("cohort.parquet"),
                &table_manifest,
                &self.plan_text,
                &results,
            )?;
        }
        Ok(RunSummaryReport {
            shard_runs: shard_runs.len(),
            resumed: done.len(),
            finished,
            failed,
            tables,
        })
    }

    fn run_and_write(
        &self,
        dir: &Path,
        run: &RunSpec,
        cache: &RunCache,
        histories: bool,
    ) -> Result<RunResult, CohortError> {
        let subject = &self.subjects[run.subject];
        let (result, sim) = run_one(&self.plan, run, subject, cache)?;
        if histories {
            let folder = dir.join("histories");
            std::fs::create_dir_all(&folder).map_err(|source| CohortError::Write {
                path: folder.clone(),
                source,
            })?;
            let path = folder.join(format!("run-{:06}.parquet", run.index));
            let export = crate::sim::ExportPlan::new(&path, crate::sim::Layout::Long)
                .map_err(|e| CohortError::Report(e.to_string()))?;
            export.write(&sim).map_err(|e| CohortError::Write {
                path: path.clone(),
                source: std::io::Error::other(crate::error_chain(&e)),
            })?;
        }
        // The summary last: a run counts as done only once its history
        // (when asked for) is on disk.
        store::write_run(dir, &result)?;
        Ok(result)
    }
}

/// Joins shard folders into `out` (and its side tables); the bytes equal
/// those an unsharded run of the same plan writes.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Vec<PathBuf>, CohortError> {
    let (mut manifest, plan_text, results) = store::gather(dirs)?;
    manifest.shard = Shard::ALL.to_string();
    store::write_tables(out, &manifest, &plan_text, &results)
}
