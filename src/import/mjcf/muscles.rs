//! MJCF tendons and actuators into muscles, joint equalities into couplings.
//!
//! Peak force: a `general` actuator with muscle gain takes gainprm[2]
//! (MyoSuite writes the force there); a `muscle` actuator takes `force`.
//! When the force is negative MuJoCo uses scale / acc0, acc0 being the
//! norm of M^-1 J^T at the reference pose; the import computes acc0 the same
//! way from our inverse dynamics ([`crate::import::muscle_acc0`]).

use super::bodies::{BodyOut, JointType};
use super::defaults::{class_of, Defaults};
use crate::import::common::wrap_index;
use crate::import::xml::{err_at, numbers_attr_between, parse_numbers, Elem, XmlFiles};
use crate::model::{
    Coupling, CouplingMode, ModelError, Muscle, PathPoint, PathWrap, ScalarFunction, Side,
    SidePoint, WrapObject, WrapShape,
};
use std::collections::{HashMap, HashSet};

enum TendonItem<'a> {
    Site(&'a str),
    Geom(&'a str, Option<&'a str>),
    Pulley,
}

/// MuJoCo's defaults of the muscle gain parameters (range, force, scale,
/// lmin, lmax, vmax, fpmax, fvmax).
const MUSCLE_GAIN_DEFAULT: [f64; 9] = [0.75, 1.05, -1.0, 200.0, 0.5, 1.6, 1.5, 1.3, 1.2];

/// Gain type and gain parameters of an actuator after class defaults.
///
/// Every number read is checked where it enters: `force="nan"` or a NaN in
/// `gainprm` is an error naming the actuator (and the class when the value
/// comes from a default), not a value dropped or a peak force shown as 0.
/// A NaN or infinite force leaves the static analysis no peak force to
/// use, so it is refused here, whatever MuJoCo's reader makes of the text.
fn actuator_gain(
    files: &XmlFiles,
    e: &Elem,
    item: &str,
    defaults: &Defaults,
    class: &str,
) -> Result<(String, Vec<f64>), ModelError> {
    let mut gaintype = "fixed".to_string();
    let mut gain = vec![1.0, 0.0, 0.0];
    let mut apply = |tag: &str, attrs: &[(String, String)], from: &str| -> Result<(), ModelError> {
        let get = |k: &str| -> Result<Option<Vec<f64>>, ModelError> {
            let Some(v) = attrs.iter().find(|(kk, _)| kk == k).map(|(_, v)| v) else {
                return Ok(None);
            };
            parse_numbers(v).map(Some).ok_or_else(|| {
                err_at(
                    files,
                    e,
                    item,
                    format!("{k}=\"{v}\"{from} is not a list of finite numbers"),
                )
            })
        };
        if tag == "muscle" {
            if gaintype != "muscle" {
                gaintype = "muscle".into();
                gain = MUSCLE_GAIN_DEFAULT.to_vec();
            }
            let keys = [
                "range", "force", "scale", "lmin", "lmax", "vmax", "fpmax", "fvmax",
            ];
            for (k, key) in keys.iter().enumerate() {
                if let Some(v) = get(key)? {
                    if *key == "range" {
                        for (slot, x) in gain.iter_mut().zip(v.iter().take(2)) {
                            *slot = *x;
                        }
                    } else if let (Some(x), Some(slot)) = (v.first(), gain.get_mut(k + 1)) {
                        if *x >= 0.0 || *key == "force" {
                            *slot = *x;
                        }
                    }
                }
            }
        } else if tag == "general" {
            if let Some((_, t)) = attrs.iter().find(|(k, _)| k == "gaintype") {
                gaintype = t.to_string();
            }
            if let Some(v) = get("gainprm")? {
                if gain.len() < v.len() {
                    gain.resize(v.len(), 0.0);
                }
                for (slot, x) in gain.iter_mut().zip(v) {
                    *slot = x;
                }
            }
        }
        Ok(())
    };
    for (tag, attrs, cls) in defaults.actuator_chain(class) {
        apply(&tag, &attrs, &format!(" (default of class '{cls}')"))?;
    }
    apply(&e.tag, &e.attrs, "")?;
    Ok((gaintype, gain))
}

/// A muscle actuator's minimum activation: the lower end of its `ctrlrange`
/// (the element's, else the nearest class default's) when the control is
/// limited (`ctrllimited` not "false") and that end is above 0. A muscle's
/// activation follows its control (`dyntype="muscle"`), so a control that
/// cannot fall below `c` keeps the activation at or above `c` once settled.
/// MyoSuite's muscles have `ctrlrange="0 1"`: minimum 0.
fn ctrl_minimum(
    files: &XmlFiles,
    e: &Elem,
    item: &str,
    defaults: &Defaults,
    class: &str,
) -> Result<f64, ModelError> {
    let mut range: Option<(String, String)> = None;
    let mut limited: Option<String> = None;
    for (_, attrs, cls) in defaults.actuator_chain(class) {
        for (k, v) in &attrs {
            match k.as_str() {
                "ctrlrange" => range = Some((v.clone(), format!(" (default of class '{cls}')"))),
                "ctrllimited" => limited = Some(v.clone()),
                _ => {}
            }
        }
    }
    if let Some(v) = e.attr("ctrlrange") {
        range = Some((v.to_string(), String::new()));
    }
    if let Some(v) = e.attr("ctrllimited") {
        limited = Some(v.to_string());
    }
    let Some((text, from)) = range else {
        return Ok(0.0);
    };
    if limited.as_deref() == Some("false") {
        return Ok(0.0);
    }
    let values = parse_numbers(&text)
        .filter(|v| v.len() == 2)
        .ok_or_else(|| {
            err_at(
                files,
                e,
                item,
                format!("ctrlrange=\"{text}\"{from} is not two finite numbers"),
            )
        })?;
    let lower = values[0].max(0.0);
    if lower >= 1.0 {
        return Err(err_at(
            files,
            e,
            item,
            format!(
                "ctrlrange=\"{text}\"{from}: a lower end of {lower} would keep the muscle's activation at or above 1 (a minimum activation must be below 1)"
            ),
        ));
    }
    Ok(lower)
}

/// A tendon's path in our segments, or what the fragments lack for it.
enum Traced {
    Path(Vec<PathPoint>, Vec<PathWrap>),
    Missing(String),
}

/// What a wrapping geom of a tendon gives: a wrap, nothing (a shape that
/// does not wrap; the path goes straight), or what the fragments lack.
enum GeomWrap {
    Wrap(PathWrap),
    Straight,
    Missing(String),
}

/// The spatial tendons by name (with their path elements) and the names of
/// the fixed tendons.
type Tendons<'a> = (
    HashMap<&'a str, (&'a Elem, Vec<TendonItem<'a>>)>,
    HashSet<&'a str>,
);

/// Build muscles from the actuators. Returns, per muscle added, the scale
/// when its force must come from scale / acc0.
pub fn build_muscles<'a>(
    out: &mut BodyOut,
    tendons: &[&'a Elem],
    actuators: &[&'a Elem],
) -> Result<Vec<(usize, f64)>, ModelError> {
    let (spatial, fixed) = read_tendons(out, tendons)?;
    let mut used_fixed = HashSet::new();
    let mut pending_acc0 = Vec::new();
    for section in actuators {
        for a in &section.children {
            let Some((muscle, acc0_scale)) =
                actuator_muscle(out, a, &spatial, &fixed, &mut used_fixed)?
            else {
                continue;
            };
            if let Some(scale) = acc0_scale {
                pending_acc0.push((out.model.muscles.len(), scale));
            }
            out.model.muscles.push(muscle);
        }
    }
    let unused_fixed = fixed.iter().filter(|f| !used_fixed.contains(*f)).count();
    if unused_fixed > 0 {
        out.report.note(format!(
            "{unused_fixed} fixed tendon(s) without a muscle ignored"
        ));
    }
    Ok(pending_acc0)
}

fn read_tendons<'a>(out: &mut BodyOut, tendons: &[&'a Elem]) -> Result<Tendons<'a>, ModelError> {
    let files = out.files;
    let mut spatial: HashMap<&str, (&Elem, Vec<TendonItem>)> = HashMap::new();
    let mut fixed: HashSet<&str> = HashSet::new();
    for t in tendons {
        for c in &t.children {
            match c.tag.as_str() {
                "spatial" => {
                    let name = c.attr("name").unwrap_or("");
                    let mut items = Vec::new();
                    for x in &c.children {
                        match x.tag.as_str() {
                            "site" => items.push(TendonItem::Site(x.attr("site").unwrap_or(""))),
                            "geom" => items.push(TendonItem::Geom(
                                x.attr("geom").unwrap_or(""),
                                x.attr("sidesite"),
                            )),
                            "pulley" => items.push(TendonItem::Pulley),
                            other => {
                                return Err(err_at(
                                    files,
                                    x,
                                    format!("tendon '{name}'"),
                                    format!("unknown path element <{other}>"),
                                ))
                            }
                        }
                    }
                    spatial.insert(name, (c, items));
                }
                "fixed" => {
                    fixed.insert(c.attr("name").unwrap_or("(unnamed)"));
                }
                other => out.report.unsupported(format!(
                    "<tendon><{other}> ({}:{})",
                    files.name(c.file),
                    c.line
                )),
            }
        }
    }
    Ok((spatial, fixed))
}

/// The muscle an actuator makes, with the scale when its force must come
/// from scale / acc0; `None` (reported) for an actuator that is no tendon
/// muscle or whose tendon cannot be traced.
fn actuator_muscle<'a>(
    out: &mut BodyOut,
    a: &'a Elem,
    spatial: &HashMap<&'a str, (&'a Elem, Vec<TendonItem<'a>>)>,
    fixed: &HashSet<&'a str>,
    used_fixed: &mut HashSet<&'a str>,
) -> Result<Option<(Muscle, Option<f64>)>, ModelError> {
    let files = out.files;
    let name = a
        .attr("name")
        .or_else(|| a.attr("tendon"))
        .unwrap_or("(unnamed)")
        .to_string();
    let item = format!("actuator '{name}'");
    if a.tag != "general" && a.tag != "muscle" {
        out.report.unsupported(format!(
            "actuator '{name}': <{}> is not a muscle; left out",
            a.tag
        ));
        return Ok(None);
    }
    let class = class_of(a, "main");
    let (gaintype, gain) = actuator_gain(files, a, &item, out.defaults, class)?;
    let min_activation = ctrl_minimum(files, a, &item, out.defaults, class)?;
    if gaintype != "muscle" {
        out.report.unsupported(format!(
            "actuator '{name}': gaintype '{gaintype}' is not a muscle; left out"
        ));
        return Ok(None);
    }
    let Some(tname) = a.attr("tendon") else {
        let what = ["joint", "site", "body", "jointinparent", "cranksite"]
            .iter()
            .find(|k| a.attr(k).is_some())
            .unwrap_or(&"no");
        out.report.unsupported(format!(
            "actuator '{name}': {what} transmission (only tendon muscles are imported); left out"
        ));
        return Ok(None);
    };
    if fixed.contains(&tname) {
        used_fixed.insert(tname);
        out.report.unsupported(format!(
            "actuator '{name}': fixed tendon '{tname}' (only spatial tendons are imported); left out"
        ));
        return Ok(None);
    }
    let Some((telem, titems)) = spatial.get(tname) else {
        return Err(err_at(files, a, item, format!("unknown tendon '{tname}'")));
    };
    if titems.iter().any(|t| matches!(t, TendonItem::Pulley)) {
        out.report.unsupported(format!(
            "tendon '{tname}' of actuator '{name}': pulleys (branching tendons); left out"
        ));
        return Ok(None);
    }
    let (path, wraps) = match trace_tendon(out, tname, telem, titems)? {
        Traced::Path(path, wraps) => (path, wraps),
        Traced::Missing(what) => {
            out.report.unsupported(format!(
                "muscle '{name}': tendon '{tname}' ({}:{}) uses {what}, which the fragments do not define; left out (a manifest can add the body that holds it)",
                files.name(telem.file),
                telem.line
            ));
            return Ok(None);
        }
    };
    let force = gain.get(2).copied().unwrap_or(-1.0);
    if a.tag == "general" {
        let bias = a.attr("biasprm").and_then(parse_numbers);
        if let (Some(b), Some(g)) = (bias, a.attr("gainprm").and_then(parse_numbers)) {
            if b != g {
                out.report.note(format!(
                    "muscle '{name}': gainprm differs from biasprm; F0 = gainprm[2] = {} N (biasprm[2] = {} N)",
                    g.get(2).copied().unwrap_or(f64::NAN),
                    b.get(2).copied().unwrap_or(f64::NAN)
                ));
            }
        }
    }
    let acc0_scale = (force < 0.0).then(|| gain.get(3).copied().unwrap_or(200.0));
    let muscle = Muscle {
        name,
        side: Side::Midline,
        region: String::new(),
        endurance_joint: None,
        strength_n: force.max(0.0),
        fatigue_rate_per_percent: None,
        min_activation,
        path,
        wraps,
    };
    Ok(Some((muscle, acc0_scale)))
}

/// A tendon's sites as path points and its wrapping geoms as wraps (added
/// to the model's wrapping surfaces).
fn trace_tendon(
    out: &mut BodyOut,
    tname: &str,
    telem: &Elem,
    titems: &[TendonItem],
) -> Result<Traced, ModelError> {
    let mut path: Vec<PathPoint> = Vec::new();
    let mut wraps: Vec<PathWrap> = Vec::new();
    let titem = format!("tendon '{tname}'");
    for (k, t) in titems.iter().enumerate() {
        match t {
            TendonItem::Site(s) => {
                let Some(site) = out.sites.get(*s) else {
                    return Ok(Traced::Missing(format!("site '{s}'")));
                };
                path.push(PathPoint::fixed(site.segment, site.frame.pos));
            }
            TendonItem::Geom(g, side) => {
                let next_is_site = matches!(titems.get(k + 1), Some(TendonItem::Site(_)));
                if path.is_empty() || !next_is_site {
                    return Err(err_at(
                        out.files,
                        telem,
                        &titem,
                        format!("wrapping geom '{g}' must lie between two sites"),
                    ));
                }
                match geom_wrap(out, tname, telem, g, *side, path.len() - 1)? {
                    GeomWrap::Wrap(w) => wraps.push(w),
                    GeomWrap::Straight => {}
                    GeomWrap::Missing(what) => return Ok(Traced::Missing(what)),
                }
            }
            TendonItem::Pulley => {}
        }
    }
    Ok(Traced::Path(path, wraps))
}

/// The wrap of tendon `tname` over geom `g` after path point `after_point`
/// (the wrapping surface added to the model).
fn geom_wrap(
    out: &mut BodyOut,
    tname: &str,
    telem: &Elem,
    g: &str,
    side: Option<&str>,
    after_point: usize,
) -> Result<GeomWrap, ModelError> {
    let Some(geom) = out.geoms.get(g) else {
        return Ok(GeomWrap::Missing(format!("wrapping geom '{g}'")));
    };
    let shape = match geom.kind.as_str() {
        "sphere" => WrapShape::Sphere,
        "cylinder" => WrapShape::Cylinder,
        other => {
            out.report.unsupported(format!(
                "tendon '{tname}': wrapping over {other} geom '{g}' (only spheres and cylinders wrap); the path goes straight"
            ));
            return Ok(GeomWrap::Straight);
        }
    };
    let radius = geom.size.first().copied().unwrap_or(0.0);
    if radius.is_nan() || radius <= 0.0 {
        return Err(err_at(
            out.files,
            telem,
            format!("tendon '{tname}'"),
            format!("wrapping geom '{g}' has no positive radius"),
        ));
    }
    let w = WrapObject {
        name: g.to_string(),
        segment: geom.segment,
        shape,
        position_m: geom.frame.pos,
        axis: geom.frame.rot * glam::DVec3::Z,
        radius_m: radius,
        length_m: match shape {
            WrapShape::Cylinder => geom.size.get(1).map(|h| 2.0 * h).filter(|l| *l > 0.0),
            WrapShape::Sphere => None,
        },
    };
    let wrap = wrap_index(out.model, w);
    let side = match side {
        None => None,
        Some(sname) => {
            let Some(site) = out.sites.get(sname) else {
                return Ok(GeomWrap::Missing(format!("side site '{sname}'")));
            };
            Some(SidePoint {
                segment: site.segment,
                position_m: site.frame.pos,
            })
        }
    };
    Ok(GeomWrap::Wrap(PathWrap {
        after_point,
        wrap,
        side,
    }))
}

/// Joint equalities into couplings (two joints) and locks (one joint);
/// other equality types are reported.
pub fn apply_equalities(
    out: &mut BodyOut,
    sections: &[&Elem],
    mode: CouplingMode,
) -> Result<(), ModelError> {
    for section in sections {
        for e in &section.children {
            apply_equality(out, e, mode)?;
        }
    }
    Ok(())
}

/// One equality: a lock or a coupling, or reported and ignored.
fn apply_equality(out: &mut BodyOut, e: &Elem, mode: CouplingMode) -> Result<(), ModelError> {
    let files = out.files;
    let name = e.attr("name").unwrap_or("(unnamed)").to_string();
    if e.tag != "joint" {
        out.report.unsupported(format!(
            "equality '{name}': <{}> constraints (only joint equalities are imported)",
            e.tag
        ));
        return Ok(());
    }
    let item = format!("equality '{name}'");
    if e.attr("active") == Some("false") {
        out.report.note(format!("{item} is inactive; ignored"));
        return Ok(());
    }
    let poly = match e.attr("polycoef") {
        // MuJoCo reads up to 5 coefficients (missing ones are 0).
        Some(v) => numbers_attr_between(files, e, &item, "polycoef", v, 1, 5)?,
        None => vec![0.0, 1.0, 0.0, 0.0, 0.0],
    };
    let j1 = e
        .attr("joint1")
        .ok_or_else(|| err_at(files, e, &item, "needs joint1"))?;
    let follower = out
        .joints
        .get(j1)
        .ok_or_else(|| err_at(files, e, &item, format!("unknown joint '{j1}'")))?
        .clone();
    if follower.kind == JointType::Ball {
        out.report
            .unsupported(format!("{item}: ball joint '{j1}' in an equality; ignored"));
        return Ok(());
    }
    let fc = follower.coordinate;
    if out.model.coordinates[fc].coupling.is_some() || out.model.coordinates[fc].locked {
        out.report.unsupported(format!(
            "{item}: joint '{j1}' is already coupled or locked; this equality is ignored"
        ));
        return Ok(());
    }
    match e.attr("joint2") {
        None => {
            let c = &mut out.model.coordinates[fc];
            c.locked = true;
            c.default_rad = poly.first().copied().unwrap_or(0.0);
        }
        Some(j2) => {
            let coupled = Coupled {
                e,
                item: &item,
                j1,
                j2,
                follower: fc,
            };
            couple(out, &coupled, poly, mode)?;
        }
    }
    Ok(())
}

/// The joints of a two-joint equality.
struct Coupled<'a> {
    e: &'a Elem,
    item: &'a str,
    j1: &'a str,
    j2: &'a str,
    /// The coordinate of `j1`.
    follower: usize,
}

/// Couple `j1` to `j2` by the polynomial `poly` (chained couplings and
/// ball joints reported and ignored).
fn couple(
    out: &mut BodyOut,
    c: &Coupled,
    poly: Vec<f64>,
    mode: CouplingMode,
) -> Result<(), ModelError> {
    let (files, e, item, j1, j2, fc) = (out.files, c.e, c.item, c.j1, c.j2, c.follower);
    let driver = out
        .joints
        .get(j2)
        .ok_or_else(|| err_at(files, e, item, format!("unknown joint '{j2}'")))?
        .clone();
    if driver.kind == JointType::Ball {
        out.report
            .unsupported(format!("{item}: ball joint '{j2}' in an equality; ignored"));
        return Ok(());
    }
    let dc = driver.coordinate;
    if dc == fc {
        return Err(err_at(
            files,
            e,
            item,
            "a joint cannot be coupled to itself",
        ));
    }
    if out.model.coordinates[dc].coupling.is_some() {
        out.report.unsupported(format!(
            "{item}: driver '{j2}' is itself coupled (chained couplings); ignored"
        ));
        return Ok(());
    }
    if out
        .model
        .coordinates
        .iter()
        .any(|c| c.coupling.as_ref().is_some_and(|k| k.driver == fc))
    {
        out.report.unsupported(format!(
            "{item}: joint '{j1}' drives other joints (chained couplings); ignored"
        ));
        return Ok(());
    }
    let mut coefficients = poly;
    while coefficients.len() > 2 && coefficients.last() == Some(&0.0) {
        coefficients.pop();
    }
    out.model.coordinates[fc].coupling = Some(Coupling {
        driver: dc,
        function: ScalarFunction::Polynomial(coefficients),
        mode,
    });
    Ok(())
}
