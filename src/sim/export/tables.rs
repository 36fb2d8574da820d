//! The long ("tidy") tables of a history, one value per cell:
//!
//! - **muscles**: one row per kept step x run x muscle: `t_s`, `step`,
//!   `run` (`fatigued`/`control`), `muscle`, `region`, `force_n`,
//!   `activity`, `f_cem_n`, `f_max_n`, `strength_fraction` (F_cem/F_max),
//!   `state_of_fatigue_percent`;
//! - **regions**: one row per kept step x run x region: `t_s`, `step`,
//!   `run`, `region`, `force_n` (summed muscle force) and, when the history
//!   records them, `moment_n_m` (the region's moment about
//!   `History::moment_coordinate`);
//! - **steps**: one row per kept step x run: `t_s`, `step`, `run`, every
//!   coordinate as `<name>_deg`, the external load (`load_fx_n`,
//!   `load_fy_n`, `load_fz_n`, `load_torque_n_m`, `load_percent`; the same
//!   for both runs) and the run's recruitment `residual_rel`, `iterations`
//!   and `fallback`.
//!
//! Rows are ordered by step, then run (fatigued first), then muscle or
//! region in the history's order. `step` is the step index, t / dt: with a
//! thinned history (see `History::record_every`) only every n-th step is
//! there, plus the last one.

use crate::sim::history::{run_of, History, RunKind, StepRecord};

/// The type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    F64,
    I64,
    Str,
}

/// One cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell<'a> {
    F(f64),
    I(i64),
    S(&'a str),
}

/// Fills a row's cells.
type RowFn<'h> = Box<dyn Fn(usize, &mut Vec<Cell<'h>>) + 'h>;

/// A table whose rows are computed on demand from the history.
pub struct Table<'h> {
    /// `muscles`, `regions` or `steps`.
    pub name: &'static str,
    pub columns: Vec<(String, Kind)>,
    pub rows: usize,
    row: RowFn<'h>,
}

impl<'h> Table<'h> {
    /// A table of `rows` rows whose row `i` `row` fills (cells in the
    /// order of `columns`); how other results (a cohort's) reach the
    /// Parquet and CSV writers.
    pub fn new(
        name: &'static str,
        columns: Vec<(String, Kind)>,
        rows: usize,
        row: impl Fn(usize, &mut Vec<Cell<'h>>) + 'h,
    ) -> Table<'h> {
        Table {
            name,
            columns,
            rows,
            row: Box::new(row),
        }
    }

    /// Fills `out` with row `i` (cleared first).
    pub fn row(&self, i: usize, out: &mut Vec<Cell<'h>>) {
        out.clear();
        (self.row)(i, out);
    }
}

const RUNS: [(RunKind, &str); 2] = [
    (RunKind::Fatigued, "fatigued"),
    (RunKind::Control, "control"),
];

fn step_index(rec: &StepRecord, dt_s: f64) -> i64 {
    (rec.t_s / dt_s).round() as i64
}

/// The muscles table of `history` (time step `dt_s`).
pub fn muscles(history: &History, dt_s: f64) -> Table<'_> {
    let n = history.muscle_names.len();
    let columns = [
        ("t_s", Kind::F64),
        ("step", Kind::I64),
        ("run", Kind::Str),
        ("muscle", Kind::Str),
        ("region", Kind::Str),
        ("force_n", Kind::F64),
        ("activity", Kind::F64),
        ("f_cem_n", Kind::F64),
        ("f_max_n", Kind::F64),
        ("strength_fraction", Kind::F64),
        ("state_of_fatigue_percent", Kind::F64),
    ]
    .map(|(c, k)| (c.to_string(), k))
    .to_vec();
    Table {
        name: "muscles",
        columns,
        rows: history.records.len() * 2 * n,
        row: Box::new(move |i, out| {
            let (rec_run, m) = (i / n, i % n);
            let rec = &history.records[rec_run / 2];
            let (kind, label) = RUNS[rec_run % 2];
            let run = run_of(rec, kind);
            let f_max = history.f_max_n[m];
            out.extend([
                Cell::F(rec.t_s),
                Cell::I(step_index(rec, dt_s)),
                Cell::S(label),
                Cell::S(&history.muscle_names[m]),
                Cell::S(history.muscle_regions.get(m).map_or("", String::as_str)),
                Cell::F(run.force_n[m]),
                Cell::F(run.activity[m]),
                Cell::F(run.f_cem_n[m]),
                Cell::F(f_max),
                Cell::F(run.f_cem_n[m] / f_max),
                Cell::F(run.state_of_fatigue_percent[m]),
            ]);
        }),
    }
}

/// The regions table of `history`.
pub fn regions(history: &History, dt_s: f64) -> Table<'_> {
    let n = history.regions.len();
    let moments = history.moment_coordinate.is_some()
        && history.records.iter().all(|r| {
            r.fatigued.region_moment_n_m.len() == n && r.control.region_moment_n_m.len() == n
        });
    let mut columns: Vec<(String, Kind)> = [
        ("t_s", Kind::F64),
        ("step", Kind::I64),
        ("run", Kind::Str),
        ("region", Kind::Str),
        ("force_n", Kind::F64),
    ]
    .map(|(c, k)| (c.to_string(), k))
    .to_vec();
    if moments {
        columns.push(("moment_n_m".into(), Kind::F64));
    }
    Table {
        name: "regions",
        columns,
        rows: history.records.len() * 2 * n,
        row: Box::new(move |i, out| {
            let (rec_run, k) = (i / n, i % n);
            let rec = &history.records[rec_run / 2];
            let (kind, label) = RUNS[rec_run % 2];
            let run = run_of(rec, kind);
            out.extend([
                Cell::F(rec.t_s),
                Cell::I(step_index(rec, dt_s)),
                Cell::S(label),
                Cell::S(&history.regions[k]),
                Cell::F(run.region_force_n[k]),
            ]);
            if moments {
                out.push(Cell::F(run.region_moment_n_m[k]));
            }
        }),
    }
}

/// The steps table of `history`.
pub fn steps(history: &History, dt_s: f64) -> Table<'_> {
    let mut columns: Vec<(String, Kind)> = vec![
        ("t_s".into(), Kind::F64),
        ("step".into(), Kind::I64),
        ("run".into(), Kind::Str),
    ];
    columns.extend(
        history
            .coordinate_names
            .iter()
            .map(|c| (format!("{c}_deg"), Kind::F64)),
    );
    columns.extend(
        [
            ("load_fx_n", Kind::F64),
            ("load_fy_n", Kind::F64),
            ("load_fz_n", Kind::F64),
            ("load_torque_n_m", Kind::F64),
            ("load_percent", Kind::F64),
            ("residual_rel", Kind::F64),
            ("iterations", Kind::I64),
            ("fallback", Kind::Str),
        ]
        .map(|(c, k)| (c.to_string(), k)),
    );
    Table {
        name: "steps",
        columns,
        rows: history.records.len() * 2,
        row: Box::new(move |i, out| {
            let rec = &history.records[i / 2];
            let (kind, label) = RUNS[i % 2];
            let run = run_of(rec, kind);
            out.extend([
                Cell::F(rec.t_s),
                Cell::I(step_index(rec, dt_s)),
                Cell::S(label),
            ]);
            out.extend(rec.q_rad.iter().map(|q| Cell::F(q.to_degrees())));
            out.extend(rec.external_force_n.iter().map(|f| Cell::F(*f)));
            out.extend([
                Cell::F(rec.external_torque_n_m),
                Cell::F(rec.load_percent),
                Cell::F(run.residual_rel),
                Cell::I(i64::from(run.iterations)),
                Cell::S(fallback_name(run.fallback)),
            ]);
        }),
    }
}

/// The fallback's serialised name (`none`, `dual_ascent`, ...).
fn fallback_name(f: crate::recruitment::Fallback) -> &'static str {
    use crate::recruitment::Fallback as F;
    match f {
        F::None => "none",
        F::StalledIterate => "stalled_iterate",
        F::DualAscent => "dual_ascent",
        F::FromQuadratic => "from_quadratic",
        F::OtherSettings => "other_settings",
        F::LeastSquares => "least_squares",
    }
}

/// The three tables, muscles first.
pub fn all(history: &History, dt_s: f64) -> [Table<'_>; 3] {
    [
        muscles(history, dt_s),
        regions(history, dt_s),
        steps(history, dt_s),
    ]
}
