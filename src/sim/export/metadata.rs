//! What an export records about the run it comes from: program version,
//! model (name, spec, hash), subject, protocol, fatigue model with its
//! parameters, criterion, time step and the history's thinning.

use crate::protocol::ProtocolKind;
use crate::sim::Simulation;
use serde_json::{json, Map, Value};
use sha2::{Digest, Sha256};

/// Version of the layout of the long exports (tables, column names,
/// metadata keys); raised when they change incompatibly.
pub const EXPORT_FORMAT_VERSION: u32 = 1;

/// SHA-256 (lower-case hex) of the model as simulated: `sim.model()`, the
/// model scaled to the subject, serialised in our TOML format by
/// [`crate::model::model_to_toml`] with default options. The same for a
/// built-in model, a TOML file or an imported MJCF/OpenSim model that end in
/// the same definition; any change of geometry, strengths or subject
/// scaling changes it.
pub fn model_sha256(sim: &Simulation) -> String {
    let text = crate::model::model_to_toml(sim.model(), &crate::model::WriteOptions::default());
    let digest = Sha256::digest(text.as_bytes());
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// The metadata of an export of `sim`'s history, as a JSON object
/// (nested; [`flatten`] gives the `key: value` lines of CSV, Parquet and
/// Storage files).
pub fn metadata_of(sim: &Simulation) -> Value {
    let config = sim.config();
    let history = sim.history();
    let model = sim.model();
    let protocol = &config.protocol;
    // A measured protocol's samples stay in their file: the metadata names
    // it and what it holds.
    let mut protocol_value = serde_json::to_value(protocol).unwrap_or(Value::Null);
    if let (ProtocolKind::Measured(m), Some(obj)) = (&protocol.kind, protocol_value.as_object_mut())
    {
        obj.insert(
            "kind".into(),
            json!({
                "type": "measured",
                "source": m.source.display().to_string(),
                "coordinates": m.coordinates,
                "samples": m.times_s.len(),
                "duration_s": m.duration_s(),
                "unloaded": m.is_unloaded(),
            }),
        );
    }
    let coordinates: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
    json!({
        "program": "myofatigue",
        "program_version": env!("CARGO_PKG_VERSION"),
        "export_format_version": EXPORT_FORMAT_VERSION,
        "model": {
            "name": model.name,
            "spec": config.model,
            "sha256": model_sha256(sim),
            "sha256_of": "the simulated model (scaled to the subject) serialised as myofatigue TOML",
            "muscles": model.muscles.len(),
            "coordinates": coordinates,
        },
        "subject": config.subject,
        "protocol": protocol_value,
        "fatigue": config.fatigue,
        "criterion": config.criterion,
        "upper_bound": config.upper_bound,
        "max_torque": config.max_torque,
        "dt_s": config.dt_s,
        "history": {
            "steps": history.steps_recorded(),
            "records": history.records.len(),
            "record_every": history.record_every.max(1),
            "thinned": history.record_every > 1,
            "t_end_s": history.last().map(|r| r.t_s),
            "complete": sim.is_finished(),
        },
        "units": {
            "time": "s",
            "angle": "deg",
            "force": "N",
            "moment": "N m",
            "activity": "force / F_cem (strength at the start of the step)",
        },
    })
}

/// The leaves of a JSON object as `(dotted.key, value)` pairs, in order:
/// strings as they are, numbers, booleans and null as JSON text, arrays as
/// JSON text (`model.coordinates: ["shoulder_flexion", ...]`).
pub fn flatten(value: &Value) -> Vec<(String, String)> {
    let mut out = Vec::new();
    fn walk(prefix: &str, v: &Value, out: &mut Vec<(String, String)>) {
        match v {
            Value::Object(map) => walk_map(prefix, map, out),
            Value::String(s) => out.push((prefix.to_string(), s.clone())),
            other => out.push((prefix.to_string(), other.to_string())),
        }
    }
    fn walk_map(prefix: &str, map: &Map<String, Value>, out: &mut Vec<(String, String)>) {
        for (k, v) in map {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            walk(&key, v, out);
        }
    }
    walk("", value, &mut out);
    out
}
