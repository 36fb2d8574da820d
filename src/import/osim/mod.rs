//! OpenSim 4.x model import (`.osim`, as written by OpenSim 4.6).
//!
//! Read: bodies (mass, mass centre, inertia, attached meshes, wrap
//! objects), ground, `PhysicalOffsetFrame`s, joints (`WeldJoint`,
//! `PinJoint`, `SliderJoint`, `UniversalJoint`, `GimbalJoint`, `BallJoint`,
//! `PlanarJoint`, `CustomJoint` with its `SpatialTransform`), coordinates
//! with ranges (radians or metres in the file), `CoordinateCouplerConstraint`,
//! gravity, muscles (any `*Muscle` with a `GeometryPath`: its
//! `max_isometric_force`), path points (`PathPoint`, `ConditionalPathPoint`,
//! `MovingPathPoint`), `WrapSphere` and `WrapCylinder` (MuJoCo's wrapping
//! geometry; quadrants become side points), and `PrescribedForce` with
//! constant functions (a node and a default load). Everything else is
//! reported.
//!
//! Our segment frame is the joint's child frame: every point of a body is
//! re-expressed in it.

mod forces;
mod frames;
mod functions;
mod joints;

use super::common::{add_nodes, finish_model};
use super::frame::{rotate_inertia, Frame};
use super::license;
use super::xml::{child_numbers, err_at, parse_tree, vec3_of, Elem, XmlFiles};
use super::{ImportOptions, ImportReport, Imported};
use crate::model::{Model, ModelError, Visual, VisualShape, GROUND};
use frames::{Frames, GROUND_BODY};
use glam::{DMat3, DVec3};
use std::collections::HashMap;
use std::path::Path;

pub fn import_osim(path: &Path, options: &ImportOptions) -> Result<Imported, ModelError> {
    let text = crate::input::read_text(path).map_err(|source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    import_osim_text(&text, path, options)
}

/// A body of the file with its place in our model.
#[derive(Debug, Clone)]
pub(super) struct BodyInfo {
    pub segment: usize,
    /// Body coordinates -> segment coordinates.
    pub seg_from_body: Frame,
}

/// State shared by the joint and force readers.
pub(super) struct Ctx<'a> {
    pub files: &'a XmlFiles,
    pub frames: Frames,
    pub bodies: HashMap<String, BodyInfo>,
    pub report: ImportReport,
    pub notes: Vec<String>,
    pub model_dir: std::path::PathBuf,
    /// Side points standing in for wrap objects' quadrants.
    pub sides: HashMap<String, crate::model::SidePoint>,
}

impl Ctx<'_> {
    /// Segment and segment-frame placement of a socket path's frame.
    pub fn place(&self, path: &str, joint: Option<&str>) -> Option<(usize, Frame)> {
        let (body, f) = self.frames.resolve(path, joint)?;
        let info = self.bodies.get(&body)?;
        Some((info.segment, info.seg_from_body.then(f)))
    }
}

/// Every `Marker` of the `MarkerSet` as a load node of the same name, on
/// its parent frame's segment (markers are the named points of an OpenSim
/// model). A marker on a frame the model lacks is reported and left out.
fn markers_as_nodes(ctx: &mut Ctx, model: &mut Model, m: &Elem) -> Result<(), ModelError> {
    let markers: Vec<&Elem> = m
        .child("MarkerSet")
        .and_then(|s| s.child("objects"))
        .map(|o| o.children_named("Marker").collect())
        .unwrap_or_default();
    let mut added = 0;
    for mk in markers {
        let name = mk.attr("name").unwrap_or("").trim().to_string();
        let item = format!("marker '{name}'");
        if name.is_empty() {
            ctx.report.unsupported("a marker without a name: left out");
            continue;
        }
        if model.node_index(&name).is_some() {
            ctx.report
                .unsupported(format!("{item}: a node of that name exists already"));
            continue;
        }
        let frame_path = mk.child_text("socket_parent_frame").unwrap_or("");
        let Some((segment, frame)) = ctx.place(frame_path, None) else {
            ctx.report.unsupported(format!(
                "{item}: frame '{frame_path}' is not part of the model; left out"
            ));
            continue;
        };
        let location = child_numbers(ctx.files, mk, &item, "location", 3)?
            .map(|v| vec3_of(&v))
            .unwrap_or_default();
        model.nodes.push(crate::model::Node {
            name,
            segment,
            position_m: frame.apply(location),
        });
        added += 1;
    }
    if added > 0 {
        ctx.report.note(format!(
            "{added} marker(s) became load nodes of the same name (`--node MARKER`)"
        ));
    }
    Ok(())
}

pub fn import_osim_text(
    text: &str,
    name: &Path,
    options: &ImportOptions,
) -> Result<Imported, ModelError> {
    let mut xfiles = XmlFiles::default();
    let mut missing = Vec::new();
    let doc = parse_tree(text, name, &mut xfiles, None, &mut missing, 0)?;
    let files = &xfiles;
    if doc.tag != "OpenSimDocument" {
        return Err(err_at(
            files,
            &doc,
            "root element",
            format!("<{}> is not an OpenSim document", doc.tag),
        ));
    }
    let version: u32 = doc
        .attr("Version")
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(0);
    if version < 40000 {
        return Err(err_at(
            files,
            &doc,
            "OpenSimDocument",
            format!("Version {version}: only the OpenSim 4.x format (Version >= 40000) is read; open and save the model in OpenSim 4 first"),
        ));
    }
    let m = doc
        .child("Model")
        .ok_or_else(|| err_at(files, &doc, "OpenSimDocument", "no <Model>"))?;
    let model_name = m.attr("name").unwrap_or("opensim").to_string();
    let item = format!("model '{model_name}'");
    for (tag, want) in [("length_units", "meters"), ("force_units", "N")] {
        if let Some(u) = m.child_text(tag) {
            if u != want {
                return Err(err_at(
                    files,
                    m,
                    &item,
                    format!("{tag} '{u}': only {want} are read"),
                ));
            }
        }
    }
    let gravity = child_numbers(files, m, &item, "gravity", 3)?
        .map(|v| vec3_of(&v))
        .unwrap_or(DVec3::new(0.0, -9.80665, 0.0));

    let mut model = Model {
        name: model_name.clone(),
        description: format!("Imported from OpenSim ({})", name.display()),
        sources: Vec::new(),
        license: None,
        source_path: Some(name.to_path_buf()),
        gravity_m_s2: gravity,
        // OpenSim's convention: y up (against gravity), x anterior.
        up: crate::model::up_from_gravity(gravity, DVec3::Y),
        anterior: crate::model::anterior_for(
            crate::model::up_from_gravity(gravity, DVec3::Y),
            Some(DVec3::X),
        ),
        reference: crate::model::scaling::default_reference(),
        segments: vec![crate::model::ground_segment()],
        coordinates: Vec::new(),
        nodes: Vec::new(),
        muscles: Vec::new(),
        wraps: Vec::new(),
        default_loads: Vec::new(),
        default_protocol: None,
    };
    let mut ctx = Ctx {
        files,
        frames: Frames::default(),
        bodies: HashMap::new(),
        report: ImportReport::default(),
        notes: Vec::new(),
        model_dir: name.parent().map(Path::to_path_buf).unwrap_or_default(),
        sides: HashMap::new(),
    };
    ctx.bodies.insert(
        GROUND_BODY.to_string(),
        BodyInfo {
            segment: GROUND,
            seg_from_body: Frame::IDENTITY,
        },
    );

    // Frames: bodies, their components, ground's, the model's, the joints'.
    let body_elems: Vec<&Elem> = m
        .child("BodySet")
        .and_then(|b| b.child("objects"))
        .map(|o| o.children_named("Body").collect())
        .unwrap_or_default();
    for b in &body_elems {
        let bname = b.attr("name").unwrap_or("");
        ctx.frames.add_body(bname);
        if let Some(c) = b.child("components") {
            ctx.frames
                .add_list(files, &format!("/bodyset/{bname}"), None, c)?;
        }
    }
    if let Some(g) = m.child("Ground") {
        if let Some(c) = g.child("components") {
            ctx.frames.add_list(files, "/ground", None, c)?;
        }
    }
    if let Some(c) = m.child("components") {
        ctx.frames.add_list(files, "", None, c)?;
    }
    let joint_elems: Vec<&Elem> = m
        .child("JointSet")
        .and_then(|j| j.child("objects"))
        .map(|o| o.children.iter().collect())
        .unwrap_or_default();
    for j in &joint_elems {
        let jname = j.attr("name").unwrap_or("");
        if let Some(fl) = j.child("frames") {
            ctx.frames
                .add_list(files, &format!("/jointset/{jname}"), Some(jname), fl)?;
        }
    }

    joints::build_tree(&mut ctx, &mut model, &body_elems, &joint_elems)?;
    bodies_mass_and_geometry(&mut ctx, &mut model, &body_elems, m.child("Ground"))?;
    joints::coupler_constraints(&mut ctx, &mut model, m, options.coupling_mode)?;
    forces::read_forces(&mut ctx, &mut model, m)?;

    markers_as_nodes(&mut ctx, &mut model, m)?;
    for (tag, what) in [
        ("ContactGeometrySet", "contact geometry"),
        ("ProbeSet", "probes"),
        ("ControllerSet", "controllers"),
    ] {
        if let Some(n) = m
            .child(tag)
            .and_then(|s| s.child("objects"))
            .map(|o| o.children.len())
            .filter(|n| *n > 0)
        {
            ctx.report.note(format!(
                "{n} {what} ignored (not used by the static analysis)"
            ));
        }
    }
    let mut report = std::mem::take(&mut ctx.report);
    for n in ctx.notes.drain(..) {
        report.note(n);
    }
    let locate = |b: &str| {
        ctx.bodies
            .get(b)
            .map(|i| (i.segment, i.seg_from_body.pos, i.seg_from_body.rot))
    };
    add_nodes(&mut model, &options.nodes, &locate, &mut report);
    report.note("muscle strength: max_isometric_force; the static recruitment does not use force-length-velocity curves, tendon slack or pennation");
    finish_model(&mut model, options, &mut report);

    let mut a = license::Attribution::default();
    for tag in ["credits", "publications"] {
        if let Some(t) = m.child_text(tag).filter(|t| !t.is_empty()) {
            a.lines.push(format!("{tag}: {t}"));
        }
    }
    license::from_comments(
        xfiles.comments.first().map(Vec::as_slice).unwrap_or(&[]),
        &mut a,
    );
    license::find_license(&ctx.model_dir, &mut a);
    model.license = a.license_field();
    model.sources = vec![format!("OpenSim import of {}", name.display())];
    Ok(Imported {
        model,
        report,
        attribution: a.lines,
    })
}

/// Mass properties, meshes and wrap objects of every placed body.
fn bodies_mass_and_geometry(
    ctx: &mut Ctx,
    model: &mut Model,
    body_elems: &[&Elem],
    ground: Option<&Elem>,
) -> Result<(), ModelError> {
    let files = ctx.files;
    for b in body_elems {
        let bname = b.attr("name").unwrap_or("");
        let Some(info) = ctx.bodies.get(bname).cloned() else {
            continue;
        };
        let item = format!("body '{bname}'");
        // OpenSim 4's Body mass defaults to NaN and Body::getMassProperties
        // throws "Body ... has unspecified or negative mass": a missing or
        // negative mass is an error here too. A zero mass OpenSim accepts (a
        // massless body); it gets a small stand-in mass, noted below.
        let mass = child_numbers(files, b, &item, "mass", 1)?
            .map(|v| v[0])
            .ok_or_else(|| {
                err_at(
                    files,
                    b,
                    &item,
                    "no <mass>: OpenSim refuses a body with unspecified mass (its default is NaN)",
                )
            })?;
        if mass < 0.0 {
            return Err(err_at(
                files,
                b.child("mass").unwrap_or(b),
                &item,
                format!("mass {mass} is negative, which OpenSim refuses"),
            ));
        }
        let com = child_numbers(files, b, &item, "mass_center", 3)?
            .map(|v| vec3_of(&v))
            .unwrap_or_default();
        let i = child_numbers(files, b, &item, "inertia", 6)?.unwrap_or(vec![0.0; 6]);
        let inertia = DMat3::from_cols(
            DVec3::new(i[0], i[3], i[4]),
            DVec3::new(i[3], i[1], i[5]),
            DVec3::new(i[4], i[5], i[2]),
        );
        let seg = &mut model.segments[info.segment];
        if mass > 0.0 {
            seg.mass_kg = mass;
        } else {
            seg.mass_kg = 1e-6;
            ctx.report.note(format!(
                "body '{bname}' has mass 0, which OpenSim accepts (a massless body); given 1e-6 kg, as our segments need a positive mass"
            ));
        }
        seg.com_m = info.seg_from_body.apply(com);
        let (inertia, changed) =
            super::common::balanced_inertia(rotate_inertia(info.seg_from_body.rot, inertia));
        if changed {
            ctx.report.note(format!(
                "body '{bname}': inertia made physical (triangle inequality)"
            ));
        }
        seg.inertia_kg_m2 = inertia;
        meshes(ctx, model, b, &info, bname)?;
        forces::wrap_objects(ctx, model, b, &info, bname)?;
    }
    if let Some(g) = ground {
        let info = BodyInfo {
            segment: GROUND,
            seg_from_body: Frame::IDENTITY,
        };
        forces::wrap_objects(ctx, model, g, &info, GROUND_BODY)?;
    }
    Ok(())
}

fn meshes(
    ctx: &mut Ctx,
    model: &mut Model,
    b: &Elem,
    info: &BodyInfo,
    bname: &str,
) -> Result<(), ModelError> {
    let Some(list) = b.child("attached_geometry") else {
        return Ok(());
    };
    for g in &list.children {
        if g.tag != "Mesh" {
            continue;
        }
        let item = format!("mesh of body '{bname}'");
        let Some(file) = g.child_text("mesh_file").filter(|f| !f.is_empty()) else {
            continue;
        };
        let scale = child_numbers(ctx.files, g, &item, "scale_factors", 3)?
            .map(|v| vec3_of(&v))
            .unwrap_or(DVec3::ONE);
        let frame = match g.child_text("socket_frame") {
            None | Some("..") => info.seg_from_body,
            Some(p) => ctx
                .place(p, None)
                .map(|(_, f)| f)
                .unwrap_or(info.seg_from_body),
        };
        let candidates = [
            ctx.model_dir.join(file),
            ctx.model_dir.join("Geometry").join(file),
            ctx.model_dir.join("geometry").join(file),
        ];
        // A missing file is reported and left out: the body then draws a
        // procedural bone towards its children, and rendering never fails
        // on it.
        let Some(path) = candidates.iter().find(|p| p.is_file()) else {
            ctx.report.unsupported(format!(
                "mesh file '{file}' of body '{bname}' not found beside the model or in its Geometry folder; the body is drawn without it"
            ));
            let seg = &mut model.segments[info.segment];
            if seg.visual.is_none() {
                seg.visual = Some(Visual::shape(VisualShape::LongBone));
            }
            continue;
        };
        let path = std::fs::canonicalize(path).unwrap_or_else(|_| path.clone());
        let lower = file.to_ascii_lowercase();
        if !(lower.ends_with(".stl") || lower.ends_with(".vtp")) {
            ctx.report.unsupported(format!(
                "mesh '{file}' of body '{bname}': neither STL nor VTK PolyData (.vtp); left out"
            ));
            continue;
        }
        let v = Visual {
            mesh: Some(path),
            mesh_position_m: frame.pos,
            mesh_rotation: frame.rot,
            mesh_scale: scale,
            ..Visual::shape(VisualShape::Mesh)
        };
        let seg = &mut model.segments[info.segment];
        if seg.visual.is_none() {
            seg.visual = Some(v);
        } else {
            seg.more_visuals.push(v);
        }
    }
    Ok(())
}
