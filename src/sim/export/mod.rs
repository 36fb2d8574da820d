//! Export of a simulation's history. The format comes from the extension
//! of the output path ([`ExportFormat`]), the layout from [`Layout`]:
//!
//! - **long** (the default): the tidy tables of [`tables`] (muscles,
//!   regions, steps) with the run's metadata ([`metadata`]):
//!   - `.csv`: `FILE.csv` (muscles), `FILE.regions.csv`, `FILE.steps.csv`,
//!     each starting with the metadata as `# key: value` comment lines
//!     (`pandas.read_csv(f, comment='#')`);
//!   - `.parquet`: `FILE.parquet`, `FILE.regions.parquet`,
//!     `FILE.steps.parquet`, metadata as Parquet key-value metadata;
//!   - `.json`: one object `{"metadata", "muscles", "regions", "steps"}`,
//!     each table an array of records;
//! - **OpenSim** (`.sto`, whatever the layout): [`sto`]'s static
//!   optimisation-style files, one per run and quantity;
//! - **wide** (`.csv`, `.json` only): the earlier exports, [`write_csv`]
//!   (one row per step, a column per muscle and quantity) and
//!   [`write_json`] (the `History` itself).
//!
//! Every write is atomic, and the files of one export are written together
//! ([`crate::atomic::write_group_atomically`]): all to temporaries first,
//! renamed only when each is whole, so a failed export replaces none.

pub mod long;
pub mod metadata;
pub mod parquet_file;
pub mod sto;
pub mod tables;

use super::error::SimError;
use super::history::History;
use super::simulation::Simulation;
use std::io::Write;
use std::path::{Path, PathBuf};

/// An output format, from the output path's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    Csv,
    Parquet,
    Json,
    /// OpenSim Storage.
    Sto,
}

impl ExportFormat {
    /// Every format, in the order the messages list them.
    pub const ALL: [ExportFormat; 4] = [
        ExportFormat::Csv,
        ExportFormat::Parquet,
        ExportFormat::Json,
        ExportFormat::Sto,
    ];

    /// Its extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            ExportFormat::Csv => "csv",
            ExportFormat::Parquet => "parquet",
            ExportFormat::Json => "json",
            ExportFormat::Sto => "sto",
        }
    }

    /// The known extensions as `.csv, .parquet, .json, .sto`.
    pub fn known() -> String {
        Self::ALL.map(|f| format!(".{}", f.extension())).join(", ")
    }

    /// The format `path`'s extension names (any case); an unknown or
    /// missing extension is refused, listing the known ones.
    pub fn from_path(path: &Path) -> Result<ExportFormat, ExportError> {
        let ext = path.extension().and_then(|e| e.to_str());
        ext.and_then(|e| {
            Self::ALL
                .into_iter()
                .find(|f| f.extension().eq_ignore_ascii_case(e))
        })
        .ok_or_else(|| ExportError::UnknownFormat {
            path: path.to_path_buf(),
            found: ext.map_or_else(|| "no extension".into(), |e| format!("'.{e}'")),
            known: Self::known(),
        })
    }
}

/// How the history is laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// Tidy tables, one row per step x run x muscle (or region).
    #[default]
    Long,
    /// One row per step, a column per muscle and quantity (CSV), or the
    /// `History` itself (JSON).
    Wide,
}

impl std::str::FromStr for Layout {
    type Err = String;
    fn from_str(s: &str) -> Result<Layout, String> {
        match s {
            "long" => Ok(Layout::Long),
            "wide" => Ok(Layout::Wide),
            other => Err(format!("unknown layout '{other}' (long or wide)")),
        }
    }
}

/// Errors of choosing or writing an export.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("{}: unknown output format ({found}): the known extensions are {known}", path.display())]
    UnknownFormat {
        path: PathBuf,
        found: String,
        known: String,
    },
    #[error("{}: the wide layout is written as .csv or .json only (.{ext} has no wide layout)", path.display())]
    NoWideLayout { path: PathBuf, ext: &'static str },
    #[error(transparent)]
    Write(#[from] SimError),
}

/// An export chosen before the run: format and layout checked, and the
/// files it will write.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportPlan {
    pub path: PathBuf,
    pub format: ExportFormat,
    pub layout: Layout,
    /// Every file it writes, the main one first.
    pub files: Vec<PathBuf>,
}

/// `FILE.EXT` with `.TABLE` before the extension (`run.regions.csv`).
pub(crate) fn table_path(path: &Path, table: &str, ext: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!("{stem}.{table}.{ext}"))
}

impl ExportPlan {
    /// Checks `path`'s format and the layout (before the run starts).
    pub fn new(path: &Path, layout: Layout) -> Result<ExportPlan, ExportError> {
        let format = ExportFormat::from_path(path)?;
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default();
        let files = match (format, layout) {
            (ExportFormat::Sto, _) => sto::StoFile::ALL.map(|f| f.path_for(path)).to_vec(),
            (ExportFormat::Parquet, Layout::Wide) => {
                return Err(ExportError::NoWideLayout {
                    path: path.to_path_buf(),
                    ext: format.extension(),
                })
            }
            (ExportFormat::Csv | ExportFormat::Parquet, Layout::Long) => vec![
                path.to_path_buf(),
                table_path(path, "regions", &ext),
                table_path(path, "steps", &ext),
            ],
            (ExportFormat::Csv | ExportFormat::Json, _) => vec![path.to_path_buf()],
        };
        Ok(ExportPlan {
            path: path.to_path_buf(),
            format,
            layout,
            files,
        })
    }

    /// Writes `sim`'s history as planned; returns the files written.
    pub fn write(&self, sim: &Simulation) -> Result<Vec<PathBuf>, ExportError> {
        let history = sim.history();
        let dt = sim.dt_s();
        let group_error = |source: std::io::Error| SimError::Write {
            path: self.path.clone(),
            source,
        };
        match (self.format, self.layout) {
            (ExportFormat::Csv, Layout::Wide) => write_csv(history, &self.path)?,
            (ExportFormat::Json, Layout::Wide) => write_json(history, &self.path)?,
            (ExportFormat::Json, Layout::Long) => {
                let meta = metadata::metadata_of(sim);
                let tables = tables::all(history, dt);
                write_atomically(&self.path, |w| long::write_json(w, &tables, &meta))?;
            }
            (ExportFormat::Csv, Layout::Long) | (ExportFormat::Parquet, _) => {
                let meta = metadata::metadata_of(sim);
                let flat = metadata::flatten(&meta);
                let json = meta.to_string();
                let tables = tables::all(history, dt);
                let parquet = self.format == ExportFormat::Parquet;
                let files: Vec<crate::atomic::GroupFile<'_>> = self
                    .files
                    .iter()
                    .zip(&tables)
                    .map(|(path, table)| {
                        let (flat, json) = (&flat, &json);
                        let write: crate::atomic::GroupWrite<'_> = if parquet {
                            Box::new(move |w: &mut (dyn Write + Send)| {
                                parquet_file::write_parquet(w, table, flat, json)
                            })
                        } else {
                            Box::new(move |w: &mut (dyn Write + Send)| {
                                long::write_csv(w, table, flat)
                            })
                        };
                        (path.clone(), write)
                    })
                    .collect();
                crate::atomic::write_group_atomically(files).map_err(group_error)?;
            }
            (ExportFormat::Sto, _) => {
                let flat = metadata::flatten(&metadata::metadata_of(sim));
                let files: Vec<crate::atomic::GroupFile<'_>> = sto::StoFile::ALL
                    .into_iter()
                    .zip(&self.files)
                    .map(|(file, path)| {
                        let flat = &flat;
                        let write: crate::atomic::GroupWrite<'_> =
                            Box::new(move |w: &mut (dyn Write + Send)| {
                                file.write(w, history, flat)
                            });
                        (path.clone(), write)
                    })
                    .collect();
                crate::atomic::write_group_atomically(files).map_err(group_error)?;
            }
        }
        Ok(self.files.clone())
    }
}

/// Write `path` through `write` atomically ([`crate::atomic`]).
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), SimError> {
    crate::atomic::write_atomically(path, write).map_err(|source| SimError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// CSV with one row per step: time, coordinates (deg), external load, then
/// per muscle force, activity, F_cem and state of fatigue of the fatigued
/// run and force and activity of the control run, then region forces.
pub fn write_csv(history: &History, path: &Path) -> Result<(), SimError> {
    write_atomically(path, |w| {
        let mut header = vec!["t_s".to_string()];
        header.extend(history.coordinate_names.iter().map(|c| format!("{c}_deg")));
        header.extend(
            [
                "load_fx_n",
                "load_fy_n",
                "load_fz_n",
                "load_torque_n_m",
                "load_percent",
            ]
            .map(String::from),
        );
        for m in &history.muscle_names {
            for q in [
                "force_n",
                "activity",
                "f_cem_n",
                "sof_percent",
                "control_force_n",
                "control_activity",
            ] {
                header.push(format!("{m}.{q}"));
            }
        }
        for r in &history.regions {
            header.push(format!("region.{r}.force_n"));
            header.push(format!("region.{r}.control_force_n"));
        }
        writeln!(w, "{}", header.join(","))?;
        let mut row: Vec<String> = Vec::with_capacity(header.len());
        for rec in &history.records {
            row.clear();
            row.push(format!("{}", rec.t_s));
            row.extend(rec.q_rad.iter().map(|q| format!("{}", q.to_degrees())));
            row.extend(rec.external_force_n.iter().map(|f| format!("{f}")));
            row.push(format!("{}", rec.external_torque_n_m));
            row.push(format!("{}", rec.load_percent));
            for i in 0..history.muscle_names.len() {
                let (f, c) = (&rec.fatigued, &rec.control);
                for v in [
                    f.force_n[i],
                    f.activity[i],
                    f.f_cem_n[i],
                    f.state_of_fatigue_percent[i],
                    c.force_n[i],
                    c.activity[i],
                ] {
                    row.push(format!("{v}"));
                }
            }
            for k in 0..history.regions.len() {
                row.push(format!("{}", rec.fatigued.region_force_n[k]));
                row.push(format!("{}", rec.control.region_force_n[k]));
            }
            writeln!(w, "{}", row.join(","))?;
        }
        Ok(())
    })
}

/// The whole history as JSON.
pub fn write_json(history: &History, path: &Path) -> Result<(), SimError> {
    write_atomically(path, |w| {
        serde_json::to_writer(w, history).map_err(std::io::Error::other)
    })
}
