//! `cohort report`: per trial family and load, mean +- SD across subjects
//! of the run-level figures beside the published ones, a one-way ANOVA
//! across loads and Tukey's HSD (from the EMG layer's statistics), read
//! back from the cohort's Parquet tables.

use super::error::CohortError;
use super::store::side_path;
use crate::emg::stats::{one_way_anova, summaries, tukey_hsd, Anova, Group, Summary, TukeyHsd};
use crate::sim::validation::ElbowGroup;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use std::collections::BTreeMap;
use std::path::Path;

/// Significance level of the ANOVA and Tukey's test (the study's 0.05).
pub const ALPHA: f64 = 0.05;

/// One run as the report reads it from `cohort.parquet` (and the upper
/// back's shift from `cohort.regions.parquet`).
#[derive(Debug, Clone, PartialEq)]
pub struct ReportRun {
    pub run: i64,
    pub subject: String,
    pub trial: String,
    pub family: String,
    pub contraction: String,
    pub group: String,
    pub load_percent: f64,
    pub duration_s: f64,
    pub strength_factor: f64,
    pub activity_change: f64,
    pub capacity_loss: f64,
    pub state_of_fatigue_percent: f64,
    pub muscle_activity_change: f64,
    pub muscle_capacity_loss: f64,
    /// The upper back's summed force normalised to the control run: last
    /// window over first window (the trunk study's figure 3.22 rises).
    pub upper_back_shift: f64,
}

fn parquet_err(path: &Path, e: impl std::fmt::Display) -> CohortError {
    CohortError::Results {
        path: path.to_path_buf(),
        why: format!("cannot read as a cohort table: {e}"),
    }
}

/// The rows of a Parquet file as name -> field maps.
fn read_rows(path: &Path) -> Result<Vec<BTreeMap<String, Field>>, CohortError> {
    let read_err = |source| CohortError::Read {
        path: path.to_path_buf(),
        source,
    };
    crate::input::check_input(path).map_err(read_err)?;
    let file = std::fs::File::open(path).map_err(read_err)?;
    crate::input::remember_path(path);
    let reader = SerializedFileReader::new(file).map_err(|e| parquet_err(path, e))?;
    let rows = reader
        .get_row_iter(None)
        .map_err(|e| parquet_err(path, e))?;
    rows.map(|row| {
        let row = row.map_err(|e| parquet_err(path, e))?;
        Ok(row
            .get_column_iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect())
    })
    .collect()
}

fn get_f64(row: &BTreeMap<String, Field>, name: &str, path: &Path) -> Result<f64, CohortError> {
    match row.get(name) {
        Some(Field::Double(v)) => Ok(*v),
        Some(Field::Long(v)) => Ok(*v as f64),
        _ => Err(parquet_err(path, format!("no number column {name:?}"))),
    }
}

fn get_str(row: &BTreeMap<String, Field>, name: &str, path: &Path) -> Result<String, CohortError> {
    match row.get(name) {
        Some(Field::Str(v)) => Ok(v.clone()),
        _ => Err(parquet_err(path, format!("no text column {name:?}"))),
    }
}

/// Reads a cohort's runs table (`path`, as written by `cohort run` or
/// `cohort merge`) and its regions table beside it.
pub fn read_runs(path: &Path) -> Result<Vec<ReportRun>, CohortError> {
    let rows = read_rows(path)?;
    let mut shift: BTreeMap<i64, f64> = BTreeMap::new();
    let regions_path = side_path(path, "regions");
    for row in read_rows(&regions_path)? {
        if get_str(&row, "region", &regions_path)? == "upper_back"
            && get_str(&row, "kind", &regions_path)? == "region"
        {
            let run = get_f64(&row, "run", &regions_path)? as i64;
            let first = get_f64(&row, "first_normalised", &regions_path)?;
            let last = get_f64(&row, "last_normalised", &regions_path)?;
            shift.insert(run, last / first);
        }
    }
    rows.iter()
        .map(|row| {
            let run = get_f64(row, "run", path)? as i64;
            Ok(ReportRun {
                run,
                subject: get_str(row, "subject", path)?,
                trial: get_str(row, "trial", path)?,
                family: get_str(row, "family", path)?,
                contraction: get_str(row, "contraction", path)?,
                group: get_str(row, "group", path)?,
                load_percent: get_f64(row, "load_percent", path)?,
                duration_s: get_f64(row, "duration_s", path)?,
                strength_factor: get_f64(row, "strength_factor", path)?,
                activity_change: get_f64(row, "activity_change", path)?,
                capacity_loss: get_f64(row, "capacity_loss", path)?,
                state_of_fatigue_percent: get_f64(row, "state_of_fatigue_percent", path)?,
                muscle_activity_change: get_f64(row, "muscle_activity_change", path)?,
                muscle_capacity_loss: get_f64(row, "muscle_capacity_loss", path)?,
                upper_back_shift: shift.get(&run).copied().unwrap_or(f64::NAN),
            })
        })
        .collect()
}

/// A figure the report summarises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Activity rise of the measured muscle (elbow: biceps or triceps
    /// heads; trunk dynamic: erector spinae), %.
    MuscleActivity,
    /// Capacity loss of the measured muscle, %.
    MuscleCapacity,
    /// Capacity loss of the loaded region's muscles, %.
    RegionCapacity,
    /// End state of fatigue of the loaded muscles, %.
    StateOfFatigue,
    /// Upper back's normalised force, last over first window.
    UpperBackShift,
    /// How long the trial was held, min.
    Duration,
}

impl Measure {
    pub fn label(self) -> &'static str {
        match self {
            Measure::MuscleActivity => "activity rise of the measured muscle (%)",
            Measure::MuscleCapacity => "capacity loss of the measured muscle (%)",
            Measure::RegionCapacity => "capacity loss of the loaded region (%)",
            Measure::StateOfFatigue => "state of fatigue (%)",
            Measure::UpperBackShift => "upper back force / control, last over first window",
            Measure::Duration => "held for (min)",
        }
    }

    pub fn of(self, r: &ReportRun) -> f64 {
        match self {
            Measure::MuscleActivity => r.muscle_activity_change * 100.0,
            Measure::MuscleCapacity => r.muscle_capacity_loss * 100.0,
            Measure::RegionCapacity => r.capacity_loss * 100.0,
            Measure::StateOfFatigue => r.state_of_fatigue_percent,
            Measure::UpperBackShift => r.upper_back_shift,
            Measure::Duration => r.duration_s / 60.0,
        }
    }
}

/// The figures a family's rows carry, and what was published for them.
fn measures_of(family: &str) -> Vec<Measure> {
    if family.starts_with("elbow-") {
        vec![
            Measure::Duration,
            Measure::MuscleActivity,
            Measure::MuscleCapacity,
            Measure::StateOfFatigue,
        ]
    } else if family.starts_with("trunk-") {
        vec![
            Measure::RegionCapacity,
            Measure::MuscleCapacity,
            Measure::UpperBackShift,
            Measure::StateOfFatigue,
        ]
    } else {
        vec![
            Measure::Duration,
            Measure::RegionCapacity,
            Measure::StateOfFatigue,
        ]
    }
}

/// The published mean of a family's measure where it is a single number
/// (percent): the middle of the elbow study's ranges of activity rise and
/// capacity loss, its mean state of fatigue, and 1 for the trunk's upper-back
/// shift (the study reports it above 1 in every isometric simulation, and
/// no recruitment change in the dynamic ones). The report's table, its
/// picture and the workbench's Cohort tab all draw this.
pub fn published_mean(family: &FamilyReport, measure: Measure) -> Option<f64> {
    let group = match family.group.as_str() {
        "biceps" => ElbowGroup::Biceps,
        "triceps" => ElbowGroup::Triceps,
        _ => return (measure == Measure::UpperBackShift).then_some(1.0),
    };
    if !family.family.contains("-isometric") {
        return None;
    }
    let middle = |(lo, hi): (f64, f64)| (lo + hi) * 50.0;
    match measure {
        Measure::MuscleCapacity => Some(middle(group.published_ranges().1)),
        Measure::MuscleActivity => Some(middle(group.published_ranges().0)),
        Measure::StateOfFatigue => Some(group.published_sof_percent()),
        _ => None,
    }
}

/// The published figure beside a family's measure at a load, as text.
pub fn published(family: &str, group: &str, measure: Measure, load: f64) -> String {
    let elbow = match group {
        "biceps" => Some(ElbowGroup::Biceps),
        "triceps" => Some(ElbowGroup::Triceps),
        _ => None,
    };
    let isometric = family.contains("-isometric");
    let range = |(lo, hi): (f64, f64)| {
        if (hi - lo).abs() < 1e-12 {
            format!("about {:.0}", lo * 100.0)
        } else {
            format!("{:.0}-{:.0}", lo * 100.0, hi * 100.0)
        }
    };
    match (elbow, measure) {
        (Some(g), Measure::Duration) if isometric => g
            .endurance_min()
            .iter()
            .zip(g.endurance_sd_min())
            .find(|((l, _), _)| (*l - load).abs() < 1e-9)
            .map(|((_, m), sd)| format!("{m:.2} +- {sd:.2} (endurance time)"))
            .unwrap_or_default(),
        (Some(g), Measure::MuscleActivity) if isometric => range(g.published_ranges().0),
        (Some(_), Measure::MuscleActivity) if family.contains("-dynamic") => {
            "no significant change".into()
        }
        (Some(g), Measure::MuscleCapacity) if isometric => range(g.published_ranges().1),
        (Some(g), Measure::StateOfFatigue) if isometric => {
            format!("{:.1} (mean over loads)", g.published_sof_percent())
        }
        (None, Measure::UpperBackShift) if family == "trunk-isometric" => {
            "rises (> 1) in all isometric simulations, load makes no difference".into()
        }
        (None, Measure::UpperBackShift) if family == "trunk-dynamic" => {
            "no recruitment change (about 1)".into()
        }
        (None, Measure::MuscleCapacity) if family == "trunk-dynamic" => {
            "falls only slightly, partly restored by recovery".into()
        }
        _ => String::new(),
    }
}

/// One load of a family.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadStats {
    pub load_percent: f64,
    /// Per measure (in [`FamilyReport::measures`]' order).
    pub summaries: Vec<Summary>,
    /// Every run's value per measure, for the picture.
    pub values: Vec<Vec<f64>>,
}

/// A measure's test across the loads.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadTest {
    pub measure: Measure,
    pub anova: Anova,
    pub tukey: TukeyHsd,
}

/// One trial family across its loads.
#[derive(Debug, Clone, PartialEq)]
pub struct FamilyReport {
    pub family: String,
    pub group: String,
    pub subjects: usize,
    pub measures: Vec<Measure>,
    pub loads: Vec<LoadStats>,
    /// ANOVA and Tukey per measure, where there are two or more loads with
    /// spread to test.
    pub tests: Vec<LoadTest>,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq)]
pub struct CohortReport {
    pub runs: usize,
    pub subjects: usize,
    pub families: Vec<FamilyReport>,
}

fn stats_err(e: crate::emg::EmgError) -> CohortError {
    CohortError::Report(e.to_string())
}

/// Summarises runs per family and load.
pub fn build(runs: &[ReportRun]) -> Result<CohortReport, CohortError> {
    let mut families: Vec<String> = Vec::new();
    for r in runs {
        if !families.contains(&r.family) {
            families.push(r.family.clone());
        }
    }
    let subjects = runs
        .iter()
        .map(|r| r.subject.as_str())
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    let families = families
        .iter()
        .map(|family| family_report(family, runs))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(CohortReport {
        runs: runs.len(),
        subjects,
        families,
    })
}

fn family_report(family: &str, runs: &[ReportRun]) -> Result<FamilyReport, CohortError> {
    let rows: Vec<&ReportRun> = runs.iter().filter(|r| r.family == family).collect();
    let measures = measures_of(family);
    let mut loads: Vec<f64> = Vec::new();
    for r in &rows {
        if !loads.iter().any(|l| l.total_cmp(&r.load_percent).is_eq()) {
            loads.push(r.load_percent);
        }
    }
    let groups_of = |m: Measure| -> Vec<Group> {
        loads
            .iter()
            .map(|l| {
                Group::new(
                    format!("{l} %"),
                    rows.iter()
                        .filter(|r| r.load_percent.total_cmp(l).is_eq())
                        .map(|r| m.of(r))
                        .filter(|v| v.is_finite())
                        .collect(),
                )
            })
            .collect()
    };
    let per_measure: Vec<Vec<Group>> = measures.iter().map(|m| groups_of(*m)).collect();
    let load_stats = loads
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let groups: Vec<Group> = per_measure.iter().map(|g| g[k].clone()).collect();
            Ok(LoadStats {
                load_percent: *l,
                summaries: groups
                    .iter()
                    .map(|g| {
                        if g.values.is_empty() {
                            Ok(Summary {
                                label: g.label.clone(),
                                n: 0,
                                mean: f64::NAN,
                                sd: f64::NAN,
                            })
                        } else {
                            summaries(std::slice::from_ref(g))
                                .map(|mut s| s.remove(0))
                                .map_err(stats_err)
                        }
                    })
                    .collect::<Result<Vec<_>, _>>()?,
                values: groups.into_iter().map(|g| g.values).collect(),
            })
        })
        .collect::<Result<Vec<_>, CohortError>>()?;
    let mut tests = Vec::new();
    for (m, groups) in measures.iter().zip(&per_measure) {
        // ANOVA needs two loads, two runs in each and some spread.
        let testable = groups.len() >= 2
            && groups.iter().all(|g| g.values.len() >= 2)
            && groups
                .iter()
                .any(|g| g.values.iter().any(|v| (v - g.values[0]).abs() > 1e-12));
        if !testable {
            continue;
        }
        let anova = one_way_anova(groups).map_err(stats_err)?;
        let tukey = tukey_hsd(groups, ALPHA).map_err(stats_err)?;
        tests.push(LoadTest {
            measure: *m,
            anova,
            tukey,
        });
    }
    Ok(FamilyReport {
        family: family.to_string(),
        group: rows.first().map(|r| r.group.clone()).unwrap_or_default(),
        subjects: rows
            .iter()
            .map(|r| r.subject.as_str())
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        measures,
        loads: load_stats,
        tests,
    })
}

fn mean_sd(s: &Summary) -> String {
    if s.n == 0 {
        "-".into()
    } else if s.n == 1 {
        format!("{:.2}", s.mean)
    } else {
        format!("{:.2} +- {:.2}", s.mean, s.sd)
    }
}

/// The report as Markdown.
pub fn markdown(report: &CohortReport) -> String {
    let mut s = format!(
        "{} runs of {} subjects; mean +- SD across subjects, one-way ANOVA across loads and Tukey's HSD at alpha = {ALPHA}.\n\n",
        report.runs, report.subjects
    );
    for f in &report.families {
        s.push_str(&format!("### {} ({} subjects)\n\n", f.family, f.subjects));
        s.push_str("| load | figure | ours | published |\n|---|---|---|---|\n");
        for l in &f.loads {
            for (m, summary) in f.measures.iter().zip(&l.summaries) {
                let load = if l.load_percent.is_nan() {
                    "-".to_string()
                } else {
                    format!("{} %", l.load_percent)
                };
                s.push_str(&format!(
                    "| {load} | {} | {} | {} |\n",
                    m.label(),
                    mean_sd(summary),
                    published(&f.family, &f.group, *m, l.load_percent)
                ));
            }
        }
        if f.family.starts_with("elbow-") && f.family.contains("-isometric") {
            let all: Vec<f64> = f
                .loads
                .iter()
                .flat_map(|l| {
                    f.measures
                        .iter()
                        .position(|m| *m == Measure::StateOfFatigue)
                        .map(|k| l.values[k].clone())
                        .unwrap_or_default()
                })
                .collect();
            if !all.is_empty() {
                let mean = all.iter().sum::<f64>() / all.len() as f64;
                s.push_str(&format!(
                    "\nMean state of fatigue over all loads: ours {mean:.1} %, published {}.\n",
                    published(&f.family, &f.group, Measure::StateOfFatigue, f64::NAN)
                ));
            }
        }
        if !f.tests.is_empty() {
            s.push_str(
                "\n| figure | ANOVA across loads | Tukey pairs with p < alpha |\n|---|---|---|\n",
            );
            for t in &f.tests {
                let pairs: Vec<String> = t
                    .tukey
                    .comparisons
                    .iter()
                    .filter(|c| c.significant)
                    .map(|c| format!("{} vs {} (p = {:.3})", c.label_a, c.label_b, c.p_value))
                    .collect();
                s.push_str(&format!(
                    "| {} | F({}, {}) = {:.2}, p = {:.3}{} | {} |\n",
                    t.measure.label(),
                    t.anova.df_between,
                    t.anova.df_within,
                    t.anova.f,
                    t.anova.p_value,
                    if t.anova.p_value < ALPHA {
                        " (differs)"
                    } else {
                        ""
                    },
                    if pairs.is_empty() {
                        "none".into()
                    } else {
                        pairs.join("; ")
                    }
                ));
            }
        }
        s.push('\n');
    }
    s
}

/// What a cohort table says about its cohort (its key-value metadata).
#[derive(Debug, Clone, PartialEq)]
pub struct TableMetadata {
    pub cohort: String,
    pub plan_sha256: String,
    /// The plan's text, from which the runs' set-ups can be rebuilt.
    pub plan_toml: String,
}

/// Reads a cohort table's metadata.
pub fn read_metadata(path: &Path) -> Result<TableMetadata, CohortError> {
    let read_err = |source| CohortError::Read {
        path: path.to_path_buf(),
        source,
    };
    crate::input::check_input(path).map_err(read_err)?;
    let file = std::fs::File::open(path).map_err(read_err)?;
    let reader = SerializedFileReader::new(file).map_err(|e| parquet_err(path, e))?;
    let json = reader
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .and_then(|kv| kv.iter().find(|k| k.key == "metadata_json"))
        .and_then(|k| k.value.clone())
        .ok_or_else(|| parquet_err(path, "no metadata_json"))?;
    let v: serde_json::Value = serde_json::from_str(&json).map_err(|e| parquet_err(path, e))?;
    let text = |k: &str| -> Result<String, CohortError> {
        v.get(k)
            .and_then(|x| x.as_str())
            .map(str::to_string)
            .ok_or_else(|| parquet_err(path, format!("metadata has no {k:?}")))
    };
    Ok(TableMetadata {
        cohort: text("cohort")?,
        plan_sha256: text("plan_sha256")?,
        plan_toml: text("plan_toml")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn family(name: &str, group: &str) -> FamilyReport {
        FamilyReport {
            family: name.into(),
            group: group.into(),
            subjects: 0,
            measures: measures_of(name),
            loads: Vec::new(),
            tests: Vec::new(),
        }
    }

    /// A published mean is drawn only where the studies give one: the
    /// trunk's upper-back shift of 1 (exceeded in its isometric trials, no
    /// recruitment change in its dynamic ones), the elbow's isometric
    /// ranges and state of fatigue; and wherever there is a mean, the
    /// table's text says what was published.
    #[test]
    fn published_means_are_the_studies_figures_only() {
        let shift = |name| published_mean(&family(name, "trunk"), Measure::UpperBackShift);
        assert_eq!(shift("trunk-isometric"), Some(1.0));
        assert_eq!(shift("trunk-dynamic"), Some(1.0));
        let biceps = family("elbow-isometric", "biceps");
        assert_eq!(
            published_mean(&biceps, Measure::StateOfFatigue),
            Some(ElbowGroup::Biceps.published_sof_percent())
        );
        assert_eq!(
            published_mean(&family("elbow-dynamic", "biceps"), Measure::StateOfFatigue),
            None
        );
        for (name, group) in [
            ("trunk-isometric", "trunk"),
            ("trunk-dynamic", "trunk"),
            ("elbow-isometric", "biceps"),
            ("elbow-isometric", "triceps"),
            ("elbow-dynamic", "triceps"),
        ] {
            let f = family(name, group);
            for &m in &f.measures {
                if published_mean(&f, m).is_some() {
                    assert!(!published(name, group, m, 50.0).is_empty(), "{name} {m:?}");
                }
            }
        }
    }
}
