//! MJCF default classes: nested `<default class="..">` blocks whose
//! attributes element types (joint, geom, site, tendon, actuators, ...)
//! inherit; an element uses its own `class`, else the nearest `childclass`
//! of its bodies, else `main`. A class inherits from the class it is nested in.

use crate::import::xml::Elem;
use std::collections::HashMap;

#[derive(Debug, Clone, Default)]
struct Class {
    parent: Option<String>,
    /// tag -> attributes, later definitions overriding earlier ones.
    attrs: HashMap<String, Vec<(String, String)>>,
}

/// All default classes of a model.
#[derive(Debug, Clone, Default)]
pub struct Defaults {
    classes: HashMap<String, Class>,
}

/// Actuator element types: MuJoCo keeps one actuator default per class that
/// all of them read.
pub const ACTUATOR_TAGS: &[&str] = &[
    "general",
    "motor",
    "position",
    "velocity",
    "intvelocity",
    "damper",
    "cylinder",
    "muscle",
    "adhesion",
];

/// One actuator default: element type, attributes, and the class it is in.
pub type ActuatorDefault = (String, Vec<(String, String)>, String);

impl Defaults {
    /// Add the classes of one top-level `<default>` element.
    pub fn add(&mut self, e: &Elem) {
        self.add_class(e, None);
    }

    fn add_class(&mut self, e: &Elem, parent: Option<&str>) {
        let name = e.attr("class").unwrap_or("main").to_string();
        let parent = if name == "main" {
            None
        } else {
            Some(parent.unwrap_or("main").to_string())
        };
        let class = self.classes.entry(name.clone()).or_default();
        if class.parent.is_none() {
            class.parent = parent;
        }
        for c in &e.children {
            if c.tag == "default" {
                continue;
            }
            let slot = class.attrs.entry(c.tag.clone()).or_default();
            for (k, v) in &c.attrs {
                if let Some(existing) = slot.iter_mut().find(|(kk, _)| kk == k) {
                    existing.1 = v.clone();
                } else {
                    slot.push((k.clone(), v.clone()));
                }
            }
        }
        for c in e.children_named("default") {
            self.add_class(c, Some(&name));
        }
    }

    pub fn has_class(&self, class: &str) -> bool {
        class == "main" || self.classes.contains_key(class)
    }

    /// Attribute `attr` of element type `tag` in `class` or its ancestors.
    pub fn get(&self, class: &str, tag: &str, attr: &str) -> Option<&str> {
        let mut cur = Some(class);
        let mut guard = 0;
        while let Some(name) = cur {
            let Some(c) = self.classes.get(name) else {
                break;
            };
            if let Some(v) = c
                .attrs
                .get(tag)
                .and_then(|a| a.iter().find(|(k, _)| k == attr))
            {
                return Some(v.1.as_str());
            }
            cur = c.parent.as_deref();
            guard += 1;
            if guard > 64 {
                break;
            }
        }
        None
    }

    /// Default attributes of the actuator types along the class chain, the
    /// root class first (so later entries override earlier ones), each with
    /// the class it comes from.
    pub fn actuator_chain(&self, class: &str) -> Vec<ActuatorDefault> {
        let mut chain = Vec::new();
        let mut cur = Some(class);
        let mut guard = 0;
        while let Some(name) = cur {
            let Some(c) = self.classes.get(name) else {
                break;
            };
            let mut here = Vec::new();
            for tag in ACTUATOR_TAGS {
                if let Some(a) = c.attrs.get(*tag) {
                    here.push((tag.to_string(), a.clone(), name.to_string()));
                }
            }
            chain.push(here);
            cur = c.parent.as_deref();
            guard += 1;
            if guard > 64 {
                break;
            }
        }
        chain.into_iter().rev().flatten().collect()
    }
}

/// An element's attribute, else its class default.
pub fn attr<'a>(
    e: &'a Elem,
    defaults: &'a Defaults,
    class: &str,
    tag: &str,
    name: &str,
) -> Option<&'a str> {
    e.attr(name).or_else(|| defaults.get(class, tag, name))
}

/// The class an element uses.
pub fn class_of<'a>(e: &'a Elem, childclass: &'a str) -> &'a str {
    e.attr("class").unwrap_or(childclass)
}
