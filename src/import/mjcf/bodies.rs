//! MJCF bodies into segments: body frames, joints (hinge, slide, ball) as
//! coordinates, inertials, sites, geoms (wrapping surfaces and meshes).
//!
//! A body with joints or mass becomes a segment whose frame is the body
//! frame moved to the joints' common anchor; a body without either (a pure
//! frame, e.g. MyoTorso's `Arm_attachment`) is merged into its parent
//! segment with its sites and geoms. MuJoCo's q measures from the joint's
//! `ref`, as our coordinates measure from the file's configuration.

use super::compiler::Settings;
use super::defaults::{attr, class_of, Defaults};
use crate::import::common::balanced_inertia;
use crate::import::frame::{euler_seq, quat_wxyz, xy_axes, z_axis, Frame};
use crate::import::xml::{err_at, numbers_attr, parse_numbers, vec3_of, Elem, XmlFiles};
use crate::import::ImportReport;
use crate::model::{
    Coordinate, CoordinateKind, Joint, JointKind, Model, ModelError, Segment, Visual, VisualShape,
};
use glam::{DMat3, DQuat, DVec3};
use std::collections::HashMap;
use std::path::PathBuf;

#[derive(Debug, Clone)]
pub struct SiteInfo {
    pub segment: usize,
    pub frame: Frame,
}

#[derive(Debug, Clone)]
pub struct GeomInfo {
    pub segment: usize,
    /// Geom frame in the segment frame.
    pub frame: Frame,
    pub kind: String,
    pub size: Vec<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointType {
    Hinge,
    Slide,
    Ball,
}

#[derive(Debug, Clone)]
pub struct JointInfo {
    /// First coordinate (three consecutive ones for a ball joint).
    pub coordinate: usize,
    pub kind: JointType,
}

/// Everything the body walk produces besides the model itself.
pub struct BodyOut<'a> {
    pub model: &'a mut Model,
    pub report: &'a mut ImportReport,
    pub files: &'a XmlFiles,
    pub defaults: &'a Defaults,
    pub settings: &'a Settings,
    /// Mesh asset name -> (file, scale).
    pub meshes: &'a HashMap<String, (String, DVec3)>,
    pub sites: HashMap<String, SiteInfo>,
    pub geoms: HashMap<String, GeomInfo>,
    pub joints: HashMap<String, JointInfo>,
    /// Body name -> (segment, body frame in the segment frame).
    pub bodies: HashMap<String, (usize, Frame)>,
    /// Joint armature per coordinate (for `acc0`).
    pub armature: Vec<f64>,
    pub without_inertial: Vec<String>,
    pub mesh_fallback: Option<PathBuf>,
    pub missing_meshes: Vec<String>,
    pub unnamed: usize,
}

/// A joint of a body as read: its element, kind, unit axis and anchor.
struct BodyJoint<'e> {
    elem: &'e Elem,
    kind: JointType,
    axis: DVec3,
    pos: DVec3,
}

/// What a joint limits: `ref`, range (file units) and armature.
struct JointLimits {
    reference: f64,
    range: Option<(f64, f64)>,
    armature: f64,
}

/// A body that becomes a segment, as the segment's stages need it.
struct BodySegment<'a> {
    e: &'a Elem,
    name: &'a str,
    childclass: &'a str,
    joints: &'a [BodyJoint<'a>],
    /// Mass as MuJoCo's compiler takes it.
    mass: f64,
    /// A welded body carries the mass of this massless moving body.
    carried_by: bool,
}

/// Stand-in mass of a massless moving body whose welded child carries the
/// mass (MuJoCo accepts it; our segments need a positive mass).
const ZERO_MASS_KG: f64 = 1e-9;

/// A body welded to `e` (no joints on the way) whose inertial has a mass.
fn welded_mass(e: &Elem) -> Option<String> {
    e.children_named("body")
        .filter(|c| c.child("joint").is_none() && c.child("freejoint").is_none())
        .find_map(|c| {
            let own = c
                .child("inertial")
                .and_then(|i| i.attr("mass"))
                .and_then(parse_numbers)
                .and_then(|v| v.first().copied())
                .is_some_and(|m| m > 0.0);
            if own {
                Some(c.attr("name").unwrap_or("(unnamed)").to_string())
            } else {
                welded_mass(c)
            }
        })
}

fn item_name(e: &Elem, kind: &str) -> String {
    match e.attr("name") {
        Some(n) => format!("{kind} '{n}'"),
        None => format!("{kind} (unnamed)"),
    }
}

impl BodyOut<'_> {
    fn numbers(
        &self,
        e: &Elem,
        item: &str,
        name: &str,
        value: &str,
        n: usize,
    ) -> Result<Vec<f64>, ModelError> {
        numbers_attr(self.files, e, item, name, value, n)
    }

    fn get<'x>(&'x self, e: &'x Elem, class: Option<(&str, &str)>, name: &str) -> Option<&'x str> {
        match class {
            Some((cls, tag)) => attr(e, self.defaults, cls, tag, name),
            None => e.attr(name),
        }
    }

    /// Position and orientation of an element (own attributes, then class
    /// defaults for `tag` when given).
    pub fn local_frame(&self, e: &Elem, class: Option<(&str, &str)>) -> Result<Frame, ModelError> {
        let item = item_name(e, &e.tag);
        let pos = match self.get(e, class, "pos") {
            Some(v) => vec3_of(&self.numbers(e, &item, "pos", v, 3)?),
            None => DVec3::ZERO,
        };
        let rot = self.orientation(e, &item, class)?;
        Ok(Frame::new(rot, pos))
    }

    fn orientation(
        &self,
        e: &Elem,
        item: &str,
        class: Option<(&str, &str)>,
    ) -> Result<DQuat, ModelError> {
        let bad = |what: &str| {
            err_at(
                self.files,
                e,
                item,
                format!("{what} does not give a rotation"),
            )
        };
        if let Some(v) = self.get(e, class, "quat") {
            return quat_wxyz(&self.numbers(e, item, "quat", v, 4)?).ok_or_else(|| bad("quat"));
        }
        if let Some(v) = self.get(e, class, "axisangle") {
            let n = self.numbers(e, item, "axisangle", v, 4)?;
            let axis = vec3_of(&n)
                .try_normalize()
                .ok_or_else(|| bad("axisangle"))?;
            return Ok(DQuat::from_axis_angle(
                axis,
                self.settings.angle.to_rad(n[3]),
            ));
        }
        if let Some(v) = self.get(e, class, "euler") {
            let n = self.numbers(e, item, "euler", v, 3)?;
            let a = [n[0], n[1], n[2]].map(|x| self.settings.angle.to_rad(x));
            return euler_seq(a, &self.settings.eulerseq).ok_or_else(|| bad("eulerseq"));
        }
        if let Some(v) = self.get(e, class, "xyaxes") {
            return xy_axes(&self.numbers(e, item, "xyaxes", v, 6)?).ok_or_else(|| bad("xyaxes"));
        }
        if let Some(v) = self.get(e, class, "zaxis") {
            return z_axis(&self.numbers(e, item, "zaxis", v, 3)?).ok_or_else(|| bad("zaxis"));
        }
        Ok(DQuat::IDENTITY)
    }

    fn mesh_path(&mut self, file: &str) -> PathBuf {
        let direct = self.settings.meshdir.join(file);
        if direct.is_file() {
            return std::fs::canonicalize(&direct).unwrap_or(direct);
        }
        if !self.settings.meshdir_given {
            // Fragments are often kept apart from the folder their main file
            // lives in (MyoSuite's meshes sit one level up).
            for up in self.settings.model_dir.ancestors().skip(1).take(3) {
                let p = up.join(file);
                if p.is_file() {
                    self.mesh_fallback.get_or_insert_with(|| up.to_path_buf());
                    return std::fs::canonicalize(&p).unwrap_or(p);
                }
            }
        }
        if !self.missing_meshes.contains(&file.to_string()) {
            self.missing_meshes.push(file.to_string());
        }
        direct
    }

    /// Walk one body and its descendants. `parent_from_body` places the
    /// body's (un-moved) frame in the parent segment's frame.
    pub fn walk(
        &mut self,
        e: &Elem,
        parent_segment: usize,
        parent_from_parent_body: Frame,
        childclass: &str,
    ) -> Result<(), ModelError> {
        let name = match e.attr("name") {
            Some(n) => n.to_string(),
            None => {
                self.unnamed += 1;
                format!("body{}", self.unnamed)
            }
        };
        let item = format!("body '{name}'");
        let childclass = e.attr("childclass").unwrap_or(childclass).to_string();
        if !self.defaults.has_class(&childclass) {
            return Err(err_at(
                self.files,
                e,
                &item,
                format!("unknown class '{childclass}'"),
            ));
        }
        let local = self.local_frame(e, None)?;
        let parent_from_body = parent_from_parent_body.then(local);

        let joints = self.body_joints(e, &name, &childclass)?;
        let anchor = self.joint_anchor(&name, &joints);
        let (mass, carried_by) = self.body_mass(e, &name, !joints.is_empty())?;
        let (owner, seg_from_body) = if !joints.is_empty() || mass > 0.0 {
            let body = BodySegment {
                e,
                name: &name,
                childclass: &childclass,
                joints: &joints,
                mass,
                carried_by: carried_by.is_some(),
            };
            let seg_index = self.model.segments.len();
            let frame_in_parent = parent_from_body.then(Frame::translation(anchor));
            let body_in_seg = Frame::translation(-anchor);
            let (kind, axes) = self.body_coordinates(&body, seg_index)?;
            let (mass_kg, com, inertia) = self.segment_inertia(&body, body_in_seg)?;
            self.model.segments.push(Segment {
                name: name.clone(),
                parent: Some(parent_segment),
                joint: Joint {
                    kind,
                    position_in_parent_m: frame_in_parent.pos,
                    orientation_in_parent: frame_in_parent.rot,
                    axes,
                },
                mass_kg,
                com_m: com,
                inertia_kg_m2: inertia,
                length_m: 0.01,
                long_axis: crate::model::Axis::Y,
                length_group: None,
                visual: None,
                more_visuals: Vec::new(),
            });
            (seg_index, body_in_seg)
        } else {
            (parent_segment, parent_from_body)
        };
        if self
            .bodies
            .insert(name.clone(), (owner, seg_from_body))
            .is_some()
        {
            return Err(err_at(self.files, e, &item, "duplicate body name"));
        }
        self.body_children(e, &name, &childclass, owner, seg_from_body)
    }

    /// The body's joints, in order: kind, unit axis and anchor (freejoints
    /// and free joints are noted and left out: the body is welded).
    fn body_joints<'e>(
        &mut self,
        e: &'e Elem,
        name: &str,
        childclass: &str,
    ) -> Result<Vec<BodyJoint<'e>>, ModelError> {
        let mut joints = Vec::new();
        for j in &e.children {
            if j.tag == "freejoint" {
                self.report.unsupported(format!(
                    "freejoint in body '{name}' ({}:{}): the body is welded at its pose",
                    self.files.name(j.file),
                    j.line
                ));
                continue;
            }
            if j.tag != "joint" {
                continue;
            }
            let cls = class_of(j, childclass);
            let jitem = item_name(j, "joint");
            let kind = match attr(j, self.defaults, cls, "joint", "type").unwrap_or("hinge") {
                "hinge" => JointType::Hinge,
                "slide" => JointType::Slide,
                "ball" => JointType::Ball,
                "free" => {
                    self.report.unsupported(format!(
                        "free {jitem} in body '{name}': the body is welded at its pose"
                    ));
                    continue;
                }
                other => {
                    return Err(err_at(
                        self.files,
                        j,
                        &jitem,
                        format!("unknown joint type '{other}'"),
                    ))
                }
            };
            let axis = match attr(j, self.defaults, cls, "joint", "axis") {
                Some(v) => vec3_of(&self.numbers(j, &jitem, "axis", v, 3)?),
                None => DVec3::Z,
            };
            let axis = axis
                .try_normalize()
                .ok_or_else(|| err_at(self.files, j, &jitem, "axis has zero length"))?;
            let pos = match attr(j, self.defaults, cls, "joint", "pos") {
                Some(v) => vec3_of(&self.numbers(j, &jitem, "pos", v, 3)?),
                None => DVec3::ZERO,
            };
            joints.push(BodyJoint {
                elem: j,
                kind,
                axis,
                pos,
            });
        }
        Ok(joints)
    }

    /// The point the body turns about: the first rotational joint's anchor
    /// (noted when the rotational joints disagree).
    fn joint_anchor(&mut self, name: &str, joints: &[BodyJoint]) -> DVec3 {
        let anchor = joints
            .iter()
            .find(|j| j.kind != JointType::Slide)
            .map(|j| j.pos)
            .unwrap_or(DVec3::ZERO);
        if joints
            .iter()
            .any(|j| j.kind != JointType::Slide && j.pos.distance(anchor) > 1e-12)
        {
            self.report.unsupported(format!(
                "body '{name}': rotational joints with different anchors; all turn about the first joint's anchor"
            ));
        }
        anchor
    }

    /// The body's mass as MuJoCo's compiler takes it, and the welded body
    /// that carries the mass of a massless moving body.
    fn body_mass(
        &mut self,
        e: &Elem,
        name: &str,
        moving: bool,
    ) -> Result<(f64, Option<String>), ModelError> {
        let inertial = e.child("inertial");
        let mut mass = match inertial.and_then(|i| i.attr("mass")) {
            Some(v) => {
                let ii = item_name(e, "inertial of body");
                self.numbers(inertial.unwrap_or(e), &ii, "mass", v, 1)?[0]
            }
            None => 0.0,
        };
        // Mass as MuJoCo's compiler takes it (user_objects.cc, mjCBody::Compile):
        // mass = max(mass, boundmass), so with the default boundmass 0 a
        // negative mass counts as 0 (noted); a mass still negative (a negative
        // boundmass) is refused ("mass and inertia cannot be negative"); a
        // moving body needs a mass on itself or on a body welded to it
        // ("mass and inertia of moving bodies must be larger than mjMINVAL",
        // an error here too); a massless body without joints is a frame of
        // its parent, which MuJoCo accepts (noted).
        let mut carried_by = None;
        if let Some(i) = inertial {
            let ii = format!("inertial of body '{name}'");
            let bound = self.settings.boundmass;
            if mass < bound {
                if mass <= 0.0 {
                    self.report.note(format!(
                        "body '{name}': mass {mass} taken as {bound} kg: MuJoCo's compiler uses max(mass, boundmass)"
                    ));
                }
                mass = bound;
            }
            if mass < 0.0 {
                return Err(err_at(
                    self.files,
                    i,
                    &ii,
                    format!("mass {mass} is negative: MuJoCo refuses negative masses (\"mass and inertia cannot be negative\")"),
                ));
            }
            if mass == 0.0 && moving {
                match welded_mass(e) {
                    Some(b) => {
                        self.report.note(format!(
                            "body '{name}': mass 0 on a moving body, which MuJoCo accepts because body '{b}' welded to it carries mass; given {ZERO_MASS_KG} kg (segments need a positive mass)"
                        ));
                        carried_by = Some(b);
                    }
                    None => {
                        return Err(err_at(
                            self.files,
                            i,
                            &ii,
                            "mass 0 on a body with joints and no body with mass welded to it: MuJoCo refuses it (\"mass and inertia of moving bodies must be larger than mjMINVAL\"); give the body a mass or the compiler a boundmass",
                        ));
                    }
                }
            } else if mass == 0.0 {
                self.report.note(format!(
                    "body '{name}': mass 0 and no joints: a massless frame of its parent body, as in MuJoCo"
                ));
            }
        }
        Ok((mass, carried_by))
    }

    /// The coordinates of a segment's joints (registered under the joint
    /// names), its joint kind and its axes.
    fn body_coordinates(
        &mut self,
        body: &BodySegment,
        seg_index: usize,
    ) -> Result<(JointKind, Vec<(usize, DVec3)>), ModelError> {
        let mut axes = Vec::new();
        let (mut n_rot, mut n_trans) = (0, 0);
        for j in body.joints {
            let jname = match j.elem.attr("name") {
                Some(n) => n.to_string(),
                None => {
                    self.unnamed += 1;
                    format!("{}_joint{}", body.name, self.unnamed)
                }
            };
            let limits = self.joint_limits(j.elem, &jname, body.childclass)?;
            if self.joints.contains_key(&jname) {
                return Err(err_at(
                    self.files,
                    j.elem,
                    format!("joint '{jname}'"),
                    "duplicate joint name",
                ));
            }
            let first = self.model.coordinates.len();
            match j.kind {
                JointType::Hinge | JointType::Slide => {
                    let rotational = j.kind == JointType::Hinge;
                    let conv = |v: f64| {
                        if rotational {
                            self.settings.angle.to_rad(v)
                        } else {
                            v
                        }
                    };
                    let refv = conv(limits.reference);
                    let range_rad = limits.range.and_then(|(lo, hi)| {
                        let (lo, hi) = (conv(lo) - refv, conv(hi) - refv);
                        (lo < hi).then_some((lo, hi))
                    });
                    self.model.coordinates.push(Coordinate {
                        name: jname.clone(),
                        kind: if rotational {
                            CoordinateKind::Rotational
                        } else {
                            CoordinateKind::Translational
                        },
                        default_rad: 0.0,
                        range_rad,
                        locked: false,
                        coupling: None,
                        segment: seg_index,
                    });
                    self.armature.push(limits.armature);
                    axes.push((first, j.axis));
                    if rotational {
                        n_rot += 1;
                    } else {
                        n_trans += 1;
                    }
                }
                JointType::Ball => {
                    self.report.note(format!(
                        "ball joint '{jname}': three rotations about the body's x, y, z axes (coordinates {jname}_x/_y/_z); moment arms are about these Euler angles, not MuJoCo's angular-velocity DOFs"
                    ));
                    for (suffix, a) in [("x", DVec3::X), ("y", DVec3::Y), ("z", DVec3::Z)] {
                        self.model.coordinates.push(Coordinate {
                            name: format!("{jname}_{suffix}"),
                            kind: CoordinateKind::Rotational,
                            default_rad: 0.0,
                            range_rad: None,
                            locked: false,
                            coupling: None,
                            segment: seg_index,
                        });
                        self.armature.push(limits.armature);
                        axes.push((self.model.coordinates.len() - 1, a));
                    }
                    n_rot += 3;
                }
            }
            self.joints.insert(
                jname,
                JointInfo {
                    coordinate: first,
                    kind: j.kind,
                },
            );
        }
        let kind = match (n_rot, n_trans) {
            (0, 0) => JointKind::Fixed,
            (1, 0) => JointKind::Revolute,
            (2, 0) => JointKind::Universal,
            (3, 0) => JointKind::Spherical,
            (0, 1) => JointKind::Prismatic,
            _ => JointKind::Custom,
        };
        Ok((kind, axes))
    }

    /// A joint's `ref`, range (in the file's units, `None` when unlimited)
    /// and armature.
    fn joint_limits(
        &self,
        j: &Elem,
        jname: &str,
        childclass: &str,
    ) -> Result<JointLimits, ModelError> {
        let cls = class_of(j, childclass);
        let jitem = format!("joint '{jname}'");
        let reference = match attr(j, self.defaults, cls, "joint", "ref") {
            Some(v) => self.numbers(j, &jitem, "ref", v, 1)?[0],
            None => 0.0,
        };
        let limited = attr(j, self.defaults, cls, "joint", "limited").unwrap_or("auto");
        let range = match attr(j, self.defaults, cls, "joint", "range") {
            Some(v) if limited != "false" => {
                let r = self.numbers(j, &jitem, "range", v, 2)?;
                // MuJoCo (mjCJoint::Compile) refuses a limited joint
                // whose range is empty or inverted ("range[0] should be
                // smaller than range[1] in joint"); with limited="auto"
                // a range "0 0" means no limits.
                let unset = limited == "auto" && r[0] == 0.0 && r[1] == 0.0;
                if r[0] >= r[1] && !unset {
                    return Err(err_at(
                        self.files,
                        j,
                        &jitem,
                        format!("range=\"{v}\": the lower limit must be below the upper one (MuJoCo refuses it)"),
                    ));
                }
                Some((r[0], r[1]))
            }
            _ => None,
        };
        let armature = match attr(j, self.defaults, cls, "joint", "armature") {
            Some(v) => self.numbers(j, &jitem, "armature", v, 1)?[0],
            None => 0.0,
        };
        Ok(JointLimits {
            reference,
            range,
            armature,
        })
    }

    /// A segment's mass, centre of mass and inertia (about the centre of
    /// mass, segment axes) from the body's inertial; stand-ins for a
    /// massless moving body and for a body without an inertial.
    fn segment_inertia(
        &mut self,
        body: &BodySegment,
        body_in_seg: Frame,
    ) -> Result<(f64, DVec3, DMat3), ModelError> {
        let name = body.name;
        let (mut mass_kg, mut com) = (body.mass, DVec3::ZERO);
        let inertia;
        match body.e.child("inertial") {
            Some(i) if body.mass > 0.0 => {
                let ii = format!("inertial of body '{name}'");
                let f = self.local_frame(i, None)?;
                com = body_in_seg.apply(f.pos);
                let principal = if let Some(v) = i.attr("fullinertia") {
                    let n = self.numbers(i, &ii, "fullinertia", v, 6)?;
                    DMat3::from_cols(
                        DVec3::new(n[0], n[3], n[4]),
                        DVec3::new(n[3], n[1], n[5]),
                        DVec3::new(n[4], n[5], n[2]),
                    )
                } else if let Some(v) = i.attr("diaginertia") {
                    DMat3::from_diagonal(vec3_of(&self.numbers(i, &ii, "diaginertia", v, 3)?))
                } else {
                    return Err(err_at(
                        self.files,
                        i,
                        &ii,
                        "needs diaginertia or fullinertia",
                    ));
                };
                let r = DMat3::from_quat(f.rot);
                inertia = r * principal * r.transpose();
            }
            Some(_) if body.carried_by => {
                mass_kg = ZERO_MASS_KG;
                inertia = DMat3::from_diagonal(DVec3::splat(ZERO_MASS_KG * 1e-3));
            }
            _ => {
                mass_kg = if self.settings.boundmass > 0.0 {
                    self.settings.boundmass
                } else {
                    1e-3
                };
                let b = if self.settings.boundinertia > 0.0 {
                    self.settings.boundinertia
                } else {
                    1e-6
                };
                inertia = DMat3::from_diagonal(DVec3::splat(b));
                self.without_inertial.push(name.to_string());
            }
        }
        let (inertia, changed) = balanced_inertia(inertia);
        if changed {
            self.report.note(format!(
                "body '{name}': inertia violated the triangle inequality; replaced by the mean of its diagonal (MuJoCo's balanceinertia)"
            ));
        }
        Ok((mass_kg, com, inertia))
    }

    /// The body's sites, geoms and child bodies, on segment `owner`.
    fn body_children(
        &mut self,
        e: &Elem,
        name: &str,
        childclass: &str,
        owner: usize,
        seg_from_body: Frame,
    ) -> Result<(), ModelError> {
        for c in &e.children {
            match c.tag.as_str() {
                "site" => {
                    let cls = class_of(c, childclass);
                    let f = self.local_frame(c, Some((cls, "site")))?;
                    if let Some(n) = c.attr("name") {
                        self.sites.insert(
                            n.to_string(),
                            SiteInfo {
                                segment: owner,
                                frame: seg_from_body.then(f),
                            },
                        );
                    }
                }
                "geom" => self.geom(c, childclass, owner, seg_from_body)?,
                "body" => self.walk(c, owner, seg_from_body, childclass)?,
                "joint" | "freejoint" | "inertial" => {}
                "camera" | "light" => self.report.note(format!(
                    "{} elements ignored (cameras and lights are not part of the model)",
                    c.tag
                )),
                other => self.report.unsupported(format!(
                    "<{other}> in body '{name}' ({}:{})",
                    self.files.name(c.file),
                    c.line
                )),
            }
        }
        Ok(())
    }

    fn geom(
        &mut self,
        g: &Elem,
        childclass: &str,
        owner: usize,
        seg_from_body: Frame,
    ) -> Result<(), ModelError> {
        let cls = class_of(g, childclass);
        let gitem = item_name(g, "geom");
        let defaults: &Defaults = self.defaults;
        let meshes: &HashMap<String, (String, DVec3)> = self.meshes;
        let get = |n: &str| attr(g, defaults, cls, "geom", n);
        let mut kind = get("type").unwrap_or("sphere").to_string();
        let mut size = match get("size") {
            Some(v) => parse_numbers(v).ok_or_else(|| {
                err_at(
                    self.files,
                    g,
                    &gitem,
                    format!("size=\"{v}\" is not a list of numbers"),
                )
            })?,
            None => vec![0.0],
        };
        let mut frame = self.local_frame(g, Some((cls, "geom")))?;
        if let Some(v) = get("fromto") {
            let n = self.numbers(g, &gitem, "fromto", v, 6)?;
            let a = vec3_of(&n);
            let b = vec3_of(&n[3..]);
            let d = b - a;
            frame = Frame::new(
                DQuat::from_rotation_arc(DVec3::Z, d.try_normalize().unwrap_or(DVec3::Z)),
                (a + b) * 0.5,
            );
            if size.len() < 2 {
                size.resize(2, 0.0);
            }
            size[1] = d.length() * 0.5;
        }
        let in_seg = seg_from_body.then(frame);
        if let Some(mesh) = get("mesh") {
            if kind == "sphere" && g.attr("type").is_none() && get("type").is_none() {
                kind = "mesh".into();
            }
            if kind == "mesh" {
                match meshes.get(mesh) {
                    Some((file, scale)) => {
                        let path = self.mesh_path(file);
                        let visual = Visual {
                            mesh: Some(path),
                            mesh_position_m: in_seg.pos,
                            mesh_rotation: in_seg.rot,
                            mesh_scale: *scale,
                            ..Visual::shape(VisualShape::Mesh)
                        };
                        let seg = &mut self.model.segments[owner];
                        if seg.visual.is_none() {
                            seg.visual = Some(visual);
                        } else {
                            seg.more_visuals.push(visual);
                        }
                    }
                    None => {
                        return Err(err_at(
                            self.files,
                            g,
                            &gitem,
                            format!("unknown mesh asset '{mesh}'"),
                        ))
                    }
                }
            }
        }
        if let Some(n) = g.attr("name") {
            self.geoms.insert(
                n.to_string(),
                GeomInfo {
                    segment: owner,
                    frame: in_seg,
                    kind,
                    size,
                },
            );
        }
        Ok(())
    }
}
