//! Writing a [`Model`] in our TOML format (version 2), e.g. to convert an
//! imported MJCF or OpenSim model. Written by hand rather than through serde
//! so the file reads like the hand-made ones (one inline table per path
//! point) and numbers round-trip exactly (quaternions instead of Euler
//! angles, shortest round-trip float formatting).

use super::error::ModelError;
use super::types::*;
use glam::{DQuat, DVec3};
use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

/// Options of [`model_to_toml`].
#[derive(Debug, Clone, Default)]
pub struct WriteOptions {
    /// Comment lines put at the top of the file (without the `#`).
    pub header: Vec<String>,
    /// Directory the file will live in: mesh paths are written relative to
    /// it. `None` keeps them as they are.
    pub base_dir: Option<PathBuf>,
}

fn num(v: f64) -> String {
    // Debug formatting is the shortest string that reads back to the same
    // f64 and always has a '.' or an exponent, as TOML floats need.
    if v == 0.0 {
        "0.0".into()
    } else {
        format!("{v:?}")
    }
}

fn vec3(v: DVec3) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

fn quat(q: DQuat) -> String {
    format!("[{}, {}, {}, {}]", num(q.w), num(q.x), num(q.y), num(q.z))
}

fn nums(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| num(x)).collect();
    format!("[{}]", parts.join(", "))
}

fn string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

fn enum_name<T: serde::Serialize>(v: &T) -> String {
    match toml::Value::try_from(v) {
        Ok(toml::Value::String(s)) => string(&s),
        _ => string("?"),
    }
}

fn function_keys(f: &ScalarFunction) -> String {
    match f {
        ScalarFunction::Polynomial(c) => format!("polynomial = {}", nums(c)),
        ScalarFunction::Spline(s) => format!(
            "spline = {{ x = {}, y = {}, ends = {} }}",
            nums(&s.x),
            nums(&s.y),
            string(match s.ends {
                SplineEnds::Natural => "natural",
                SplineEnds::Fmm => "fmm",
            })
        ),
        ScalarFunction::PiecewiseLinear { x, y } => {
            format!("piecewise_linear = {{ x = {}, y = {} }}", nums(x), nums(y))
        }
    }
}

/// `path` relative to `base` when both are absolute (or both relative).
fn relative_to(path: &Path, base: &Path) -> PathBuf {
    let p: Vec<Component> = path.components().collect();
    let b: Vec<Component> = base.components().collect();
    let common = p.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 && path.is_absolute() != base.is_absolute() {
        return path.to_path_buf();
    }
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &p[common..] {
        out.push(c.as_os_str());
    }
    out
}

fn write_visual(out: &mut String, v: &Visual, base: Option<&Path>) {
    let _ = write!(out, "{{ shape = {}", enum_name(&v.shape));
    if let Some(p) = v.start_m {
        let _ = write!(out, ", start_m = {}", vec3(p));
    }
    if let Some(p) = v.end_m {
        let _ = write!(out, ", end_m = {}", vec3(p));
    }
    if let Some(r) = v.radius_m {
        let _ = write!(out, ", radius_m = {}", num(r));
    }
    if let Some(m) = &v.mesh {
        let m = match base {
            Some(b) => relative_to(m, b),
            None => m.clone(),
        };
        // Forward slashes read on every platform.
        let text = m.to_string_lossy().replace('\\', "/");
        let _ = write!(out, ", mesh = {}", string(&text));
    }
    if v.mesh_position_m != DVec3::ZERO {
        let _ = write!(out, ", mesh_position_m = {}", vec3(v.mesh_position_m));
    }
    if v.mesh_rotation != DQuat::IDENTITY {
        let _ = write!(out, ", mesh_quat = {}", quat(v.mesh_rotation));
    }
    if v.mesh_scale != DVec3::ONE {
        let _ = write!(out, ", mesh_scale = {}", vec3(v.mesh_scale));
    }
    out.push_str(" }");
}

/// The model as TOML text in our format.
pub fn model_to_toml(model: &Model, options: &WriteOptions) -> String {
    let base = options.base_dir.as_deref();
    let mut out = String::new();
    for line in &options.header {
        if line.is_empty() {
            out.push_str("#\n");
        } else {
            let _ = writeln!(out, "# {line}");
        }
    }
    if !options.header.is_empty() {
        out.push('\n');
    }
    let _ = writeln!(out, "format_version = {}", super::file::FORMAT_VERSION);
    let _ = writeln!(out, "name = {}", string(&model.name));
    if !model.description.is_empty() {
        let _ = writeln!(out, "description = {}", string(&model.description));
    }
    if !model.sources.is_empty() {
        let items: Vec<String> = model.sources.iter().map(|s| string(s)).collect();
        let _ = writeln!(out, "sources = [\n  {},\n]", items.join(",\n  "));
    }
    if let Some(l) = &model.license {
        let _ = writeln!(out, "license = {}", string(l));
    }
    let _ = writeln!(out, "gravity_m_s2 = {}", vec3(model.gravity_m_s2));
    if model.up != DVec3::Y || model.anterior != DVec3::X {
        let _ = writeln!(out, "up = {}", vec3(model.up));
        let _ = writeln!(out, "anterior = {}", vec3(model.anterior));
    }
    let _ = writeln!(out, "coupling_mode = \"driver\"");
    let r = &model.reference;
    let _ = writeln!(
        out,
        "\n[reference]\nheight_m = {}\nmass_kg = {}\nother_fraction = {}\nfat_fraction = {}",
        num(r.height_m),
        num(r.mass_kg),
        num(r.other_fraction),
        num(r.fat_fraction)
    );

    for c in &model.coordinates {
        let _ = writeln!(out, "\n[[coordinates]]\nname = {}", string(&c.name));
        let (unit, conv): (&str, fn(f64) -> f64) = match c.kind {
            CoordinateKind::Rotational => ("deg", f64::to_degrees),
            CoordinateKind::Translational => {
                let _ = writeln!(out, "kind = \"translational\"");
                ("m", |v| v)
            }
        };
        let mut default = conv(c.default_rad);
        if let Some((lo, hi)) = c.range_rad {
            let (lo, hi) = (conv(lo), conv(hi));
            default = default.clamp(lo, hi);
            let _ = writeln!(out, "range_{unit} = {}", nums(&[lo, hi]));
        }
        let _ = writeln!(out, "default_{unit} = {}", num(default));
        if c.locked {
            let _ = writeln!(out, "locked = true");
        }
        if let Some(k) = &c.coupling {
            let driver = model
                .coordinates
                .get(k.driver)
                .map_or("?", |d| d.name.as_str());
            let _ = writeln!(
                out,
                "coupling = {{ driver = {}, {}, mode = {} }}",
                string(driver),
                function_keys(&k.function),
                enum_name(&k.mode)
            );
        }
    }

    for s in model.segments.iter().skip(1) {
        let parent = s
            .parent
            .and_then(|p| model.segments.get(p))
            .map_or("ground", |p| p.name.as_str());
        let _ = writeln!(
            out,
            "\n[[segments]]\nname = {}\nparent = {}\nmass_kg = {}\ncom_m = {}",
            string(&s.name),
            string(parent),
            num(s.mass_kg),
            vec3(s.com_m)
        );
        let i = s.inertia_kg_m2;
        let _ = writeln!(
            out,
            "inertia_kg_m2 = {}\nlength_m = {}\nlong_axis = {}",
            nums(&[i.x_axis.x, i.y_axis.y, i.z_axis.z, i.y_axis.x, i.z_axis.x, i.z_axis.y]),
            num(s.length_m),
            enum_name(&s.long_axis)
        );
        if let Some(g) = s.length_group {
            let _ = writeln!(out, "length_group = {}", enum_name(&g));
        }
        let j = &s.joint;
        let _ = write!(
            out,
            "joint = {{ type = {}, position_in_parent_m = {}",
            enum_name(&j.kind),
            vec3(j.position_in_parent_m)
        );
        if j.orientation_in_parent != DQuat::IDENTITY {
            let _ = write!(
                out,
                ", orientation_in_parent_quat = {}",
                quat(j.orientation_in_parent)
            );
        }
        if !j.axes.is_empty() {
            let names: Vec<String> = j
                .axes
                .iter()
                .map(|(c, _)| string(model.coordinates.get(*c).map_or("?", |c| c.name.as_str())))
                .collect();
            let axes: Vec<String> = j.axes.iter().map(|(_, a)| vec3(*a)).collect();
            let _ = write!(
                out,
                ", coordinates = [{}], axes = [{}]",
                names.join(", "),
                axes.join(", ")
            );
        }
        out.push_str(" }\n");
        if let Some(v) = &s.visual {
            out.push_str("visual = ");
            write_visual(&mut out, v, base);
            out.push('\n');
        }
        if !s.more_visuals.is_empty() {
            out.push_str("more_visuals = [\n");
            for v in &s.more_visuals {
                out.push_str("  ");
                write_visual(&mut out, v, base);
                out.push_str(",\n");
            }
            out.push_str("]\n");
        }
    }

    for n in &model.nodes {
        let _ = writeln!(
            out,
            "\n[[nodes]]\nname = {}\nsegment = {}\nposition_m = {}",
            string(&n.name),
            string(segment_name(model, n.segment)),
            vec3(n.position_m)
        );
    }

    for w in &model.wraps {
        let _ = writeln!(
            out,
            "\n[[wraps]]\nname = {}\nsegment = {}\nshape = {}\nposition_m = {}\nradius_m = {}",
            string(&w.name),
            string(segment_name(model, w.segment)),
            enum_name(&w.shape),
            vec3(w.position_m),
            num(w.radius_m)
        );
        if w.shape == WrapShape::Cylinder {
            let _ = writeln!(out, "axis = {}", vec3(w.axis));
        }
        if let Some(l) = w.length_m {
            let _ = writeln!(out, "length_m = {}", num(l));
        }
    }

    for m in &model.muscles {
        let _ = writeln!(
            out,
            "\n[[muscles]]\nname = {}\nside = {}\nregion = {}",
            string(&m.name),
            enum_name(&m.side),
            string(&m.region)
        );
        if let Some(j) = &m.endurance_joint {
            let _ = writeln!(out, "endurance_joint = {}", string(j));
        }
        let _ = writeln!(out, "f0_n = {}", num(m.strength_n));
        if let Some(a) = m.fatigue_rate_per_percent {
            let _ = writeln!(out, "fatigue_rate_per_percent = {}", num(a));
        }
        if m.min_activation != 0.0 {
            let _ = writeln!(out, "min_activation = {}", num(m.min_activation));
        }
        out.push_str("path = [\n");
        for (k, p) in m.path.iter().enumerate() {
            let _ = write!(
                out,
                "  {{ segment = {}, position_m = {}",
                string(segment_name(model, p.segment)),
                vec3(p.position_m)
            );
            if let Some(a) = &p.active {
                let coord = model.coordinates.get(a.coordinate);
                let (key, lo, hi) = match coord.map(|c| c.kind) {
                    Some(CoordinateKind::Translational) => ("range_m", a.min, a.max),
                    _ => ("range_deg", a.min.to_degrees(), a.max.to_degrees()),
                };
                let _ = write!(
                    out,
                    ", active = {{ coordinate = {}, {key} = {} }}",
                    string(coord.map_or("?", |c| c.name.as_str())),
                    nums(&[lo, hi])
                );
            }
            if let Some(mv) = &p.moving {
                let parts: Vec<String> = ["x", "y", "z"]
                    .iter()
                    .zip(&mv.components)
                    .filter_map(|(axis, comp)| {
                        comp.as_ref().map(|(c, f)| {
                            format!(
                                "{axis} = {{ coordinate = {}, {} }}",
                                string(model.coordinates.get(*c).map_or("?", |c| c.name.as_str())),
                                function_keys(f)
                            )
                        })
                    })
                    .collect();
                let _ = write!(out, ", moving = {{ {} }}", parts.join(", "));
            }
            out.push_str(" },\n");
            if let Some(pw) = m.wraps.iter().find(|w| w.after_point == k) {
                let name = model.wraps.get(pw.wrap).map_or("?", |w| w.name.as_str());
                let _ = write!(out, "  {{ wrap = {}", string(name));
                if let Some(s) = &pw.side {
                    let _ = write!(
                        out,
                        ", side_segment = {}, side_m = {}",
                        string(segment_name(model, s.segment)),
                        vec3(s.position_m)
                    );
                }
                out.push_str(" },\n");
            }
        }
        out.push_str("]\n");
    }

    for l in &model.default_loads {
        let node = model.nodes.get(l.node).map_or("?", |n| n.name.as_str());
        let _ = writeln!(
            out,
            "\n[[default_loads]]\nnode = {}\nforce_n = {}\ntorque_n_m = {}\nframe = {}",
            string(node),
            vec3(l.force_n),
            vec3(l.torque_n_m),
            enum_name(&l.frame)
        );
    }
    if let Some(p) = &model.default_protocol {
        write_default_protocol(&mut out, p);
    }
    out
}

fn write_default_protocol(out: &mut String, p: &DefaultProtocol) {
    let supported: Vec<String> = p.supported.iter().map(|s| string(s)).collect();
    let _ = writeln!(
        out,
        "\n[default_protocol]\ncoordinate = {}\nnode = {}\nresist = {}\nangle_deg = {}\nload_percent = {}\nsupported = [{}]\nduration_s = {}",
        string(&p.coordinate),
        string(&p.node),
        string(p.resist.name()),
        num(p.angle_deg),
        num(p.load_percent),
        supported.join(", "),
        num(p.duration_s)
    );
    if let Some(t) = &p.trial {
        let _ = writeln!(out, "trial = {}", string(t));
    }
}

fn segment_name(model: &Model, i: usize) -> &str {
    model.segments.get(i).map_or("?", |s| s.name.as_str())
}

/// Write the model to `path` atomically (a temporary file in the same
/// folder, then a rename), mesh paths relative to the file's folder; text
/// that would not read back as a model is an error and replaces nothing.
pub fn write_model_file(model: &Model, path: &Path, header: &[String]) -> Result<(), ModelError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let base = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    let text = model_to_toml(
        model,
        &WriteOptions {
            header: header.to_vec(),
            base_dir: Some(base),
        },
    );
    let io = |source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    };
    // The text must read back as a model before it replaces anything.
    super::parse_model(&text, &path.display().to_string())?;
    crate::atomic::write_bytes_atomically(path, text.as_bytes()).map_err(io)
}
