//! The cohort's subjects: read from a CSV table or drawn from published
//! means +- SD.
//!
//! **Table** (`subjects = { table = "subjects.csv" }`), one row per subject,
//! a header naming the columns, empty cells for values a subject lacks:
//! `id` (unique), `sex` (`male`/`female`), `height_m`, `mass_kg` (required);
//! `upper_arm_m`, `forearm_m`, `hand_m`, `thorax_m`, `thigh_m`, `shank_m`,
//! `fat_fraction`, `strength_factor`, `mvc_biceps_n`, `mvc_triceps_n`
//! (optional); `endurance_<group>_<load>_min` (e.g. `endurance_biceps_30_min`,
//! the subject's endurance time for the trials held that long) and
//! `bc_<trial>` (a boundary-condition file, relative to the table, that
//! replaces the synthetic protocol of the run named `<trial>`). Any other
//! column is an error naming it.
//!
//! **Draws** (`[subjects.draw]`): each subject's values come from its own
//! random stream (ChaCha8 seeded with the plan's seed, stream = the
//! subject's number), drawn in a fixed order, so subject k is the same
//! whichever shard, thread or order runs it.

use super::error::CohortError;
use super::plan::{DrawSpec, GroupName, Normal};
use crate::model::{Sex, Subject, SubjectLengths};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use statrs::distribution::{ContinuousCDF, Normal as NormalDist};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One subject of the cohort.
#[derive(Debug, Clone, PartialEq)]
pub struct CohortSubject {
    pub id: String,
    /// Anthropometry and, when known, the strength factor (1 when the
    /// factor is calibrated per group from `mvc_force_n`).
    pub subject: Subject,
    /// Whether `subject.strength_factor` was given (table column or draw).
    pub has_strength_factor: bool,
    /// MVC force per elbow group (N).
    pub mvc_force_n: BTreeMap<GroupName, f64>,
    /// Endurance time per elbow group and load (min); the load key is the
    /// load in hundredths of a percent.
    pub endurance_min: BTreeMap<(GroupName, i64), f64>,
    /// Boundary-condition files per run trial name.
    pub boundary: BTreeMap<String, PathBuf>,
}

/// The key of a load in [`CohortSubject::endurance_min`].
pub fn load_key(load_percent: f64) -> i64 {
    (load_percent * 100.0).round() as i64
}

impl CohortSubject {
    /// The subject's endurance time at a group and load (min).
    pub fn endurance(&self, group: GroupName, load_percent: f64) -> Option<f64> {
        self.endurance_min
            .get(&(group, load_key(load_percent)))
            .copied()
    }
}

/// One value drawn from `n` truncated to its bounds, by inverting the
/// normal CDF on `[F(lo), F(hi)]`.
pub fn draw_truncated(n: &Normal, rng: &mut ChaCha8Rng) -> f64 {
    let (lo, hi) = n.bounds();
    let u: f64 = rng.random();
    if n.sd <= 0.0 {
        return n.mean;
    }
    let Ok(dist) = NormalDist::new(n.mean, n.sd) else {
        return n.mean;
    };
    let (a, b) = (dist.cdf(lo), dist.cdf(hi));
    dist.inverse_cdf(a + u * (b - a)).clamp(lo, hi)
}

/// Subject ids `S01`, `S02`, ... padded to the count's digits.
fn subject_id(k: usize, count: usize) -> String {
    let width = count.to_string().len().max(2);
    format!("S{:0width$}", k + 1)
}

/// Draws the plan's subjects (see the module notes for the order).
pub fn draw_subjects(spec: &DrawSpec, seed: u64) -> Vec<CohortSubject> {
    (0..spec.count)
        .map(|k| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(k as u64);
            let mut draw = |n: &Normal| draw_truncated(n, &mut rng);
            let height_m = draw(&spec.height_m);
            let mass_kg = draw(&spec.mass_kg);
            let mut opt = |n: &Option<Normal>| n.as_ref().map(&mut draw);
            let upper_arm_m = opt(&spec.upper_arm_m);
            let forearm_m = opt(&spec.forearm_m);
            let thorax_m = opt(&spec.thorax_m);
            let strength_factor = opt(&spec.strength_factor);
            let mvc_force_n = spec
                .mvc_force_n
                .iter()
                .map(|g| (g.group, draw(&g.value())))
                .collect();
            let endurance_min = spec
                .endurance_min
                .iter()
                .map(|e| ((e.group, load_key(e.load_percent)), draw(&e.value())))
                .collect();
            CohortSubject {
                id: subject_id(k, spec.count),
                subject: Subject {
                    sex: spec.sex,
                    height_m,
                    mass_kg,
                    lengths: SubjectLengths {
                        upper_arm_m,
                        forearm_m,
                        thorax_m,
                        ..SubjectLengths::default()
                    },
                    strength_factor: strength_factor.unwrap_or(1.0),
                    fat_fraction: None,
                },
                has_strength_factor: strength_factor.is_some(),
                mvc_force_n,
                endurance_min,
                boundary: BTreeMap::new(),
            }
        })
        .collect()
}

/// The columns a table may have besides the endurance and `bc_` columns.
const COLUMNS: [&str; 15] = [
    "id",
    "sex",
    "height_m",
    "mass_kg",
    "upper_arm_m",
    "forearm_m",
    "hand_m",
    "thorax_m",
    "thigh_m",
    "shank_m",
    "fat_fraction",
    "strength_factor",
    "mvc_biceps_n",
    "mvc_triceps_n",
    "notes",
];

/// What a header cell names.
enum Column {
    Fixed(&'static str),
    Endurance(GroupName, f64),
    Boundary(String),
}

fn column_of(name: &str) -> Option<Column> {
    if let Some(fixed) = COLUMNS.iter().find(|c| **c == name) {
        return Some(Column::Fixed(fixed));
    }
    if let Some(trial) = name.strip_prefix("bc_") {
        return (!trial.is_empty()).then(|| Column::Boundary(trial.to_string()));
    }
    let rest = name.strip_prefix("endurance_")?.strip_suffix("_min")?;
    let (group, load) = rest.split_once('_')?;
    let group = GroupName::ALL.into_iter().find(|g| g.name() == group)?;
    let load: f64 = load.parse().ok()?;
    Some(Column::Endurance(group, load))
}

/// Reads a subjects table (see the module notes).
pub fn read_table(path: &Path) -> Result<Vec<CohortSubject>, CohortError> {
    let text = crate::input::read_text(path).map_err(|source| CohortError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_table(&text, path)
}

/// Parses a subjects table's text (`path` for messages and for the
/// boundary files, which are relative to its folder).
pub fn parse_table(text: &str, path: &Path) -> Result<Vec<CohortSubject>, CohortError> {
    let err = |line: u64, why: String| CohortError::Table {
        path: path.to_path_buf(),
        line,
        why,
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let header = reader.headers().map_err(|e| err(1, e.to_string()))?.clone();
    let columns = header
        .iter()
        .map(|name| {
            column_of(name).ok_or_else(|| {
                err(1, format!("unknown column {name:?}; known: {}, endurance_<biceps|triceps>_<load>_min, bc_<trial>", COLUMNS.join(", ")))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    for required in ["id", "sex", "height_m", "mass_kg"] {
        if !header.iter().any(|h| h == required) {
            return Err(err(1, format!("no column {required:?}")));
        }
    }
    let folder = path.parent().unwrap_or(Path::new(""));
    let mut subjects: Vec<CohortSubject> = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line()).unwrap_or(0);
            err(line, e.to_string())
        })?;
        let line = record.position().map(|p| p.line()).unwrap_or(0);
        let subject =
            subject_of_row(&record, &columns, &header, folder).map_err(|why| err(line, why))?;
        if subjects.iter().any(|s| s.id == subject.id) {
            return Err(err(
                line,
                format!("subject id {:?} appears twice", subject.id),
            ));
        }
        subjects.push(subject);
    }
    if subjects.is_empty() {
        return Err(err(1, "the table has no subjects".into()));
    }
    Ok(subjects)
}

fn subject_of_row(
    record: &csv::StringRecord,
    columns: &[Column],
    header: &csv::StringRecord,
    folder: &Path,
) -> Result<CohortSubject, String> {
    let mut s = CohortSubject {
        id: String::new(),
        subject: Subject {
            strength_factor: 1.0,
            ..Subject::default()
        },
        has_strength_factor: false,
        mvc_force_n: BTreeMap::new(),
        endurance_min: BTreeMap::new(),
        boundary: BTreeMap::new(),
    };
    let (mut height, mut mass) = (None, None);
    for ((cell, column), name) in record.iter().zip(columns).zip(header.iter()) {
        if cell.is_empty() {
            continue;
        }
        let number = || -> Result<f64, String> {
            let v: f64 = cell
                .parse()
                .map_err(|_| format!("column {name}: {cell:?} is not a number"))?;
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(format!("column {name}: {cell} must be positive"))
            }
        };
        match column {
            Column::Fixed("id") => s.id = cell.to_string(),
            Column::Fixed("notes") => {}
            Column::Fixed("sex") => {
                s.subject.sex = cell
                    .parse::<Sex>()
                    .map_err(|e| format!("column sex: {e}"))?
            }
            Column::Fixed("height_m") => height = Some(number()?),
            Column::Fixed("mass_kg") => mass = Some(number()?),
            Column::Fixed("upper_arm_m") => s.subject.lengths.upper_arm_m = Some(number()?),
            Column::Fixed("forearm_m") => s.subject.lengths.forearm_m = Some(number()?),
            Column::Fixed("hand_m") => s.subject.lengths.hand_m = Some(number()?),
            Column::Fixed("thorax_m") => s.subject.lengths.thorax_m = Some(number()?),
            Column::Fixed("thigh_m") => s.subject.lengths.thigh_m = Some(number()?),
            Column::Fixed("shank_m") => s.subject.lengths.shank_m = Some(number()?),
            Column::Fixed("fat_fraction") => {
                let f = number()?;
                if f >= 1.0 {
                    return Err(format!("column fat_fraction: {f} must be below 1"));
                }
                s.subject.fat_fraction = Some(f);
            }
            Column::Fixed("strength_factor") => {
                s.subject.strength_factor = number()?;
                s.has_strength_factor = true;
            }
            Column::Fixed("mvc_biceps_n") => {
                s.mvc_force_n.insert(GroupName::Biceps, number()?);
            }
            Column::Fixed("mvc_triceps_n") => {
                s.mvc_force_n.insert(GroupName::Triceps, number()?);
            }
            Column::Fixed(other) => return Err(format!("column {other} is not handled")),
            Column::Endurance(group, load) => {
                s.endurance_min.insert((*group, load_key(*load)), number()?);
            }
            Column::Boundary(trial) => {
                s.boundary.insert(trial.clone(), folder.join(cell));
            }
        }
    }
    if s.id.is_empty() {
        return Err("column id is empty".into());
    }
    s.subject.height_m = height.ok_or("column height_m is empty")?;
    s.subject.mass_kg = mass.ok_or("column mass_kg is empty")?;
    Ok(s)
}
