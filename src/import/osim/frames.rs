//! OpenSim frames: ground, bodies and `PhysicalOffsetFrame`s (owned by
//! joints, bodies or the model), resolved from socket paths into (body,
//! frame in that body's coordinates).

use crate::import::frame::{body_xyz, Frame};
use crate::import::xml::{child_numbers, vec3_of, Elem, XmlFiles};
use crate::model::ModelError;
use std::collections::{HashMap, HashSet};

#[derive(Debug, Clone)]
struct Offset {
    parent: String,
    /// Joint owning the frame (relative socket paths resolve there first).
    joint: Option<String>,
    local: Frame,
}

/// Every frame of a model by the names socket paths use.
#[derive(Debug, Default)]
pub struct Frames {
    bodies: HashSet<String>,
    /// Keys: "/jointset/J/F", "/bodyset/B/F", "/ground/F", "/F" (model
    /// components), and "J::F" for a joint's own frames.
    offsets: HashMap<String, Offset>,
    /// Offset frame name -> keys (for relative lookups).
    by_name: HashMap<String, Vec<String>>,
}

pub const GROUND_BODY: &str = "ground";

impl Frames {
    pub fn add_body(&mut self, name: &str) {
        self.bodies.insert(name.to_string());
    }

    fn add_offset(
        &mut self,
        files: &XmlFiles,
        key: String,
        joint: Option<&str>,
        e: &Elem,
    ) -> Result<(), ModelError> {
        let item = format!("frame '{}'", e.attr("name").unwrap_or("?"));
        let t = child_numbers(files, e, &item, "translation", 3)?
            .map(|v| vec3_of(&v))
            .unwrap_or_default();
        let o = child_numbers(files, e, &item, "orientation", 3)?
            .map(|v| vec3_of(&v))
            .unwrap_or_default();
        let parent = e.child_text("socket_parent").unwrap_or("..").to_string();
        let name = e.attr("name").unwrap_or("").to_string();
        self.by_name.entry(name).or_default().push(key.clone());
        self.offsets.insert(
            key,
            Offset {
                parent,
                joint: joint.map(str::to_string),
                local: Frame::new(body_xyz(o), t),
            },
        );
        Ok(())
    }

    /// Register the offset frames in a `<frames>` or `<components>` list.
    pub fn add_list(
        &mut self,
        files: &XmlFiles,
        owner_key: &str,
        joint: Option<&str>,
        list: &Elem,
    ) -> Result<(), ModelError> {
        for f in list.children_named("PhysicalOffsetFrame") {
            let name = f.attr("name").unwrap_or("");
            self.add_offset(files, format!("{owner_key}/{name}"), joint, f)?;
            if let Some(j) = joint {
                if let Some(o) = self.offsets.get(&format!("{owner_key}/{name}")).cloned() {
                    self.offsets.insert(format!("{j}::{name}"), o);
                }
            }
        }
        Ok(())
    }

    /// (body, frame in that body) of a socket path; `joint` is the joint the
    /// socket belongs to, for relative names.
    pub fn resolve(&self, path: &str, joint: Option<&str>) -> Option<(String, Frame)> {
        self.resolve_depth(path, joint, 0)
    }

    fn resolve_depth(
        &self,
        path: &str,
        joint: Option<&str>,
        depth: usize,
    ) -> Option<(String, Frame)> {
        if depth > 32 {
            return None;
        }
        let trimmed = path.trim();
        let parts: Vec<&str> = trimmed
            .split('/')
            .filter(|p| !p.is_empty() && *p != ".")
            .collect();
        let last = parts.last().copied().unwrap_or("");
        let offset_at = |key: &str| self.offsets.get(key);
        let from_offset = |o: &Offset| -> Option<(String, Frame)> {
            let (body, parent) = self.resolve_depth(&o.parent, o.joint.as_deref(), depth + 1)?;
            Some((body, parent.then(o.local)))
        };
        // Absolute forms.
        match parts.as_slice() {
            ["ground"] => return Some((GROUND_BODY.to_string(), Frame::IDENTITY)),
            ["bodyset", b] => return self.body(b),
            ["bodyset", b, f] => {
                return offset_at(&format!("/bodyset/{b}/{f}")).and_then(from_offset)
            }
            ["jointset", j, f] => {
                return offset_at(&format!("/jointset/{j}/{f}")).and_then(from_offset)
            }
            ["ground", f] => return offset_at(&format!("/ground/{f}")).and_then(from_offset),
            _ => {}
        }
        // Relative names: the joint's own frames, bodies, ground, any frame.
        if let Some(j) = joint {
            if let Some(o) = offset_at(&format!("{j}::{last}")) {
                return from_offset(o);
            }
        }
        if last == GROUND_BODY {
            return Some((GROUND_BODY.to_string(), Frame::IDENTITY));
        }
        if let Some(b) = self.body(last) {
            return Some(b);
        }
        if let Some(o) = offset_at(&format!("/{last}")) {
            return from_offset(o);
        }
        let keys = self.by_name.get(last)?;
        if keys.len() == 1 {
            return offset_at(&keys[0]).and_then(from_offset);
        }
        None
    }

    fn body(&self, name: &str) -> Option<(String, Frame)> {
        if name == GROUND_BODY {
            return Some((GROUND_BODY.to_string(), Frame::IDENTITY));
        }
        self.bodies
            .contains(name)
            .then(|| (name.to_string(), Frame::IDENTITY))
    }
}
