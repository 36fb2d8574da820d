//! Export of the history as CSV (one row per step) and JSON, written
//! atomically: to a temporary file beside the target, then renamed, so a
//! failed write never leaves a half-written file.

use super::error::SimError;
use super::history::History;
use std::io::Write;
use std::path::Path;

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
