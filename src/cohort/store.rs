//! A cohort's results folder, and the Parquet tables made from it.
//!
//! ```text
//! DIR/manifest.json          the plan's name and SHA-256, the run count, the shard
//! DIR/plan.toml              the plan as read
//! DIR/runs/run-NNNNNN.json   one finished run (RunResult), written atomically
//! DIR/histories/run-NNNNNN.parquet (+ .regions, .steps)   with outputs = "histories"
//! DIR/cohort.parquet         one row per run              } written when every
//! DIR/cohort.muscles.parquet one row per run x muscle     } run of the shard
//! DIR/cohort.regions.parquet one row per run x region     } is done
//! ```
//!
//! A run's file appears whole or not at all, so an interrupted cohort
//! resumes from the files it finds. The tables are made from the run files
//! in run order with fixed writer settings, so the tables of a merge of
//! shards are the same bytes as those of one unsharded run.

use super::error::CohortError;
use super::runs::{MuscleRow, RegionRow, RunResult};
use crate::sim::export::parquet_file::write_parquet;
use crate::sim::export::tables::{Cell, Kind, Table};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Version of the folder's layout and the run files' fields.
pub const FORMAT: u32 = 1;

/// `DIR/manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub format: u32,
    pub cohort: String,
    /// SHA-256 of the plan's text and of its subjects table.
    pub plan_sha256: String,
    /// Runs of the whole cohort.
    pub runs: usize,
    /// The shard this folder holds, `K/N`.
    pub shard: String,
}

/// SHA-256 (hex) of the plan text and the subjects table's bytes.
pub fn plan_sha256(plan_text: &str, table: Option<&[u8]>) -> String {
    let mut h = Sha256::new();
    h.update(plan_text.as_bytes());
    if let Some(t) = table {
        h.update([0u8]);
        h.update(t);
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

fn results_err(path: &Path, why: impl Into<String>) -> CohortError {
    CohortError::Results {
        path: path.to_path_buf(),
        why: why.into(),
    }
}

fn write_err(path: &Path, source: std::io::Error) -> CohortError {
    CohortError::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// The file of run `index`.
pub fn run_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("runs").join(format!("run-{index:06}.json"))
}

/// The run index of a run file's name, `None` for other files (such as a
/// temporary file left by a killed process).
fn run_index_of(name: &str) -> Option<usize> {
    name.strip_prefix("run-")?
        .strip_suffix(".json")?
        .parse()
        .ok()
}

fn read_manifest(dir: &Path) -> Result<Option<Manifest>, CohortError> {
    let path = dir.join("manifest.json");
    if !path.exists() {
        return Ok(None);
    }
    let text = crate::input::read_text(&path).map_err(|source| CohortError::Read {
        path: path.clone(),
        source,
    })?;
    let m: Manifest = serde_json::from_str(&text)
        .map_err(|e| results_err(&path, format!("not a cohort manifest: {e}")))?;
    if m.format != FORMAT {
        return Err(results_err(
            &path,
            format!(
                "written in layout {} (this program reads {FORMAT})",
                m.format
            ),
        ));
    }
    Ok(Some(m))
}

/// Opens `dir` for `manifest`'s runs: a new folder is set up; an existing
/// one must hold the same plan and shard, and, unless `resume`, no runs.
/// Returns the runs already done there.
pub fn open_dir(
    dir: &Path,
    manifest: &Manifest,
    plan_text: &str,
    resume: bool,
) -> Result<BTreeMap<usize, PathBuf>, CohortError> {
    if let Some(old) = read_manifest(dir)? {
        if old.plan_sha256 != manifest.plan_sha256 {
            return Err(results_err(dir, format!("holds results of another plan ({}, SHA-256 {}), not of {} ({}); choose another --out", old.cohort, old.plan_sha256, manifest.cohort, manifest.plan_sha256)));
        }
        if old.shard != manifest.shard {
            return Err(results_err(
                dir,
                format!(
                    "holds shard {} of the cohort, not {}; choose another --out",
                    old.shard, manifest.shard
                ),
            ));
        }
    }
    let runs_dir = dir.join("runs");
    std::fs::create_dir_all(&runs_dir).map_err(|e| write_err(&runs_dir, e))?;
    let done = finished_runs(dir)?;
    if !done.is_empty() && !resume {
        return Err(results_err(
            dir,
            format!(
                "already holds {} finished runs of this cohort: add --resume to continue it, or choose another --out",
                done.len()
            ),
        ));
    }
    // Written once, when the folder is new (the manifest last: it marks
    // the folder as this cohort's). A resumed folder has both with the same
    // contents (the same plan, by its hash), read as inputs, which are
    // never rewritten.
    let manifest_path = dir.join("manifest.json");
    if !manifest_path.exists() {
        let plan_path = dir.join("plan.toml");
        crate::atomic::write_bytes_atomically(&plan_path, plan_text.as_bytes())
            .map_err(|e| write_err(&plan_path, e))?;
        let json = serde_json::to_string_pretty(manifest)
            .map_err(|e| results_err(&manifest_path, e.to_string()))?;
        crate::atomic::write_bytes_atomically(&manifest_path, json.as_bytes())
            .map_err(|e| write_err(&manifest_path, e))?;
    }
    Ok(done)
}

/// The run files in `dir/runs`, by run index.
pub fn finished_runs(dir: &Path) -> Result<BTreeMap<usize, PathBuf>, CohortError> {
    let runs_dir = dir.join("runs");
    let mut out = BTreeMap::new();
    let entries = match std::fs::read_dir(&runs_dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(out),
        Err(source) => {
            return Err(CohortError::Read {
                path: runs_dir,
                source,
            })
        }
    };
    for entry in entries {
        let entry = entry.map_err(|source| CohortError::Read {
            path: runs_dir.clone(),
            source,
        })?;
        if let Some(i) = entry.file_name().to_str().and_then(run_index_of) {
            out.insert(i, entry.path());
        }
    }
    Ok(out)
}

/// Writes one finished run's file atomically.
pub fn write_run(dir: &Path, result: &RunResult) -> Result<PathBuf, CohortError> {
    let path = run_path(dir, result.run);
    let json =
        serde_json::to_string_pretty(result).map_err(|e| results_err(&path, e.to_string()))?;
    crate::atomic::write_bytes_atomically(&path, json.as_bytes())
        .map_err(|e| write_err(&path, e))?;
    Ok(path)
}

/// Reads one run file.
pub fn read_run(path: &Path) -> Result<RunResult, CohortError> {
    let text = crate::input::read_text(path).map_err(|source| CohortError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| {
        results_err(
            path,
            format!(
                "not a run of this program's layout {FORMAT}: line {}: {e}",
                e.line()
            ),
        )
    })
}

/// The shards in `dirs` joined: every folder of the same plan, every run of
/// the cohort present (a run found in two folders must be the same there).
pub fn gather(dirs: &[PathBuf]) -> Result<(Manifest, String, Vec<RunResult>), CohortError> {
    let mut first: Option<(Manifest, String, PathBuf)> = None;
    let mut runs: BTreeMap<usize, (RunResult, PathBuf)> = BTreeMap::new();
    for dir in dirs {
        let manifest = read_manifest(dir)?
            .ok_or_else(|| results_err(dir, "has no manifest.json: not a cohort results folder"))?;
        let plan_path = dir.join("plan.toml");
        let plan_text =
            crate::input::read_text(&plan_path).map_err(|source| CohortError::Read {
                path: plan_path,
                source,
            })?;
        if let Some((m, _, d)) = &first {
            if m.plan_sha256 != manifest.plan_sha256 {
                return Err(results_err(
                    dir,
                    format!(
                        "holds another plan ({}, SHA-256 {}) than {} ({}, {})",
                        manifest.cohort,
                        manifest.plan_sha256,
                        d.display(),
                        m.cohort,
                        m.plan_sha256
                    ),
                ));
            }
        } else {
            first = Some((manifest.clone(), plan_text, dir.clone()));
        }
        for (index, path) in finished_runs(dir)? {
            let run = read_run(&path)?;
            if run.run != index {
                return Err(results_err(
                    &path,
                    format!("holds run {} under the name of run {index}", run.run),
                ));
            }
            if let Some((other, other_path)) = runs.get(&index) {
                if *other != run {
                    return Err(results_err(
                        &path,
                        format!("differs from the same run in {}", other_path.display()),
                    ));
                }
                continue;
            }
            runs.insert(index, (run, path));
        }
    }
    let (manifest, plan_text, _) =
        first.ok_or_else(|| CohortError::Report("no results folders given".into()))?;
    let missing: Vec<usize> = (0..manifest.runs)
        .filter(|i| !runs.contains_key(i))
        .collect();
    if !missing.is_empty() {
        let list: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return Err(CohortError::Report(format!(
            "{} of the cohort's {} runs are in none of the folders (runs {}{}): run the missing shards, or resume them",
            missing.len(),
            manifest.runs,
            list.join(", "),
            if missing.len() > 10 { ", ..." } else { "" }
        )));
    }
    if let Some((&extra, (_, path))) = runs.iter().find(|(i, _)| **i >= manifest.runs) {
        return Err(results_err(
            path,
            format!("run {extra} is beyond the cohort's {} runs", manifest.runs),
        ));
    }
    Ok((
        manifest,
        plan_text,
        runs.into_values().map(|(r, _)| r).collect(),
    ))
}

/// `FILE.parquet` -> `FILE.<table>.parquet`.
pub fn side_path(path: &Path, table: &str) -> PathBuf {
    crate::sim::export::table_path(path, table, "parquet")
}

type Getter<T> = for<'a> fn(&'a RunResult, &'a T) -> Cell<'a>;

fn opt(v: Option<f64>) -> f64 {
    v.unwrap_or(f64::NAN)
}

/// Columns every table starts with: which run.
fn run_columns<T>() -> Vec<(&'static str, Kind, Getter<T>)> {
    vec![
        ("run", Kind::I64, |r, _| Cell::I(r.run as i64)),
        ("subject", Kind::Str, |r, _| Cell::S(&r.subject)),
        ("trial", Kind::Str, |r, _| Cell::S(&r.trial)),
        ("family", Kind::Str, |r, _| Cell::S(&r.family)),
        ("load_percent", Kind::F64, |r, _| {
            Cell::F(opt(r.load_percent))
        }),
        ("duration_s", Kind::F64, |r, _| Cell::F(r.duration_s)),
    ]
}

fn table<'a, T>(
    name: &'static str,
    columns: Vec<(&'static str, Kind, Getter<T>)>,
    rows: Vec<(&'a RunResult, &'a T)>,
) -> Table<'a> {
    let kinds = columns
        .iter()
        .map(|(n, k, _)| (n.to_string(), *k))
        .collect();
    let getters: Vec<Getter<T>> = columns.iter().map(|c| c.2).collect();
    Table::new(name, kinds, rows.len(), move |i, out| {
        let (r, t) = rows[i];
        out.extend(getters.iter().map(|g| g(r, t)));
    })
}

const UNIT: () = ();

fn runs_table(results: &[RunResult]) -> Table<'_> {
    let mut columns = run_columns::<()>();
    columns.extend::<Vec<(&'static str, Kind, Getter<()>)>>(vec![
        ("model", Kind::Str, |r, _| Cell::S(&r.model)),
        ("contraction", Kind::Str, |r, _| Cell::S(&r.contraction)),
        ("group", Kind::Str, |r, _| Cell::S(&r.group)),
        ("sex", Kind::Str, |r, _| Cell::S(&r.sex)),
        ("height_m", Kind::F64, |r, _| Cell::F(r.height_m)),
        ("mass_kg", Kind::F64, |r, _| Cell::F(r.mass_kg)),
        ("strength_factor", Kind::F64, |r, _| {
            Cell::F(r.strength_factor)
        }),
        ("mvc_force_n", Kind::F64, |r, _| Cell::F(opt(r.mvc_force_n))),
        ("steps", Kind::I64, |r, _| Cell::I(r.steps as i64)),
        ("activity_change", Kind::F64, |r, _| {
            Cell::F(r.measures.activity_change)
        }),
        ("capacity_loss", Kind::F64, |r, _| {
            Cell::F(r.measures.capacity_loss)
        }),
        ("state_of_fatigue_percent", Kind::F64, |r, _| {
            Cell::F(r.measures.state_of_fatigue_percent)
        }),
        ("muscle_activity_change", Kind::F64, |r, _| {
            Cell::F(opt(r.measures.muscle_activity_change))
        }),
        ("muscle_capacity_loss", Kind::F64, |r, _| {
            Cell::F(opt(r.measures.muscle_capacity_loss))
        }),
    ]);
    table(
        "runs",
        columns,
        results.iter().map(|r| (r, &UNIT)).collect(),
    )
}

fn muscles_table(results: &[RunResult]) -> Table<'_> {
    let mut columns = run_columns::<MuscleRow>();
    columns.extend::<Vec<(&'static str, Kind, Getter<MuscleRow>)>>(vec![
        ("muscle", Kind::Str, |_, m| Cell::S(&m.muscle)),
        ("region", Kind::Str, |_, m| Cell::S(&m.region)),
        ("f_max_n", Kind::F64, |_, m| Cell::F(m.f_max_n)),
        ("start_activity", Kind::F64, |_, m| {
            Cell::F(m.start_activity)
        }),
        ("end_activity", Kind::F64, |_, m| Cell::F(m.end_activity)),
        ("start_strength_fraction", Kind::F64, |_, m| {
            Cell::F(m.start_strength_fraction)
        }),
        ("end_strength_fraction", Kind::F64, |_, m| {
            Cell::F(m.end_strength_fraction)
        }),
        ("strength_loss", Kind::F64, |_, m| Cell::F(m.strength_loss)),
        ("end_state_of_fatigue_percent", Kind::F64, |_, m| {
            Cell::F(m.end_state_of_fatigue_percent)
        }),
        ("control_end_activity", Kind::F64, |_, m| {
            Cell::F(m.control_end_activity)
        }),
        ("control_peak_activity", Kind::F64, |_, m| {
            Cell::F(m.control_peak_activity)
        }),
    ]);
    let rows = results
        .iter()
        .flat_map(|r| r.muscles.iter().map(move |m| (r, m)))
        .collect();
    table("muscles", columns, rows)
}

fn regions_table(results: &[RunResult]) -> Table<'_> {
    let mut columns = run_columns::<RegionRow>();
    columns.extend::<Vec<(&'static str, Kind, Getter<RegionRow>)>>(vec![
        ("region", Kind::Str, |_, g| Cell::S(&g.region)),
        ("kind", Kind::Str, |_, g| Cell::S(&g.kind)),
        ("first_fatigued", Kind::F64, |_, g| {
            Cell::F(g.first_fatigued)
        }),
        ("first_control", Kind::F64, |_, g| Cell::F(g.first_control)),
        ("first_normalised", Kind::F64, |_, g| {
            Cell::F(g.first_normalised)
        }),
        ("last_fatigued", Kind::F64, |_, g| Cell::F(g.last_fatigued)),
        ("last_control", Kind::F64, |_, g| Cell::F(g.last_control)),
        ("last_normalised", Kind::F64, |_, g| {
            Cell::F(g.last_normalised)
        }),
    ]);
    let rows = results
        .iter()
        .flat_map(|r| r.regions.iter().map(move |g| (r, g)))
        .collect();
    table("regions", columns, rows)
}

/// Writes the three tables of `results` (in run order) as `path` (runs),
/// `path.muscles.parquet` and `path.regions.parquet`, all or none.
pub fn write_tables(
    path: &Path,
    manifest: &Manifest,
    plan_text: &str,
    results: &[RunResult],
) -> Result<Vec<PathBuf>, CohortError> {
    let meta = vec![
        ("cohort.name".to_string(), manifest.cohort.clone()),
        (
            "cohort.plan_sha256".to_string(),
            manifest.plan_sha256.clone(),
        ),
        ("cohort.runs".to_string(), manifest.runs.to_string()),
    ];
    let json = serde_json::json!({
        "cohort": manifest.cohort,
        "plan_sha256": manifest.plan_sha256,
        "runs": manifest.runs,
        "format": FORMAT,
        "plan_toml": plan_text,
    })
    .to_string();
    let tables = [
        (path.to_path_buf(), runs_table(results)),
        (side_path(path, "muscles"), muscles_table(results)),
        (side_path(path, "regions"), regions_table(results)),
    ];
    let paths: Vec<PathBuf> = tables.iter().map(|(p, _)| p.clone()).collect();
    let files: Vec<crate::atomic::GroupFile<'_>> = tables
        .iter()
        .map(|(p, t)| {
            let (meta, json) = (&meta, &json);
            let write: crate::atomic::GroupWrite<'_> =
                Box::new(move |w: &mut (dyn std::io::Write + Send)| {
                    write_parquet(w, t, meta, json)
                });
            (p.clone(), write)
        })
        .collect();
    crate::atomic::write_group_atomically(files).map_err(|e| write_err(path, e))?;
    Ok(paths)
}
