//! Looking things up in an imported source model: segments by name, joint
//! offsets at zero angles, coordinate axes, and what the importer does not
//! keep (site names, joint axes as written, inertials of bodies outside
//! the import) from the MJCF element tree.

use super::StepError;
use crate::import::xml::{read_tree, vec3_of, Elem, XmlFiles};
use crate::model::Model;
use glam::{DQuat, DVec3};
use std::collections::HashMap;
use std::path::Path;

/// A named element of an MJCF file: its body, attributes and children.
#[derive(Debug, Clone)]
pub struct Named {
    pub body: String,
    pub elem: Elem,
}

/// The elements of MJCF files by tag and name (`site`, `joint`, `body`),
/// with the body each sits in.
#[derive(Debug, Clone, Default)]
pub struct Elements {
    by_key: HashMap<(String, String), Named>,
}

impl Elements {
    /// Read the elements of `path` (no includes).
    pub fn read(&mut self, path: &Path) -> Result<(), StepError> {
        let mut files = XmlFiles::default();
        let mut missing = Vec::new();
        let tree = read_tree(path, &mut files, None, &mut missing)?;
        self.walk(&tree, "");
        Ok(())
    }

    fn walk(&mut self, e: &Elem, body: &str) {
        for c in &e.children {
            let here = if c.tag == "body" {
                c.attr("name").unwrap_or(body)
            } else {
                body
            };
            if let Some(n) = c.attr("name") {
                self.by_key
                    .entry((c.tag.clone(), n.to_string()))
                    .or_insert_with(|| Named {
                        body: if c.tag == "body" {
                            body.to_string()
                        } else {
                            here.to_string()
                        },
                        elem: c.clone(),
                    });
            }
            self.walk(c, here);
        }
    }

    /// Every element with tag `tag`, in no particular order.
    pub fn all<'a>(&'a self, tag: &'a str) -> impl Iterator<Item = &'a Elem> + 'a {
        self.by_key
            .iter()
            .filter(move |((t, _), _)| t == tag)
            .map(|(_, n)| &n.elem)
    }

    pub fn get(&self, tag: &str, name: &str) -> Result<&Named, StepError> {
        self.by_key
            .get(&(tag.to_string(), name.to_string()))
            .ok_or_else(|| StepError::Message(format!("the MJCF files hold no {tag} '{name}'")))
    }

    /// Numbers of attribute `attr` of element `tag` `name` (`default` if absent).
    pub fn numbers(
        &self,
        tag: &str,
        name: &str,
        attr: &str,
        default: &[f64],
    ) -> Result<Vec<f64>, StepError> {
        numbers_of(&self.get(tag, name)?.elem, attr, default)
            .map_err(|m| StepError::Message(format!("{tag} '{name}': {m}")))
    }

    /// A 3-vector attribute (`pos`, `axis`).
    pub fn vec3(
        &self,
        tag: &str,
        name: &str,
        attr: &str,
        default: [f64; 3],
    ) -> Result<DVec3, StepError> {
        let v = self.numbers(tag, name, attr, &default)?;
        if v.len() != 3 {
            return Err(format!("{tag} '{name}': {attr} needs 3 numbers").into());
        }
        Ok(vec3_of(&v))
    }
}

/// Numbers of an element's attribute, `default` if it is absent.
pub fn numbers_of(e: &Elem, attr: &str, default: &[f64]) -> Result<Vec<f64>, String> {
    match e.attr(attr) {
        None => Ok(default.to_vec()),
        Some(t) => crate::import::xml::parse_numbers(t)
            .ok_or_else(|| format!("{attr} '{t}' is not a list of numbers (line {})", e.line)),
    }
}

/// Index of the segment `name` of `model`.
pub fn segment(model: &Model, name: &str) -> Result<usize, StepError> {
    model
        .segment_index(name)
        .ok_or_else(|| StepError::Message(format!("the source model has no body '{name}'")))
}

/// Position of segment `seg`'s origin in the frame of its ancestor `root`
/// at zero angles, summed joint by joint from `seg` upwards; when `root` is
/// a descendant of `seg` (a phantom body sharing the origin), the negated
/// offset the other way. Every joint on the way must carry no rotation.
pub fn offset_to(model: &Model, seg: usize, root: usize) -> Result<DVec3, StepError> {
    match offset_up(model, seg, root)? {
        Some(v) => Ok(v),
        None => match offset_up(model, root, seg)? {
            Some(v) => Ok(-v),
            None => Err(format!(
                "body '{}' is not related to body '{}'",
                model.segments[seg].name, model.segments[root].name
            )
            .into()),
        },
    }
}

fn offset_up(model: &Model, seg: usize, root: usize) -> Result<Option<DVec3>, StepError> {
    let mut off = DVec3::ZERO;
    let mut b = seg;
    while b != root {
        let s = &model.segments[b];
        if s.joint
            .orientation_in_parent
            .abs_diff_eq(DQuat::IDENTITY, 0.0)
        {
            off += s.joint.position_in_parent_m;
        } else {
            return Err(format!("body '{}' is rotated in its parent: not handled", s.name).into());
        }
        match s.parent {
            Some(p) => b = p,
            None => return Ok(None),
        }
    }
    Ok(Some(off))
}

/// Range (radians) of the source coordinate `name`.
pub fn range(model: &Model, name: &str) -> Result<(f64, f64), StepError> {
    model
        .coordinate_index(name)
        .and_then(|c| model.coordinates[c].range_rad)
        .ok_or_else(|| {
            StepError::Message(format!("the source model has no range for joint '{name}'"))
        })
}

/// The elements with tag `tag` of the MJCF file `path` (no includes), in
/// file order.
pub fn ordered(path: &Path, tag: &str) -> Result<Vec<Elem>, StepError> {
    let mut files = XmlFiles::default();
    let mut missing = Vec::new();
    let tree = read_tree(path, &mut files, None, &mut missing)?;
    let mut out = Vec::new();
    collect(&tree, tag, &mut out);
    Ok(out)
}

fn collect(e: &Elem, tag: &str, out: &mut Vec<Elem>) {
    for c in &e.children {
        if c.tag == tag {
            out.push(c.clone());
        }
        collect(c, tag, out);
    }
}

/// The vertices of a binary or ASCII STL file, three per facet.
pub fn stl_vertices(path: &Path) -> Result<Vec<DVec3>, StepError> {
    let data = crate::input::read_bytes(path)
        .map_err(|e| StepError::Message(format!("{}: {e}", path.display())))?;
    let bad = || StepError::Message(format!("{}: not an STL file", path.display()));
    let head = &data[..data.len().min(512)];
    if head.starts_with(b"solid") && head.windows(5).any(|w| w == b"facet") {
        let text = String::from_utf8_lossy(&data);
        let mut pts = Vec::new();
        for line in text.lines() {
            if let Some(rest) = line.trim().strip_prefix("vertex") {
                let v: Vec<f64> = rest
                    .split_whitespace()
                    .map(|x| x.parse().map_err(|_| bad()))
                    .collect::<Result<_, _>>()?;
                if v.len() != 3 {
                    return Err(bad());
                }
                pts.push(DVec3::new(v[0], v[1], v[2]));
            }
        }
        return Ok(pts);
    }
    let count = data
        .get(80..84)
        .and_then(|b| b.try_into().ok())
        .map(u32::from_le_bytes)
        .ok_or_else(bad)? as usize;
    let f = |o: usize| -> Result<f64, StepError> {
        data.get(o..o + 4)
            .and_then(|b| b.try_into().ok())
            .map(|b| f64::from(f32::from_le_bytes(b)))
            .ok_or_else(bad)
    };
    let mut pts = Vec::with_capacity(3 * count);
    for i in 0..count {
        let base = 84 + 50 * i + 12;
        for k in 0..3 {
            let o = base + 12 * k;
            pts.push(DVec3::new(f(o)?, f(o + 4)?, f(o + 8)?));
        }
    }
    Ok(pts)
}
