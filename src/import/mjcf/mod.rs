//! MuJoCo MJCF import: the subset musculoskeletal models use.
//!
//! Read: `mujoco` files with `include`s, `mujocoinclude` fragments (a folder
//! of them, or those a manifest lists), `compiler` (angle, eulerseq,
//! meshdir, boundmass, boundinertia), `option` gravity, `default` classes
//! with inheritance and `childclass`, mesh assets, bodies (pos, quat, euler,
//! axisangle, xyaxes, zaxis), inertials (mass, pos, orientation,
//! diaginertia, fullinertia), hinge / slide / ball joints with ranges and
//! `ref`, sites, geoms (sphere and cylinder wrapping surfaces, meshes as
//! render geometry), spatial tendons through sites and wrapping geoms with
//! side sites, `general` (muscle gain) and `muscle` actuators on tendons,
//! joint equalities (couplings and locks). Everything else is reported.

mod bodies;
mod compiler;
mod defaults;
mod manifest;
mod muscles;

use super::common::{add_nodes, finish_model};
use super::frame::Frame;
use super::license;
use super::xml::{err_at, numbers_attr, parse_tree, read_tree, vec3_of, Elem, XmlFiles};
use super::{ImportOptions, ImportReport, Imported};
use crate::model::{Model, ModelError, GROUND};
use bodies::BodyOut;
use compiler::settings_from;
use defaults::Defaults;
use glam::DVec3;
use manifest::{folder_files, read_manifest, Manifest};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Top-level elements read; anything else is reported.
const KNOWN_TOP: &[&str] = &[
    "compiler",
    "option",
    "default",
    "asset",
    "worldbody",
    "body",
    "tendon",
    "actuator",
    "equality",
];

/// Top-level elements that only matter for simulation or display: noted, not
/// reported as unsupported model content.
const IGNORED_TOP: &[&str] = &["size", "visual", "statistic", "contact"];

pub fn import_mjcf(path: &Path, options: &ImportOptions) -> Result<Imported, ModelError> {
    let lower = path.to_string_lossy().to_ascii_lowercase();
    let (files, manifest, model_dir) = if path.is_dir() {
        let inner = std::fs::read_dir(path)
            .ok()
            .into_iter()
            .flatten()
            .filter_map(Result::ok)
            .map(|e| e.path())
            .find(|p| {
                p.to_string_lossy()
                    .to_ascii_lowercase()
                    .ends_with(".mjcf.toml")
            });
        match inner {
            Some(m) => {
                let m = read_manifest(&m)?;
                (m.files.clone(), Some(m), path.to_path_buf())
            }
            None => (folder_files(path)?, None, path.to_path_buf()),
        }
    } else if lower.ends_with(".mjcf.toml") {
        let m = read_manifest(path)?;
        let dir = m
            .files
            .first()
            .and_then(|f| f.parent())
            .map(Path::to_path_buf)
            .unwrap_or_default();
        (m.files.clone(), Some(m), dir)
    } else {
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        (vec![path.to_path_buf()], None, dir)
    };
    let mut xfiles = XmlFiles::default();
    let mut missing = Vec::new();
    let mut trees = Vec::with_capacity(files.len());
    for f in &files {
        let dir = f.parent().map(Path::to_path_buf).unwrap_or_default();
        trees.push(read_tree(f, &mut xfiles, Some(&dir), &mut missing)?);
    }
    let default_name = path
        .file_stem()
        .map(|s| s.to_string_lossy().trim_end_matches(".mjcf").to_string())
        .unwrap_or_else(|| "mjcf".into());
    build(
        trees,
        xfiles,
        missing,
        &model_dir,
        &default_name,
        manifest.as_ref(),
        options,
        path,
    )
}

/// Import the model a manifest given as text describes (`name` names it in
/// messages; the paths it lists are relative to `dir`).
pub fn import_mjcf_manifest_text(
    text: &str,
    name: &Path,
    dir: &Path,
    options: &ImportOptions,
) -> Result<Imported, ModelError> {
    let m = manifest::parse_manifest(text, name, dir)?;
    let mut xfiles = XmlFiles::default();
    let mut missing = Vec::new();
    let mut trees = Vec::with_capacity(m.files.len());
    for f in &m.files {
        let fdir = f.parent().map(Path::to_path_buf).unwrap_or_default();
        trees.push(read_tree(f, &mut xfiles, Some(&fdir), &mut missing)?);
    }
    let model_dir = m
        .files
        .first()
        .and_then(|f| f.parent())
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let stem = m.name.clone().unwrap_or_else(|| "mjcf".into());
    build(
        trees,
        xfiles,
        missing,
        &model_dir,
        &stem,
        Some(&m),
        options,
        name,
    )
}

pub fn import_mjcf_text(
    text: &str,
    name: &Path,
    options: &ImportOptions,
) -> Result<Imported, ModelError> {
    let mut xfiles = XmlFiles::default();
    let mut missing = Vec::new();
    let dir = name.parent().map(Path::to_path_buf).unwrap_or_default();
    let tree = parse_tree(text, name, &mut xfiles, Some(&dir), &mut missing, 0)?;
    let stem = name
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "mjcf".into());
    build(
        vec![tree],
        xfiles,
        missing,
        &dir,
        &stem,
        None,
        options,
        name,
    )
}

/// The chain of bodies from a root to the body named `name` (inclusive).
fn find_body<'a>(e: &'a Elem, name: &str, chain: &mut Vec<&'a Elem>) -> bool {
    for c in &e.children {
        if c.tag == "body" || c.tag == "worldbody" {
            if c.tag == "body" {
                chain.push(c);
                if c.attr("name") == Some(name) {
                    return true;
                }
            }
            if find_body(c, name, chain) {
                return true;
            }
            if c.tag == "body" {
                chain.pop();
            }
        }
    }
    false
}

/// Geoms that are neither meshes nor used as wrapping surfaces.
fn count_plain_geoms(e: &Elem, used: &std::collections::HashSet<&str>) -> usize {
    e.children
        .iter()
        .map(|c| {
            let own = usize::from(
                c.tag == "geom"
                    && c.attr("mesh").is_none()
                    && !c.attr("name").is_some_and(|n| used.contains(n)),
            );
            own + count_plain_geoms(c, used)
        })
        .sum()
}

/// Name of the first body of the documents (the root of the model tree).
fn first_body_name(trees: &[Elem]) -> Option<String> {
    trees
        .iter()
        .flat_map(|t| t.children.iter())
        .find_map(|c| match c.tag.as_str() {
            "body" => c.attr("name").map(str::to_string),
            "worldbody" => c
                .children
                .iter()
                .find(|w| w.tag == "body")
                .and_then(|w| w.attr("name"))
                .map(str::to_string),
            _ => None,
        })
}

/// Every named site as a load node of the same name (sites are where
/// MuJoCo models put their markers and attachment points), in name order;
/// a name a node has already (from the import options) keeps that node.
fn add_site_nodes(
    model: &mut Model,
    sites: &HashMap<String, bodies::SiteInfo>,
    report: &mut ImportReport,
) {
    let mut names: Vec<&String> = sites.keys().collect();
    names.sort();
    let before = model.nodes.len();
    for name in names {
        if model.node_index(name).is_some() {
            continue;
        }
        let s = &sites[name];
        model.nodes.push(crate::model::Node {
            name: name.clone(),
            segment: s.segment,
            position_m: s.frame.pos,
        });
    }
    let added = model.nodes.len() - before;
    if added > 0 {
        report.note(format!(
            "{added} site(s) became load nodes of the same name (`--node SITE`)"
        ));
    }
}

/// The front of an imported MuJoCo model. MyoSuite's root bodies (MyoTorso's
/// `sacrum`, MyoArm's thorax `chest_r`) carry OpenSim's axes (x anterior,
/// y up, z right) turned into MuJoCo's Z-up world by their `euler` (the
/// sacrum's `1.5708 -1.5708 0` puts anterior on world -Y): where the root
/// body's y axis points up, its x axis is the front. Otherwise the front is
/// the first world axis at right angles to up (+X for Z-up models, the
/// direction MuJoCo's own humanoid faces).
fn anterior_of(model: &Model, root: Option<(usize, Frame)>) -> DVec3 {
    let hint = root.and_then(|(segment, seg_from_body)| {
        let q = model.default_coordinates();
        let pose = crate::model::Pose::new(model, &q).ok()?;
        let world = pose.world_from_segment.get(segment)?;
        let rot = glam::DQuat::from_mat3(&world.matrix3) * seg_from_body.rot;
        let (y, x) = (rot * DVec3::Y, rot * DVec3::X);
        (y.dot(model.up) > 0.9).then_some(x)
    });
    crate::model::anterior_for(model.up, hint)
}

#[allow(clippy::too_many_arguments)]
fn build(
    trees: Vec<Elem>,
    mut xfiles: XmlFiles,
    missing_includes: Vec<(String, usize, String)>,
    model_dir: &Path,
    default_name: &str,
    manifest: Option<&Manifest>,
    options: &ImportOptions,
    source: &Path,
) -> Result<Imported, ModelError> {
    let mut report = ImportReport::default();
    check_roots(&trees, &xfiles)?;
    for (file, line, inc) in &missing_includes {
        report.unsupported(format!(
            "include '{inc}' ({file}:{line}): file not found; its content is missing"
        ));
    }
    let complete = trees.iter().any(|t| t.tag == "mujoco");
    let top = |tag: &str| -> Vec<&Elem> {
        trees
            .iter()
            .flat_map(|t| t.children.iter())
            .filter(|c| c.tag == tag)
            .collect()
    };
    let fragment_angle = manifest
        .and_then(|m| m.angle)
        .unwrap_or(options.fragment_angle);
    let settings = settings_from(
        &top("compiler"),
        &xfiles,
        model_dir,
        fragment_angle,
        complete,
        &mut report,
    )?;
    let base = manifest.and_then(|m| m.base.as_ref());
    let (base_tree, mut defaults) = read_base(base, &mut xfiles, &mut report)?;
    for d in top("default") {
        defaults.add(d);
    }
    let meshes = read_meshes(&top("asset"), &xfiles, &mut report)?;
    let gravity = read_gravity(&top("option"), &xfiles)?;
    let name = model_name(manifest, &trees, default_name);
    let mut model = empty_model(name, source, gravity);
    let root_body = base
        .map(|b| b.body.clone())
        .or_else(|| first_body_name(&trees));
    let (pending, armature, root_frame) = {
        let mut out = BodyOut {
            model: &mut model,
            report: &mut report,
            files: &xfiles,
            defaults: &defaults,
            settings: &settings,
            meshes: &meshes,
            sites: HashMap::new(),
            geoms: HashMap::new(),
            joints: HashMap::new(),
            bodies: HashMap::new(),
            armature: Vec::new(),
            without_inertial: Vec::new(),
            mesh_fallback: None,
            missing_meshes: Vec::new(),
            unnamed: 0,
        };
        let attach = match (base, base_tree.as_ref()) {
            (Some(base), Some(tree)) => walk_base(&mut out, base, tree)?,
            _ => (GROUND, Frame::IDENTITY),
        };
        walk_trees(&mut out, &trees, attach)?;
        let pending = muscles::build_muscles(&mut out, &top("tendon"), &top("actuator"))?;
        muscles::apply_equalities(&mut out, &top("equality"), options.coupling_mode)?;
        note_bodies(&mut out);
        let specs = options.nodes.clone();
        let bodies = out.bodies.clone();
        let locate = move |b: &str| bodies.get(b).map(|(s, f)| (*s, f.pos, f.rot));
        add_nodes(out.model, &specs, &locate, out.report);
        add_site_nodes(out.model, &out.sites, out.report);
        let root_frame = root_body.as_ref().and_then(|b| out.bodies.get(b)).copied();
        (pending, out.armature, root_frame)
    };
    model.anterior = anterior_of(&model, root_frame);
    check_muscle_names(&model, source)?;
    muscle_forces_from_acc0(&mut model, &pending, &armature, &mut report)?;
    note_model(&model, &trees, base_tree.as_ref(), &mut report);
    finish_model(&mut model, options, &mut report);
    let attribution = describe(&mut model, &xfiles, source);
    Ok(Imported {
        model,
        report,
        attribution: attribution.lines,
    })
}

/// Every document is a `<mujoco>` file or a `<mujocoinclude>` fragment.
fn check_roots(trees: &[Elem], xfiles: &XmlFiles) -> Result<(), ModelError> {
    for t in trees {
        if t.tag != "mujoco" && t.tag != "mujocoinclude" {
            return Err(err_at(
                xfiles,
                t,
                "root element",
                format!(
                    "<{}> is not an MJCF document (<mujoco> or <mujocoinclude>)",
                    t.tag
                ),
            ));
        }
    }
    Ok(())
}

/// The manifest's base body: its file and the default classes of its
/// `defaults` files.
fn read_base(
    base: Option<&manifest::Base>,
    xfiles: &mut XmlFiles,
    report: &mut ImportReport,
) -> Result<(Option<Elem>, Defaults), ModelError> {
    let mut defaults = Defaults::default();
    let Some(base) = base else {
        return Ok((None, defaults));
    };
    let mut missing = Vec::new();
    for d in &base.defaults {
        let dir = d.parent().map(Path::to_path_buf).unwrap_or_default();
        let t = read_tree(d, xfiles, Some(&dir), &mut missing)?;
        for c in t.children_named("default") {
            defaults.add(c);
        }
    }
    let dir = base
        .file
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let tree = read_tree(&base.file, xfiles, Some(&dir), &mut missing)?;
    if !missing.is_empty() {
        report.note(format!(
            "{} include(s) of the base file were not found; the base body does not need them",
            missing.len()
        ));
    }
    Ok((Some(tree), defaults))
}

/// Mesh assets by name: (file, scale); other assets are noted.
fn read_meshes(
    assets: &[&Elem],
    xfiles: &XmlFiles,
    report: &mut ImportReport,
) -> Result<HashMap<String, (String, DVec3)>, ModelError> {
    let mut meshes: HashMap<String, (String, DVec3)> = HashMap::new();
    let mut other_assets = 0;
    for a in assets {
        for m in &a.children {
            if m.tag != "mesh" {
                other_assets += 1;
                continue;
            }
            let Some(file) = m.attr("file") else {
                report.unsupported(format!(
                    "mesh asset '{}' without a file ({}:{})",
                    m.attr("name").unwrap_or("?"),
                    xfiles.name(m.file),
                    m.line
                ));
                continue;
            };
            let name = m.attr("name").map(str::to_string).unwrap_or_else(|| {
                Path::new(file)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default()
            });
            let scale = match m.attr("scale") {
                Some(v) => vec3_of(&numbers_attr(
                    xfiles,
                    m,
                    &format!("mesh '{name}'"),
                    "scale",
                    v,
                    3,
                )?),
                None => DVec3::ONE,
            };
            meshes.insert(name, (file.to_string(), scale));
        }
    }
    if other_assets > 0 {
        report.note(format!(
            "{other_assets} texture/material asset(s) ignored (display only)"
        ));
    }
    Ok(meshes)
}

/// `option` gravity, the last one given (MuJoCo's default otherwise).
fn read_gravity(options: &[&Elem], xfiles: &XmlFiles) -> Result<DVec3, ModelError> {
    let mut gravity = DVec3::new(0.0, 0.0, -9.81);
    for o in options {
        if let Some(g) = o.attr("gravity") {
            gravity = vec3_of(&numbers_attr(xfiles, o, "option", "gravity", g, 3)?);
        }
    }
    Ok(gravity)
}

/// The manifest's name, else the `model` attribute of the document with
/// the bodies (or the first one), else `default_name`.
fn model_name(manifest: Option<&Manifest>, trees: &[Elem], default_name: &str) -> String {
    manifest
        .and_then(|m| m.name.clone())
        .or_else(|| {
            trees
                .iter()
                .find(|t| {
                    t.children
                        .iter()
                        .any(|c| c.tag == "body" || c.tag == "worldbody")
                })
                .or_else(|| trees.first())
                .and_then(|t| t.attr("model"))
                .map(str::to_string)
        })
        .unwrap_or_else(|| default_name.to_string())
}

fn empty_model(name: String, source: &Path, gravity: DVec3) -> Model {
    Model {
        name,
        description: String::new(),
        sources: Vec::new(),
        license: None,
        source_path: Some(source.to_path_buf()),
        gravity_m_s2: gravity,
        // MuJoCo's world is Z-up; the front is set once the bodies are read.
        up: crate::model::up_from_gravity(gravity, DVec3::Z),
        anterior: DVec3::X,
        reference: crate::model::scaling::default_reference(),
        segments: vec![crate::model::ground_segment()],
        coordinates: Vec::new(),
        nodes: Vec::new(),
        muscles: Vec::new(),
        wraps: Vec::new(),
        default_loads: Vec::new(),
        default_protocol: None,
    }
}

/// Walk the manifest's base body (placed by its ancestors in the base file)
/// and return where the fragments' top-level bodies hang: the attach site,
/// or the ground.
fn walk_base(
    out: &mut BodyOut,
    base: &manifest::Base,
    tree: &Elem,
) -> Result<(usize, Frame), ModelError> {
    let xfiles = out.files;
    let mut chain = Vec::new();
    if !find_body(tree, &base.body, &mut chain) {
        return Err(err_at(
            xfiles,
            tree,
            format!("base body '{}'", base.body),
            "not found in the base file",
        ));
    }
    let mut frame = Frame::IDENTITY;
    let mut childclass = "main".to_string();
    let body = chain
        .pop()
        .ok_or_else(|| err_at(xfiles, tree, "base", "empty chain"))?;
    for anc in &chain {
        frame = frame.then(out.local_frame(anc, None)?);
        if let Some(c) = anc.attr("childclass") {
            childclass = c.to_string();
        }
    }
    out.walk(body, GROUND, frame, &childclass)?;
    let Some(site) = &base.attach_site else {
        return Ok((GROUND, Frame::IDENTITY));
    };
    let s = out.sites.get(site).ok_or_else(|| {
        err_at(
            xfiles,
            body,
            format!("base body '{}'", base.body),
            format!("attach site '{site}' not found in the base body"),
        )
    })?;
    Ok((s.segment, s.frame))
}

/// Walk the documents' bodies (hung at `attach`) and world sites; other
/// top-level elements are noted or reported.
fn walk_trees(out: &mut BodyOut, trees: &[Elem], attach: (usize, Frame)) -> Result<(), ModelError> {
    let xfiles = out.files;
    for t in trees {
        for c in &t.children {
            match c.tag.as_str() {
                "body" => out.walk(c, attach.0, attach.1, "main")?,
                "worldbody" => walk_worldbody(out, c, attach)?,
                tag if KNOWN_TOP.contains(&tag) => {}
                tag if IGNORED_TOP.contains(&tag) => out
                    .report
                    .note(format!("<{tag}> ignored (simulation or display settings)")),
                other => out.report.unsupported(format!(
                    "<{other}> ({}:{})",
                    xfiles.name(c.file),
                    c.line
                )),
            }
        }
    }
    Ok(())
}

fn walk_worldbody(
    out: &mut BodyOut,
    world: &Elem,
    attach: (usize, Frame),
) -> Result<(), ModelError> {
    for w in &world.children {
        match w.tag.as_str() {
            "body" => out.walk(w, attach.0, attach.1, "main")?,
            "site" => {
                let f = out.local_frame(w, Some((w.attr("class").unwrap_or("main"), "site")))?;
                if let Some(n) = w.attr("name") {
                    out.sites.insert(
                        n.to_string(),
                        bodies::SiteInfo {
                            segment: attach.0,
                            frame: attach.1.then(f),
                        },
                    );
                }
            }
            "geom" | "camera" | "light" => {}
            other => out.report.unsupported(format!(
                "<worldbody><{other}> ({}:{})",
                out.files.name(w.file),
                w.line
            )),
        }
    }
    Ok(())
}

/// Notes on what the body walk stood in for or could not find.
fn note_bodies(out: &mut BodyOut) {
    if !out.without_inertial.is_empty() {
        let list = out.without_inertial.join(", ");
        out.report.note(format!(
            "{} body(ies) with joints but no <inertial> (MuJoCo would take inertia from their geoms, meshes included): given mass {} kg: {list}",
            out.without_inertial.len(),
            if out.settings.boundmass > 0.0 { out.settings.boundmass } else { 1e-3 }
        ));
    }
    if let Some(dir) = &out.mesh_fallback {
        out.report.note(format!(
            "no meshdir given: mesh files found relative to {}",
            dir.display()
        ));
    }
    if !out.missing_meshes.is_empty() {
        out.report.unsupported(format!(
            "mesh files not found (kept as paths): {}",
            out.missing_meshes.join(", ")
        ));
    }
}

fn check_muscle_names(model: &Model, source: &Path) -> Result<(), ModelError> {
    let mut names = std::collections::HashSet::new();
    for m in &model.muscles {
        if !names.insert(m.name.clone()) {
            return Err(ModelError::Invalid {
                file: source.display().to_string(),
                line: 0,
                item: format!("muscle '{}'", m.name),
                message: "two actuators share this name".into(),
            });
        }
    }
    Ok(())
}

/// F0 = scale / acc0 for the muscles whose force is -1 (MuJoCo's rule),
/// with acc0 from our inverse dynamics at q = 0.
fn muscle_forces_from_acc0(
    model: &mut Model,
    pending: &[(usize, f64)],
    armature: &[f64],
    report: &mut ImportReport,
) -> Result<(), ModelError> {
    for &(i, scale) in pending {
        let acc0 = super::acc0::muscle_acc0(model, i, armature)?;
        let f = scale / acc0.max(1e-15);
        if let Some(m) = model.muscles.get_mut(i) {
            report.note(format!(
                "muscle '{}': force -1, so F0 = scale / acc0 = {scale} / {acc0:.6} = {f:.3} N (acc0 from our inverse dynamics at q = 0)",
                m.name
            ));
            m.strength_n = f;
        }
    }
    Ok(())
}

/// Notes on what the model leaves out: parameters, plain geoms, and how
/// many equalities became couplings and locks.
fn note_model(model: &Model, trees: &[Elem], base_tree: Option<&Elem>, report: &mut ImportReport) {
    report.note(
        "muscle peak force: gainprm[2] of general muscle actuators, force of muscle actuators; force-length-velocity curves are not used by the static recruitment",
    );
    report.note(
        "not used by the static analysis: joint damping, armature (except for acc0), stiffness, limit and equality softness (solref, solimp); actuator activation dynamics, control and length ranges; tendon widths and colours",
    );
    let used: std::collections::HashSet<&str> =
        model.wraps.iter().map(|w| w.name.as_str()).collect();
    let ignored_geoms = trees
        .iter()
        .chain(base_tree)
        .map(|t| count_plain_geoms(t, &used))
        .sum::<usize>();
    if ignored_geoms > 0 {
        report.note(format!(
            "{ignored_geoms} geom(s) neither meshes nor wrapping surfaces of a muscle ignored (collision and contact shapes)"
        ));
    }
    let couplings = model
        .coordinates
        .iter()
        .filter(|c| c.coupling.is_some())
        .count();
    let locks = model.coordinates.iter().filter(|c| c.locked).count();
    if couplings + locks > 0 {
        report.note(format!(
            "{couplings} joint equalities became couplings and {locks} locks; couplings are constraints (loads project onto their drivers)"
        ));
    }
}

/// The model's licence, description and sources from the files read.
fn describe(model: &mut Model, xfiles: &XmlFiles, source: &Path) -> license::Attribution {
    let dirs: Vec<PathBuf> = xfiles
        .paths
        .iter()
        .filter_map(|p| p.parent().map(Path::to_path_buf))
        .collect();
    let attribution = license::collect(&dirs, &xfiles.comments);
    model.license = attribution.license_field();
    model.description = format!(
        "Imported from MuJoCo MJCF ({} file(s): {})",
        xfiles.paths.len(),
        xfiles
            .paths
            .iter()
            .map(|p| p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default())
            .collect::<Vec<_>>()
            .join(", ")
    );
    model.sources = vec![format!("MJCF import of {}", source.display())];
    attribution
}
