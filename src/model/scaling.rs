//! Subject scaling by the length-mass-fat law (SCIENCE.md E1-E4).
//!
//! Reference body (documented choice): a 50th-percentile European male of
//! height 1.77 m and mass 75 kg (BMI 23.9), fat fraction from E4 (0.215) and
//! `R_other` = 0.40, so that the reference muscle fraction is 0.385, the mean
//! skeletal-muscle fraction of adult men measured by MRI (Janssen et al.
//! 2000, J Appl Physiol 89:81-88: 38.4 %). Segment masses are taken to keep
//! the reference mass fractions (de Leva 1996), so every segment's mass
//! factor is k_m = M_subject / M_reference; a segment's length factor k_L is
//! the subject's measured length of its group (upper arm, forearm, ...) over
//! the segment's reference length, or the height ratio when not measured.

use super::error::ModelError;
use super::types::*;
use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

pub const REFERENCE_HEIGHT_M: f64 = 1.77;
pub const REFERENCE_MASS_KG: f64 = 75.0;
pub const REFERENCE_OTHER_FRACTION: f64 = 0.40;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sex {
    #[default]
    Male,
    Female,
}

impl Sex {
    /// The name files and tables use ("male", "female"; what `FromStr` and
    /// serde read).
    pub fn name(self) -> &'static str {
        match self {
            Sex::Male => "male",
            Sex::Female => "female",
        }
    }
}

impl std::str::FromStr for Sex {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "male" | "m" | "man" => Ok(Sex::Male),
            "female" | "f" | "woman" => Ok(Sex::Female),
            other => Err(format!("unknown sex '{other}' (male or female)")),
        }
    }
}

/// Fat fraction of body mass from BMI: E3 (women) and E4 (men). Clamped at 0
/// for very low BMI, where the quadratic fits turn negative.
pub fn fat_fraction_from_bmi(sex: Sex, bmi: f64) -> f64 {
    let r = match sex {
        Sex::Female => -0.08 + 0.0203 * bmi - 0.000156 * bmi * bmi,
        Sex::Male => -0.09 + 0.0149 * bmi - 0.00009 * bmi * bmi,
    };
    r.max(0.0)
}

/// The reference body used when a model file gives none.
pub fn default_reference() -> ReferenceInfo {
    let bmi = REFERENCE_MASS_KG / (REFERENCE_HEIGHT_M * REFERENCE_HEIGHT_M);
    ReferenceInfo {
        height_m: REFERENCE_HEIGHT_M,
        mass_kg: REFERENCE_MASS_KG,
        other_fraction: REFERENCE_OTHER_FRACTION,
        fat_fraction: fat_fraction_from_bmi(Sex::Male, bmi),
    }
}

/// Alias kept for readers looking for the reference body by its name.
pub type ReferenceBody = ReferenceInfo;

/// Measured segment lengths of a subject (metres); `None` = scale by height.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SubjectLengths {
    pub upper_arm_m: Option<f64>,
    pub forearm_m: Option<f64>,
    pub hand_m: Option<f64>,
    pub thorax_m: Option<f64>,
    pub thigh_m: Option<f64>,
    pub shank_m: Option<f64>,
}

impl SubjectLengths {
    pub fn get(&self, group: LengthGroup) -> Option<f64> {
        match group {
            LengthGroup::UpperArm => self.upper_arm_m,
            LengthGroup::Forearm => self.forearm_m,
            LengthGroup::Hand => self.hand_m,
            LengthGroup::Thorax => self.thorax_m,
            LengthGroup::Thigh => self.thigh_m,
            LengthGroup::Shank => self.shank_m,
        }
    }
}

/// A subject: the person the model is scaled to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Subject {
    pub sex: Sex,
    pub height_m: f64,
    pub mass_kg: f64,
    #[serde(default)]
    pub lengths: SubjectLengths,
    /// Kinetic strength factor multiplying every F0 (the elbow study used
    /// 2.34 for biceps subjects, 1.53 for triceps subjects, 1.22 for trunk).
    pub strength_factor: f64,
    /// Measured fat fraction; from BMI (E3/E4) when `None`.
    #[serde(default)]
    pub fat_fraction: Option<f64>,
}

impl Default for Subject {
    /// The reference body itself, strength factor 1: scaling is the identity.
    fn default() -> Self {
        Subject {
            sex: Sex::Male,
            height_m: REFERENCE_HEIGHT_M,
            mass_kg: REFERENCE_MASS_KG,
            lengths: SubjectLengths::default(),
            strength_factor: 1.0,
            fat_fraction: None,
        }
    }
}

impl Subject {
    pub fn bmi(&self) -> f64 {
        self.mass_kg / (self.height_m * self.height_m)
    }
    /// Fat fraction: measured, or E3/E4 from BMI.
    pub fn fat_fraction(&self) -> f64 {
        self.fat_fraction
            .unwrap_or_else(|| fat_fraction_from_bmi(self.sex, self.bmi()))
    }

    fn validate(&self) -> Result<(), ModelError> {
        let bad = |field: &'static str, message: String| {
            Err(ModelError::InvalidSubject { field, message })
        };
        if !(self.height_m.is_finite() && (0.5..=2.8).contains(&self.height_m)) {
            return bad(
                "height_m",
                format!("{} m is not a plausible height (0.5-2.8 m)", self.height_m),
            );
        }
        if !(self.mass_kg.is_finite() && (10.0..=400.0).contains(&self.mass_kg)) {
            return bad(
                "mass_kg",
                format!("{} kg is not a plausible mass (10-400 kg)", self.mass_kg),
            );
        }
        if !(self.strength_factor.is_finite() && self.strength_factor > 0.0) {
            return bad(
                "strength_factor",
                format!("must be positive, got {}", self.strength_factor),
            );
        }
        if let Some(f) = self.fat_fraction {
            if !(f.is_finite() && (0.0..0.9).contains(&f)) {
                return bad("fat_fraction", format!("must lie in [0, 0.9), got {f}"));
            }
        }
        let l = &self.lengths;
        for (field, v) in [
            ("upper_arm_m", l.upper_arm_m),
            ("forearm_m", l.forearm_m),
            ("hand_m", l.hand_m),
            ("thorax_m", l.thorax_m),
            ("thigh_m", l.thigh_m),
            ("shank_m", l.shank_m),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.01 && v < 2.0) {
                    return bad(field, format!("{v} m is not a plausible segment length"));
                }
            }
        }
        Ok(())
    }
}

/// Scale factors of one segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentScale {
    pub k_length: f64,
    pub k_mass: f64,
    /// Diagonal of S (E1), segment axes, long axis k_L, others sqrt(k_m/k_L).
    pub diag: DVec3,
}

/// Scale factors of every segment (ground: identity).
pub fn segment_scales(model: &Model, subject: &Subject) -> Vec<SegmentScale> {
    let k_mass = subject.mass_kg / model.reference.mass_kg;
    let k_height = subject.height_m / model.reference.height_m;
    model
        .segments
        .iter()
        .enumerate()
        .map(|(i, s)| {
            if i == GROUND {
                return SegmentScale {
                    k_length: 1.0,
                    k_mass: 1.0,
                    diag: DVec3::ONE,
                };
            }
            let k_length = s
                .length_group
                .and_then(|g| subject.lengths.get(g))
                .map(|l| l / s.length_m)
                .unwrap_or(k_height);
            let side = (k_mass / k_length).sqrt();
            let mut diag = DVec3::splat(side);
            diag[s.long_axis.index()] = k_length;
            SegmentScale {
                k_length,
                k_mass,
                diag,
            }
        })
        .collect()
}

/// Muscle-fraction ratio R_muscle1 / R_muscle0 of E2.
pub fn muscle_fraction_ratio(model: &Model, subject: &Subject) -> f64 {
    let r0 = 1.0 - model.reference.fat_fraction - model.reference.other_fraction;
    let r1 = (1.0 - subject.fat_fraction() - model.reference.other_fraction).max(0.0);
    r1 / r0
}

/// Scale a model to a subject (E1, E2). Strength of a muscle uses the mean
/// k_m/k_L of the segments its path points lie on (documented choice: a
/// muscle spanning upper arm and forearm scales with both).
pub fn scale_model(model: &Model, subject: &Subject) -> Result<Model, ModelError> {
    subject.validate()?;
    let scales = segment_scales(model, subject);
    let muscle_ratio = muscle_fraction_ratio(model, subject);
    let mut out = model.clone();
    for (i, seg) in out.segments.iter_mut().enumerate() {
        if i == GROUND {
            continue;
        }
        let sc = scales[i];
        if let Some(p) = seg.parent {
            seg.joint.position_in_parent_m *= scales[p].diag;
        }
        seg.com_m *= sc.diag;
        seg.inertia_kg_m2 = scale_inertia(seg.inertia_kg_m2, sc.k_mass, sc.diag);
        seg.mass_kg *= sc.k_mass;
        seg.length_m *= sc.k_length;
        for v in seg.visual.iter_mut().chain(seg.more_visuals.iter_mut()) {
            v.start_m = v.start_m.map(|p| p * sc.diag);
            v.end_m = v.end_m.map(|p| p * sc.diag);
            v.radius_m = v.radius_m.map(|r| r * (sc.k_mass / sc.k_length).sqrt());
            // Exact for meshes aligned with the segment axes, approximate
            // for rotated ones (a non-uniform scale does not commute with
            // the rotation).
            v.mesh_position_m *= sc.diag;
            // The factors' signs are kept: a negative one mirrors.
            v.mesh_scale *= (v.mesh_rotation.inverse() * sc.diag).abs();
        }
    }
    for w in &mut out.wraps {
        let d = scales[w.segment].diag;
        w.position_m *= d;
        // Radius: the mean scale across the axis (all three axes for a
        // sphere); length: the scale along the axis.
        w.radius_m *= match w.shape {
            WrapShape::Sphere => (d.x + d.y + d.z) / 3.0,
            WrapShape::Cylinder => {
                let a = w.axis.abs();
                let along = d.dot(a * a);
                ((d.x + d.y + d.z) - along) / 2.0
            }
        };
        if let Some(l) = w.length_m.as_mut() {
            let a = w.axis.abs();
            *l *= d.dot(a * a);
        }
    }
    for n in &mut out.nodes {
        n.position_m *= scales[n.segment].diag;
    }
    for m in &mut out.muscles {
        let mut segs: Vec<usize> = m
            .path
            .iter()
            .map(|p| p.segment)
            .filter(|&s| s != GROUND)
            .collect();
        segs.sort_unstable();
        segs.dedup();
        let ratio = if segs.is_empty() {
            1.0
        } else {
            segs.iter()
                .map(|&s| scales[s].k_mass / scales[s].k_length)
                .sum::<f64>()
                / segs.len() as f64
        };
        m.strength_n *= ratio * muscle_ratio * subject.strength_factor;
        for p in &mut m.path {
            let d = scales[p.segment].diag;
            p.position_m *= d;
            if let Some(mv) = p.moving.as_mut() {
                for (k, comp) in mv.components.iter_mut().enumerate() {
                    if let Some((_, f)) = comp {
                        *f = f.scaled(d[k]);
                    }
                }
            }
        }
        for w in &mut m.wraps {
            if let Some(side) = w.side.as_mut() {
                side.position_m *= scales[side.segment].diag;
            }
        }
    }
    out.reference = ReferenceInfo {
        height_m: subject.height_m,
        mass_kg: subject.mass_kg,
        other_fraction: model.reference.other_fraction,
        fat_fraction: subject.fat_fraction(),
    };
    Ok(out)
}

/// Inertia of a body whose points move r -> S r and whose mass scales by
/// k_m: exact through the second-moment matrix J = tr(I)/2 * 1 - I.
fn scale_inertia(inertia: DMat3, k_mass: f64, diag: DVec3) -> DMat3 {
    let trace = inertia.x_axis.x + inertia.y_axis.y + inertia.z_axis.z;
    let j = DMat3::from_diagonal(DVec3::splat(trace / 2.0)) - inertia;
    let s = DMat3::from_diagonal(diag);
    let j1 = (s * j * s) * k_mass;
    let t1 = j1.x_axis.x + j1.y_axis.y + j1.z_axis.z;
    DMat3::from_diagonal(DVec3::splat(t1)) - j1
}
