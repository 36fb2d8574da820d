//! A history as OpenSim Storage files, named and laid out as OpenSim's
//! static optimisation names its results (`<prefix>_StaticOptimization_force.sto`
//! and `<prefix>_StaticOptimization_activation.sto`: `time`, then one
//! column per muscle under the muscle's name, one row per step). For
//! `--out run.sto` the files are, for the fatigued run:
//!
//! - `run_StaticOptimization_force.sto`: muscle forces (N);
//! - `run_StaticOptimization_activation.sto`: activities, force / F_cem
//!   (this program's activity, under OpenSim's activation name);
//! - `run_F_cem.sto`: strengths F_cem (N), which OpenSim has no file for;
//!
//! and the same three with `_control` after the prefix for the control run
//! (`run_control_StaticOptimization_force.sto`, ...). Version 1 headers
//! (`version=1`, `nRows`, `nColumns`, `inDegrees=no`: no angles) carry the
//! export's metadata as `key=value` lines, which OpenSim keeps as the
//! table's metadata.

use crate::protocol::write_storage_header;
use crate::sim::history::{run_of, History, RunKind, RunRecord};
use std::io::Write;
use std::path::{Path, PathBuf};

/// One Storage file of an export: which run and quantity, and its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StoFile {
    pub run: RunKind,
    pub quantity: StoQuantity,
}

/// The per-muscle quantity of a Storage file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StoQuantity {
    Force,
    Activation,
    FCem,
}

impl StoFile {
    /// Every file, fatigued run first: force, activation, F_cem.
    pub const ALL: [StoFile; 6] = {
        use RunKind::*;
        use StoQuantity::*;
        [
            StoFile {
                run: Fatigued,
                quantity: Force,
            },
            StoFile {
                run: Fatigued,
                quantity: Activation,
            },
            StoFile {
                run: Fatigued,
                quantity: FCem,
            },
            StoFile {
                run: Control,
                quantity: Force,
            },
            StoFile {
                run: Control,
                quantity: Activation,
            },
            StoFile {
                run: Control,
                quantity: FCem,
            },
        ]
    };

    /// The file's suffix after the prefix (`_StaticOptimization_force`, ...).
    pub fn suffix(self) -> String {
        let run = match self.run {
            RunKind::Fatigued => "",
            RunKind::Control => "_control",
        };
        let what = match self.quantity {
            StoQuantity::Force => "_StaticOptimization_force",
            StoQuantity::Activation => "_StaticOptimization_activation",
            StoQuantity::FCem => "_F_cem",
        };
        format!("{run}{what}")
    }

    /// Its path for `--out path`: `path` without `.sto`, then the suffix
    /// and `.sto`.
    pub fn path_for(self, out: &Path) -> PathBuf {
        let stem = out
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        out.with_file_name(format!("{stem}{}.sto", self.suffix()))
    }

    fn title(self) -> String {
        let run = match self.run {
            RunKind::Fatigued => "fatigued run",
            RunKind::Control => "control run",
        };
        let what = match self.quantity {
            StoQuantity::Force => "muscle forces (N)",
            StoQuantity::Activation => "muscle activities, force / F_cem",
            StoQuantity::FCem => "muscle strengths F_cem (N)",
        };
        format!("myofatigue {what}, {run}")
    }

    fn values(self, r: &RunRecord) -> &[f64] {
        match self.quantity {
            StoQuantity::Force => &r.force_n,
            StoQuantity::Activation => &r.activity,
            StoQuantity::FCem => &r.f_cem_n,
        }
    }

    /// Writes this file of `history`, `metadata` in its header.
    pub fn write(
        self,
        w: &mut dyn Write,
        history: &History,
        metadata: &[(String, String)],
    ) -> std::io::Result<()> {
        let mut meta = vec![
            ("run".to_string(), run_name(self.run).to_string()),
            ("quantity".to_string(), self.suffix()),
        ];
        meta.extend_from_slice(metadata);
        write_storage_header(
            w,
            &self.title(),
            history.records.len(),
            &history.muscle_names,
            false,
            &meta,
        )?;
        for rec in &history.records {
            write!(w, "{}", rec.t_s)?;
            for v in self.values(run_of(rec, self.run)) {
                write!(w, "\t{v}")?;
            }
            writeln!(w)?;
        }
        Ok(())
    }
}

fn run_name(run: RunKind) -> &'static str {
    match run {
        RunKind::Fatigued => "fatigued",
        RunKind::Control => "control",
    }
}
