//! Region tags (and endurance-time joints) for imported muscles from their
//! names: an ordered list of glob patterns (`*` any run of characters, `?`
//! one character, matched case-insensitively), first match wins.
//!
//! The matcher is a few lines of code rather than a glob crate: only `*` and
//! `?` over short names are needed, and the crates made for file globbing
//! bring path semantics (separators, character classes) muscle names do not
//! have.
//!
//! Default map (documented choices; MyoSuite/OpenSim naming):
//! - `lower_back` (the trunk study's Table 2.2: multifidi and erector
//!   spinae, lumbar and thoracic parts): lumbar multifidus `MF*`,
//!   iliocostalis pars lumborum `IL_L*` and pars thoracis `IL_R*`,
//!   longissimus thoracis pars lumborum `LTpL*` and pars thoracis `LTpT*`,
//!   lumped erector spinae `ercspn*`, and quadratus lumborum `QL*` (a deep
//!   muscle of the lumbar back wall, extending and side-bending the lumbar
//!   spine);
//! - `upper_back` (the study's: trapezius only): `TRAP*`; rhomboids
//!   `RHOM*` -> `shoulder_girdle`;
//! - `abdomen` (the study's: rectus abdominis and obliquus externus):
//!   `rect_abd*`, `EO*`, `extobl*`; obliquus internus `IO*`, `intobl*` ->
//!   `obliquus_internus`; `transversus`: `TrA*`, `transv*`;
//! - `psoas`: `Ps_*`, `psoas*`, `PS*` (a hip flexor and lumbar stabiliser
//!   lying in front of the spine; it belongs to neither back nor abdomen);
//! - arm: `BIC*`, `BRA*`, `BRD*` -> `arm_flexor`; `TRI*`, `ANC*` ->
//!   `arm_extensor`; `DELT*`, `SUPSP*`, `INFSP*`, `SUBSC*`, `TMIN*`,
//!   `TMAJ*`, `PECM*`, `LAT*`, `CORB*` -> `shoulder`; `SUP` (supinator),
//!   `PT*`, `PQ*` -> `forearm`; `FCR*`, `FCU*`, `PL` -> `wrist_flexor`;
//!   `ECRL*`, `ECRB*`, `ECU*` -> `wrist_extensor`; finger and thumb muscles
//!   (`FDS*`, `FDP*`, `EDC*`, `EDM*`, `EIP*`, `EPL*`, `EPB*`, `FPL*`,
//!   `APL*`, `OP*`, `RI*`, `LU_*`, `UI_*`) -> `hand`.
//!
//! Unmatched muscles get region `other`.

use serde::Deserialize;

/// Region given to muscles no pattern matches.
pub const OTHER_REGION: &str = "other";

/// One rule: muscles whose name matches `pattern` get `region`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionRule {
    pub pattern: String,
    pub region: String,
    /// Endurance-time joint; default from the region (see [`endurance_joint_of`]).
    #[serde(default)]
    pub endurance_joint: Option<String>,
}

/// Ordered name-pattern rules; the first match wins.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionMap {
    pub rules: Vec<RegionRule>,
}

const DEFAULT_RULES: &[(&str, &str)] = &[
    ("MF*", "lower_back"),
    ("IL_L*", "lower_back"),
    ("LTpL*", "lower_back"),
    ("ercspn*", "lower_back"),
    ("QL*", "lower_back"),
    ("LTpT*", "lower_back"),
    ("IL_R*", "lower_back"),
    ("TRAP*", "upper_back"),
    ("RHOM*", "shoulder_girdle"),
    ("rect_abd*", "abdomen"),
    ("EO*", "abdomen"),
    ("IO*", "obliquus_internus"),
    ("extobl*", "abdomen"),
    ("intobl*", "obliquus_internus"),
    ("TrA*", "transversus"),
    ("transv*", "transversus"),
    ("Ps_*", "psoas"),
    ("psoas*", "psoas"),
    ("PS*", "psoas"),
    ("BIC*", "arm_flexor"),
    ("BRA*", "arm_flexor"),
    ("BRD*", "arm_flexor"),
    ("TRI*", "arm_extensor"),
    ("ANC*", "arm_extensor"),
    ("DELT*", "shoulder"),
    ("SUPSP*", "shoulder"),
    ("INFSP*", "shoulder"),
    ("SUBSC*", "shoulder"),
    ("TMIN*", "shoulder"),
    ("TMAJ*", "shoulder"),
    ("PECM*", "shoulder"),
    ("LAT*", "shoulder"),
    ("CORB*", "shoulder"),
    ("SUP", "forearm"),
    ("PT*", "forearm"),
    ("PQ*", "forearm"),
    ("FCR*", "wrist_flexor"),
    ("FCU*", "wrist_flexor"),
    ("PL", "wrist_flexor"),
    ("ECRL*", "wrist_extensor"),
    ("ECRB*", "wrist_extensor"),
    ("ECU*", "wrist_extensor"),
    ("FDS*", "hand"),
    ("FDP*", "hand"),
    ("EDC*", "hand"),
    ("EDM*", "hand"),
    ("EIP*", "hand"),
    ("EPL*", "hand"),
    ("EPB*", "hand"),
    ("FPL*", "hand"),
    ("APL*", "hand"),
    ("OP*", "hand"),
    ("RI*", "hand"),
    ("LU_*", "hand"),
    ("UI_*", "hand"),
];

impl Default for RegionMap {
    fn default() -> Self {
        RegionMap {
            rules: DEFAULT_RULES
                .iter()
                .map(|(p, r)| RegionRule {
                    pattern: (*p).into(),
                    region: (*r).into(),
                    endurance_joint: None,
                })
                .collect(),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRegionFile {
    /// Put these rules before the defaults (true) or replace them (false).
    #[serde(default = "yes")]
    keep_defaults: bool,
    #[serde(default)]
    rules: Vec<RegionRule>,
}

fn yes() -> bool {
    true
}

impl RegionMap {
    /// Region and endurance joint of a muscle, or `None` when no rule matches.
    pub fn lookup(&self, name: &str) -> Option<(&str, Option<&str>)> {
        self.rules
            .iter()
            .find(|r| glob_match(&r.pattern, name))
            .map(|r| (r.region.as_str(), r.endurance_joint.as_deref()))
    }

    /// Read a region map from TOML: `[[rules]] pattern = "..", region = ".."`
    /// (optional `endurance_joint`), tried before the defaults unless
    /// `keep_defaults = false`.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, crate::model::ModelError> {
        let raw: RawRegionFile = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| crate::model::line_at(text, s.start))
                .unwrap_or(1);
            crate::model::ModelError::Syntax {
                file: file.to_string(),
                line,
                message: e.message().trim().to_string(),
            }
        })?;
        for r in &raw.rules {
            if r.pattern.is_empty() || r.region.trim().is_empty() {
                return Err(crate::model::ModelError::Invalid {
                    file: file.to_string(),
                    line: 1,
                    item: format!("rule '{}'", r.pattern),
                    message: "pattern and region must not be empty".into(),
                });
            }
        }
        let mut rules = raw.rules;
        if raw.keep_defaults {
            rules.extend(RegionMap::default().rules);
        }
        Ok(RegionMap { rules })
    }
}

/// Endurance-time joint (E13) of a region: `elbow` for the arm flexors and
/// extensors, `shoulder`, `trunk` for back, abdomen and psoas, `grip` for
/// forearm, wrist and hand; `None` (general) otherwise.
pub fn endurance_joint_of(region: &str) -> Option<&'static str> {
    match region {
        "arm_flexor" | "arm_extensor" => Some("elbow"),
        "shoulder" => Some("shoulder"),
        "lower_back" | "upper_back" | "abdomen" | "transversus" | "psoas" | "obliquus_internus"
        | "latissimus" => Some("trunk"),
        "shoulder_girdle" => Some("shoulder"),
        "forearm" | "wrist_flexor" | "wrist_extensor" | "hand" => Some("grip"),
        _ => None,
    }
}

/// Case-insensitive glob match with `*` and `?`.
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().flat_map(char::to_lowercase).collect();
    let n: Vec<char> = name.chars().flat_map(char::to_lowercase).collect();
    // Iterative matching with one backtrack point for the last '*'.
    let (mut i, mut j) = (0usize, 0usize);
    let mut star: Option<(usize, usize)> = None;
    while j < n.len() {
        match p.get(i) {
            Some('*') => {
                star = Some((i, j));
                i += 1;
            }
            Some(&c) if c == '?' || c == n[j] => {
                i += 1;
                j += 1;
            }
            _ => match star {
                Some((si, sj)) => {
                    i = si + 1;
                    j = sj + 1;
                    star = Some((si, sj + 1));
                }
                None => return false,
            },
        }
    }
    p[i..].iter().all(|&c| c == '*')
}
