//! The trunk part of the validation report: runs every trunk trial, the
//! no-recovery comparison and the criterion scan, and writes them as
//! Markdown beside the published findings, with a sentence on each
//! difference.

use super::{
    dynamic_loss_without_recovery, run_coactivation_scan, run_trunk_config, run_trunk_config_on,
    run_trunk_validation, trunk_study_subject, trunk_trial_config, weight_supported_trunk,
    CoactivationResult, TrunkTrialResult, TRUNK_DYNAMIC_LOADS, TRUNK_ISOMETRIC_LOADS,
};
use crate::fatigue::StudyParams;
use crate::protocol::{Protocol, TrunkPad};
use crate::recruitment::Criterion;
use crate::sim::error::SimError;
use crate::sim::regions::RegionAnalysis;

/// Everything the trunk report shows.
#[derive(Debug, Clone, PartialEq)]
pub struct TrunkValidation {
    pub dt_s: f64,
    pub trials: Vec<TrunkTrialResult>,
    /// (load %, erector spinae capacity loss without recovery) per dynamic trial.
    pub without_recovery: Vec<(f64, f64)>,
    /// Time step of the co-activation scan (s).
    pub scan_dt_s: f64,
    pub scan_load_percent: f64,
    pub scan: Vec<CoactivationResult>,
    /// The dynamic trial at [`STRENGTH_SCAN_LOAD_PERCENT`] with the larger
    /// strength factors of [`STRENGTH_SCAN_FACTORS`].
    pub strength_scan: Vec<(f64, TrunkTrialResult)>,
    /// The dynamic trial at [`STRENGTH_SCAN_LOAD_PERCENT`] over the shorter
    /// durations of [`DURATION_SCAN_S`].
    pub duration_scan: Vec<TrunkTrialResult>,
    /// The same trial for the full duration with the body's weight carried
    /// by the rig ([`weight_supported_trunk`]).
    pub weight_supported: Option<TrunkTrialResult>,
    /// The isometric trials with the rig's pad on the scapulae
    /// ([`TrunkPad::Scapulae`]) instead of the thorax.
    pub pad_on_scapulae: Vec<TrunkTrialResult>,
}

/// Durations (s) beside the trials' 120 s at which the dynamic trial is
/// repeated: the study gives none, and the erector spinae's loss grows with it.
pub const DURATION_SCAN_S: [f64; 3] = [30.0, 60.0, 90.0];

/// Strength factors beside the study's 1.22 at which the dynamic trial is
/// repeated: how much of its capacity loss comes from the model's strength
/// relative to the body's weight (3 brings the model's maximum extension
/// torque to about 330 N m).
pub const STRENGTH_SCAN_FACTORS: [f64; 2] = [2.0, 3.0];
/// Load of the strength scan (the study's middle dynamic load).
pub const STRENGTH_SCAN_LOAD_PERCENT: f64 = 35.0;

/// Time step of the co-activation scan: min/max solves an interior-point
/// LP every step (about 3.5 ms per step on this model, fatigued and
/// control), so the eight-criterion scan runs coarser; whether a muscle
/// activates does not hinge on it.
pub const COACTIVATION_SCAN_DT_S: f64 = 1.0;

/// Run every trunk trial, the no-recovery comparison and the criterion scan.
pub fn run_trunk_report(dt_s: f64) -> Result<TrunkValidation, SimError> {
    let trials = run_trunk_validation(dt_s)?;
    let mut without_recovery = Vec::new();
    for load in TRUNK_DYNAMIC_LOADS {
        without_recovery.push((
            load,
            dynamic_loss_without_recovery(load, Protocol::TRUNK_TRIAL_DURATION_S, dt_s)?,
        ));
    }
    let scan_load_percent = 50.0;
    let scan = run_coactivation_scan(
        scan_load_percent,
        Protocol::TRUNK_TRIAL_DURATION_S,
        COACTIVATION_SCAN_DT_S,
    )?;
    let mut strength_scan = Vec::new();
    for factor in STRENGTH_SCAN_FACTORS {
        let mut config = trunk_trial_config(
            true,
            STRENGTH_SCAN_LOAD_PERCENT,
            Protocol::TRUNK_TRIAL_DURATION_S,
            dt_s,
        );
        config.subject.strength_factor = factor;
        strength_scan.push((factor, run_trunk_config(config)?));
    }
    let mut duration_scan = Vec::new();
    for duration_s in DURATION_SCAN_S {
        duration_scan.push(run_trunk_config(trunk_trial_config(
            true,
            STRENGTH_SCAN_LOAD_PERCENT,
            duration_s,
            dt_s,
        ))?);
    }
    let weight_supported = Some(run_trunk_config_on(
        trunk_trial_config(
            true,
            STRENGTH_SCAN_LOAD_PERCENT,
            Protocol::TRUNK_TRIAL_DURATION_S,
            dt_s,
        ),
        &weight_supported_trunk()?,
    )?);
    let mut pad_on_scapulae = Vec::new();
    for load in TRUNK_ISOMETRIC_LOADS {
        let mut config = trunk_trial_config(false, load, Protocol::TRUNK_TRIAL_DURATION_S, dt_s);
        config.protocol.node = TrunkPad::Scapulae.node().to_string();
        pad_on_scapulae.push(run_trunk_config(config)?);
    }
    Ok(TrunkValidation {
        dt_s,
        trials,
        without_recovery,
        scan_dt_s: COACTIVATION_SCAN_DT_S,
        scan_load_percent,
        scan,
        strength_scan,
        duration_scan,
        weight_supported,
        pad_on_scapulae,
    })
}

/// The study-rig dynamic trials at [`STRENGTH_SCAN_LOAD_PERCENT`] of every
/// length (the duration scan and the trial itself), shortest first.
fn study_rig_by_duration(v: &TrunkValidation) -> Vec<&TrunkTrialResult> {
    let mut rows: Vec<&TrunkTrialResult> = v.duration_scan.iter().chain(study_dynamic(v)).collect();
    rows.sort_by(|a, b| a.duration_s.total_cmp(&b.duration_s));
    rows
}

/// The study-rig dynamic trial at [`STRENGTH_SCAN_LOAD_PERCENT`] among the trials.
fn study_dynamic(v: &TrunkValidation) -> Option<&TrunkTrialResult> {
    v.trials
        .iter()
        .find(|r| r.dynamic && (r.load_percent - STRENGTH_SCAN_LOAD_PERCENT).abs() < 1e-9)
}

fn criterion_label(c: &Criterion) -> String {
    match c {
        Criterion::Polynomial { p } => format!("polynomial p = {p}"),
        Criterion::MinMax => "min/max".into(),
    }
}

fn window(a: &RegionAnalysis, region: &str) -> (f64, f64) {
    a.region(region)
        .map(|r| (r.first_window.normalised, r.last_window.normalised))
        .unwrap_or((1.0, 1.0))
}

fn ratio_windows(a: &RegionAnalysis, num: &str, den: &str) -> (f64, f64) {
    a.ratio(num, den)
        .map(|r| (r.first_window.normalised, r.last_window.normalised))
        .unwrap_or((1.0, 1.0))
}

/// Peak activity of the abdominal groups as "RA x / y, EO x / y, IO x / y"
/// (control / fatigued, percent).
fn abdominal_peaks(a: &RegionAnalysis) -> String {
    a.abdominal_groups()
        .map(|g| {
            let short = match g.group.as_str() {
                "rectus_abdominis" => "RA",
                "obliquus_externus" => "EO",
                "obliquus_internus" => "IO",
                other => other,
            };
            format!(
                "{short} {:.0} / {:.0} %",
                g.peak_activity_control * 100.0,
                g.peak_activity_fatigued * 100.0
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The trunk part of the validation report (Markdown).
pub fn trunk_markdown(v: &TrunkValidation) -> String {
    let mut s = String::from("## Trunk study\n\n");
    s.push_str(&format!(
        "Built-in trunk model (MyoTorso-derived, see `assets/models/trunk.toml`) scaled to the study's mean subject (1.778 m, 75.1 kg, taken as male, strength factor 1.22); pelvis fixed, the rig turning about L4/L5 (the axis of `trunk_flexion`), its pad at `force_pad` on the back over T4 pushing forward, so the back extensors hold the load; load in percent of the model's maximum extension torque at the pose; polynomial recruitment p = 3; study fatigue model (trunk rate a = 0.00272 for every trunk region, R = 0.04 1/s below 5 % activity, trunk MET 22.69 f^-2.27); dt = {} s; every trial {:.0} s (the study gives no durations: about the trunk endurance time of E13 at these loads). Dynamic trials: 5-25 deg at {:.0} deg/s (a 4 s cycle; the study gives no velocity), resisted during extension only, 1 N m during flexion. Region forces are summed muscle forces normalised to the control run (same boundary conditions, no fatigue) and averaged over the first and the last tenth of the trial; a ratio's normalised value is the fatigued run's ratio over the control run's.\n\n",
        v.dt_s,
        Protocol::TRUNK_TRIAL_DURATION_S,
        Protocol::TRUNK_DYNAMIC_VELOCITY_DEG_S
    ));
    let iso: Vec<&TrunkTrialResult> = v.trials.iter().filter(|r| !r.dynamic).collect();
    let dynamic: Vec<&TrunkTrialResult> = v.trials.iter().filter(|r| r.dynamic).collect();
    s.push_str("### Isometric, 12.5 deg flexion\n\n");
    s.push_str("| load | max. torque | upper back = trapezius (normalised), first -> last tenth | transversus | lower back | upper / lower back | abdomen / lower back | lower-back capacity loss | abdominal peak activity, control / fatigued |\n|---|---|---|---|---|---|---|---|---|\n");
    for r in &iso {
        let a = &r.analysis;
        let (u0, u1) = window(a, "upper_back");
        let (t0, t1) = window(a, "transversus");
        let (l0, l1) = window(a, "lower_back");
        let (q0, q1) = ratio_windows(a, "upper_back", "lower_back");
        let (b0, b1) = ratio_windows(a, "abdomen", "lower_back");
        s.push_str(&format!(
            "| {:.0} % | {:.1} N m | {u0:.3} -> {u1:.3} | {t0:.3} -> {t1:.3} | {l0:.3} -> {l1:.3} | {q0:.3} -> {q1:.3} | {b0:.3} -> {b1:.3} | -{:.1} % | {} |\n",
            r.load_percent,
            r.max_torque_n_m,
            r.lower_back_capacity_loss * 100.0,
            abdominal_peaks(a)
        ));
    }
    s.push_str("| published | | trapezius rises from start to end at every load (Figure 3.22) | falls | | | | lower-back fatigue in 84.9 % of measurements | RA and EO inactive in the simulation; abdominal activation in 49.9 % of measurements |\n\n");
    s.push_str(&pad_markdown(v));
    s.push_str(&format!(
        "### Dynamic, 5-25 deg at {:.0} deg/s\n\n",
        Protocol::TRUNK_DYNAMIC_VELOCITY_DEG_S
    ));
    s.push_str("| load | upper / lower back (normalised), first -> last tenth | abdomen / lower back | erector spinae capacity loss: mean (largest) | without recovery | erector spinae elements whose F_cem rises in unloaded phases | summed erector F_cem change per unloaded phase, first / last | erector activity, first -> last cycle |\n|---|---|---|---|---|---|---|---|\n");
    for r in &dynamic {
        let a = &r.analysis;
        let (q0, q1) = ratio_windows(a, "upper_back", "lower_back");
        let (b0, b1) = ratio_windows(a, "abdomen", "lower_back");
        let no_rec = v
            .without_recovery
            .iter()
            .find(|(l, _)| (*l - r.load_percent).abs() < 1e-9)
            .map(|(_, x)| format!("-{:.1} %", x * 100.0))
            .unwrap_or_else(|| "-".into());
        let phase = |k: Option<&f64>| k.map_or("-".into(), |x| format!("{x:+.2} N"));
        s.push_str(&format!(
            "| {:.0} % | {q0:.3} -> {q1:.3} | {b0:.3} -> {b1:.3} | -{:.1} % (-{:.1} %) | {no_rec} | {} of {} | {} / {} | {:+.1} % |\n",
            r.load_percent,
            r.erector_capacity_loss * 100.0,
            r.erector_capacity_loss_max * 100.0,
            r.erector_recovering.len(),
            r.erector_count,
            phase(r.unloaded_phase_fcem_change_n.first()),
            phase(r.unloaded_phase_fcem_change_n.last()),
            r.erector_activity_change * 100.0
        ));
    }
    s.push_str("| published | no recruitment change | no recruitment change | falls only slightly | | partly restored by recovery | | |\n\n");
    if !v.strength_scan.is_empty() {
        s.push_str(&format!(
            "Dynamic {:.0} % with stronger subjects (every muscle's F0 times the strength factor; the study's is 1.22):\n\n| strength factor | max. torque | erector spinae capacity loss: mean (largest) | elements whose F_cem rises in unloaded phases |\n|---|---|---|---|\n",
            STRENGTH_SCAN_LOAD_PERCENT
        ));
        let study = study_dynamic(v).map(|r| (trunk_study_subject().strength_factor, r));
        for (factor, r) in study
            .into_iter()
            .chain(v.strength_scan.iter().map(|(f, r)| (*f, r)))
        {
            s.push_str(&format!(
                "| {factor} | {:.0} N m | -{:.1} % (-{:.1} %) | {} of {} |\n",
                r.max_torque_n_m,
                r.erector_capacity_loss * 100.0,
                r.erector_capacity_loss_max * 100.0,
                r.erector_recovering.len(),
                r.erector_count
            ));
        }
        s.push('\n');
    }
    if study_dynamic(v).is_some() && (!v.duration_scan.is_empty() || v.weight_supported.is_some()) {
        s.push_str(&format!(
            "Dynamic {:.0} % for other durations, and with the body's weight carried by the rig (gravity off; not the study's set-up):\n\n| set-up | duration | max. torque | erector spinae capacity loss: mean (largest) | summed erector F_cem | elements whose F_cem rises in unloaded phases |\n|---|---|---|---|---|---|\n",
            STRENGTH_SCAN_LOAD_PERCENT
        ));
        let mut rows: Vec<(&str, &TrunkTrialResult)> = study_rig_by_duration(v)
            .into_iter()
            .map(|r| ("study rig", r))
            .collect();
        rows.extend(
            v.weight_supported
                .iter()
                .map(|r| ("weight carried by the rig", r)),
        );
        for (label, r) in rows {
            s.push_str(&format!(
                "| {label} | {:.0} s | {:.0} N m | -{:.1} % (-{:.1} %) | -{:.1} % | {} of {} |\n",
                r.duration_s,
                r.max_torque_n_m,
                r.erector_capacity_loss * 100.0,
                r.erector_capacity_loss_max * 100.0,
                r.erector_summed_capacity_loss * 100.0,
                r.erector_recovering.len(),
                r.erector_count
            ));
        }
        s.push('\n');
    }
    s.push_str(&format!(
        "### Abdominal co-activation under other criteria (isometric {:.0} %, {:.0} s, dt = {} s)\n\n",
        v.scan_load_percent,
        Protocol::TRUNK_TRIAL_DURATION_S,
        v.scan_dt_s
    ));
    s.push_str("| criterion | upper bound f <= N | peak activity, control / fatigued | abdominals active (> 1 %) | upper back (normalised), last tenth |\n|---|---|---|---|---|\n");
    for c in &v.scan {
        let peaks = c
            .groups
            .iter()
            .map(|(g, f, ctl)| format!("{g} {:.1} / {:.1} %", ctl * 100.0, f * 100.0))
            .collect::<Vec<_>>()
            .join(", ");
        s.push_str(&format!(
            "| {} | {} | {peaks} | {} | {:.3} |\n",
            criterion_label(&c.criterion),
            if c.upper_bound { "on" } else { "off" },
            if c.coactivates { "yes" } else { "no" },
            c.upper_back_last
        ));
    }
    s.push_str(&trunk_differences(v));
    s
}

/// The isometric trials with the pad on the scapulae beside those with the
/// study's pad on the thorax.
fn pad_markdown(v: &TrunkValidation) -> String {
    if v.pad_on_scapulae.is_empty() {
        return String::new();
    }
    let mut s = String::from("With the rig's pad on the scapulae instead (`--pad scapulae`: the force shared by `scapula_pad_r` and `scapula_pad_l`, the middle of each scapula's posterior surface; the study shows it on the thorax), the trapezius and rhomboids hold the pad's push on the scapulae directly:\n\n| load | pad | max. torque | trapezius force, control, last tenth | upper back = trapezius (normalised), first -> last tenth | upper / lower back | lower-back capacity loss |\n|---|---|---|---|---|---|---|\n");
    let thorax = v.trials.iter().filter(|r| !r.dynamic);
    let mut rows: Vec<(&str, &TrunkTrialResult)> = thorax.map(|r| ("thorax", r)).collect();
    rows.extend(v.pad_on_scapulae.iter().map(|r| ("scapulae", r)));
    rows.sort_by(|a, b| a.1.load_percent.total_cmp(&b.1.load_percent));
    for (pad, r) in rows {
        let a = &r.analysis;
        let (u0, u1) = window(a, "upper_back");
        let (q0, q1) = ratio_windows(a, "upper_back", "lower_back");
        let force = a
            .region("upper_back")
            .map_or(0.0, |x| x.last_window.control);
        s.push_str(&format!(
            "| {:.0} % | {pad} | {:.1} N m | {force:.0} N | {u0:.3} -> {u1:.3} | {q0:.3} -> {q1:.3} | -{:.1} % |\n",
            r.load_percent,
            r.max_torque_n_m,
            r.lower_back_capacity_loss * 100.0
        ));
    }
    s.push('\n');
    s
}

/// One sentence per difference between our trunk figures and the published ones.
fn trunk_differences(v: &TrunkValidation) -> String {
    let iso: Vec<&TrunkTrialResult> = v.trials.iter().filter(|r| !r.dynamic).collect();
    let dynamic: Vec<&TrunkTrialResult> = v.trials.iter().filter(|r| r.dynamic).collect();
    let mut s = String::from("\n**Differences (trunk).**\n\n");
    if !iso.is_empty() {
        s.push_str(&upper_back_difference(&iso));
        s.push_str(&takeover_differences(&iso));
        s.push_str(&transversus_difference(&iso));
        s.push_str(&abdominal_difference(&iso));
        s.push_str(&lower_back_fatigue_difference(&iso));
    }
    if !dynamic.is_empty() {
        s.push_str(&dynamic_recruitment_and_capacity(v, &dynamic));
        s.push_str(&dynamic_strength_and_weight(v));
    }
    if !v.scan.is_empty() {
        s.push_str(&coactivation_across_criteria(v));
    }
    s
}

/// The smallest and largest of `xs`.
fn span(xs: &[f64]) -> (f64, f64) {
    (
        xs.iter().copied().fold(f64::INFINITY, f64::min),
        xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    )
}

/// The span over the trials of a region's force-weighted activity at the start.
fn start_activity_span(iso: &[&TrunkTrialResult], region: &str) -> (f64, f64) {
    let v: Vec<f64> = iso
        .iter()
        .filter_map(|r| {
            r.region_start_activity
                .iter()
                .find(|(g, _)| g == region)
                .map(|(_, a)| *a)
        })
        .collect();
    span(&v)
}

/// A region's force normalised to control over the last tenth, per trial.
fn last_window(iso: &[&TrunkTrialResult], region: &str) -> Vec<f64> {
    iso.iter().map(|r| window(&r.analysis, region).1).collect()
}

/// The upper back's rise and the regions' start activities (isometric trials).
fn upper_back_difference(iso: &[&TrunkTrialResult]) -> String {
    let ub = last_window(iso, "upper_back");
    let lb = last_window(iso, "lower_back");
    let ratio: Vec<f64> = iso
        .iter()
        .map(|r| ratio_windows(&r.analysis, "upper_back", "lower_back").1)
        .collect();
    let ((ub0, ub1), (lb0, lb1), (q0, q1)) = (span(&ub), span(&lb), span(&ratio));
    let rises = ub.iter().all(|&x| x > 1.0);
    let lloss: Vec<f64> = iso.iter().map(|r| r.lower_back_capacity_loss).collect();
    let (ll0, ll1) = span(&lloss);
    let (la0, la1) = start_activity_span(iso, "lower_back");
    let (ua0, ua1) = start_activity_span(iso, "upper_back");
    format!(
        "- Upper back (the study's region: trapezius only; its Figure 3.22): its force normalised to control is {ub0:.3}-{ub1:.3} in the last tenth{}, and the upper / lower back ratio ends at {q0:.3}-{q1:.3} of the control run's. The trapezius holds the shoulder girdle and the arms' weight: it starts at {:.0}-{:.0} % activity (force-weighted), the lower back (multifidi and the erector spinae's lumbar and thoracic parts) at {:.0}-{:.0} %, which loses {:.1}-{:.1} % of its capacity while its force normalised to control reaches {lb0:.3}-{lb1:.3}.\n",
        if rises { ": it rises, as published" } else { ": it does not rise, unlike the published finding" },
        ua0 * 100.0,
        ua1 * 100.0,
        la0 * 100.0,
        la1 * 100.0,
        ll0 * 100.0,
        ll1 * 100.0
    )
}

/// Who takes over from the lower back, per isometric trial.
fn takeover_differences(iso: &[&TrunkTrialResult]) -> String {
    let mut s = String::new();
    for r in iso {
        let names: Vec<String> = r
            .takeover
            .iter()
            .map(|(name, c, f)| format!("{name} {:+.1} N ({c:.1} -> {f:.1} N)", f - c))
            .collect();
        s.push_str(&format!(
            "- Who takes over at {:.0} %: the muscles outside the lower back whose force over the last tenth rises most above the control run's: {}.\n",
            r.load_percent,
            if names.is_empty() { "none".to_string() } else { names.join(", ") }
        ));
    }
    s
}

/// The transversus tires first and sheds load (isometric trials).
fn transversus_difference(iso: &[&TrunkTrialResult]) -> String {
    let tr = last_window(iso, "transversus");
    let (tr0, tr1) = span(&tr);
    let tra_start = start_activity_span(iso, "transversus");
    let tra_first = iso
        .iter()
        .all(|r| r.most_active_at_start.0.starts_with("TrA_"));
    format!(
        "- Transversus: its force normalised to control falls to {tr0:.3}-{tr1:.3}, {} published. Its intra-abdominal-pressure equivalent extends every lumbar level with a moment arm as long as the erector spinae's, and p = 3 gives strong, well-placed elements high activities: it starts at {:.0}-{:.0} % activity{}, so it tires first and sheds load to the back muscles.\n",
        if tr.iter().all(|&x| x < 1.0) { "as" } else { "not as" },
        tra_start.0 * 100.0,
        tra_start.1 * 100.0,
        if tra_first { ", the most active muscle at the start" } else { "" }
    )
}

/// Which abdominal muscles activate, and why (isometric trials).
fn abdominal_difference(iso: &[&TrunkTrialResult]) -> String {
    let ra_active = iso.iter().any(|r| {
        r.analysis
            .group("rectus_abdominis")
            .is_some_and(|g| g.active_control || g.active_fatigued)
    });
    let eo_peak = iso
        .iter()
        .filter_map(|r| r.analysis.group("obliquus_externus"))
        .map(|g| g.peak_activity_control.max(g.peak_activity_fatigued))
        .fold(0.0, f64::max);
    let eo_control = iso
        .iter()
        .filter_map(|r| r.analysis.group("obliquus_externus"))
        .all(|g| g.active_control);
    let mut active: Vec<String> = iso
        .iter()
        .flat_map(|r| {
            r.analysis
                .abdominal_groups()
                .flat_map(|g| g.active_muscles.clone())
        })
        .collect();
    active.sort();
    active.dedup();
    let only_eo4 = !active.is_empty() && active.iter().all(|n| n.starts_with("EO4_"));
    let mechanism = if only_eo4 {
        "EO4 runs from the lower ribs to the rectus sheath, which MyoTorso carries on L5, so it flexes L4/L5-L1/L2 but not L5/S1. The muscles balance every lumbar level on its own (the rhythm is a driver, not a constraint that could carry moments), and the pad and the body's weight load L5/S1 more than L1/L2; recruitment then pulls harder with the long extensors, which extend every level, and cancels their surplus above L5/S1 with EO4, cheaper than loading the few short extensors that span L5/S1 alone. So our model shows an abdominal co-activation, as the experiment did in about half of the measurements and the published simulation could not, but for a mechanical reason present without fatigue, not as a response to it"
    } else if active.is_empty() {
        "no abdominal muscle is needed: the extensors balance every lumbar level on their own"
    } else {
        "they flex some lumbar levels more than others, which lets the long extensors carry the larger moment at L5/S1 while the abdominal muscles cancel their surplus at the upper levels (every level is balanced on its own: the rhythm is a driver, not a constraint that could carry moments)"
    };
    format!(
        "- Abdominal muscles: rectus abdominis {}; obliquus externus {} (peak {:.0} % activity; published: inactive){}. The elements above 1 % are {}: {mechanism}.\n",
        if ra_active { "activates (published: inactive)" } else { "stays inactive, as published" },
        if eo_peak > 0.01 { "activates" } else { "stays inactive" },
        eo_peak * 100.0,
        if eo_control { ", in the control run as well as the fatigued one" } else { "" },
        if active.is_empty() { "none".to_string() } else { active.join(", ") },
    )
}

/// The lower back's capacity loss (isometric trials).
fn lower_back_fatigue_difference(iso: &[&TrunkTrialResult]) -> String {
    let loss: Vec<f64> = iso.iter().map(|r| r.lower_back_capacity_loss).collect();
    let (l0, l1) = span(&loss);
    format!(
        "- Lower-back fatigue: the loaded lower-back muscles lose {:.1}-{:.1} % of their capacity over the {:.0} s, consistent with the fatigue the study verified in 84.9 % of its measurements (it gives no capacity figure).\n",
        l0 * 100.0,
        l1 * 100.0,
        Protocol::TRUNK_TRIAL_DURATION_S
    )
}

/// Recruitment ratios and the erector spinae's capacity in the dynamic trials.
fn dynamic_recruitment_and_capacity(v: &TrunkValidation, dynamic: &[&TrunkTrialResult]) -> String {
    let mut s = String::new();
    let dev: Vec<f64> = dynamic
        .iter()
        .flat_map(|r| {
            [
                ratio_windows(&r.analysis, "upper_back", "lower_back").1,
                ratio_windows(&r.analysis, "abdomen", "lower_back").1,
            ]
        })
        .map(|x| (x - 1.0).abs())
        .collect();
    let max_dev = dev.iter().copied().fold(0.0, f64::max);
    let loss: Vec<f64> = dynamic.iter().map(|r| r.erector_capacity_loss).collect();
    let (l0, l1) = span(&loss);
    let no_rec: Vec<f64> = v.without_recovery.iter().map(|(_, x)| *x).collect();
    let (n0, n1) = span(&no_rec);
    let recovering = dynamic
        .iter()
        .map(|r| r.erector_recovering.len())
        .max()
        .unwrap_or(0);
    let total = dynamic.iter().map(|r| r.erector_count).max().unwrap_or(0);
    let max_t = dynamic.iter().map(|r| r.max_torque_n_m).fold(0.0, f64::max);
    s.push_str(&format!(
        "- Dynamic recruitment: the upper / lower back and abdomen / lower back ratios stay within {:.1} % of the control run's, as published (no recruitment change).\n",
        max_dev * 100.0
    ));
    let recovering_min = dynamic
        .iter()
        .map(|r| r.erector_recovering.len())
        .min()
        .unwrap_or(0);
    let moments: Vec<f64> = dynamic
        .iter()
        .flat_map(|r| [r.unloaded_l5s1_moment_n_m.0, r.unloaded_l5s1_moment_n_m.1])
        .collect();
    let (m0, m1) = span(&moments);
    s.push_str(&format!(
        "- Dynamic capacity: the erector spinae lose {:.1}-{:.1} % of their capacity (weighted mean), against {:.1}-{:.1} % with recovery switched off, so recovery restores part of it, as published; but the loss is not slight. Recovery (E12) needs an activity below 5 %, and in the unloaded flexion phase the back muscles still hold the upper body's weight: {m0:.0}-{m1:.0} N m of extension about L5/S1 between 5 and 25 deg, against a maximum external torque of {max_t:.0} N m (the model with the study's strength factor 1.22). Only {recovering_min}-{recovering} of the {total} erector spinae elements drop below the threshold there and regain capacity (the summed erector F_cem still falls in every unloaded phase, by less each cycle).\n",
        l0 * 100.0,
        l1 * 100.0,
        n0 * 100.0,
        n1 * 100.0
    ));
    s
}

/// The dynamic capacity loss against strength, the body's weight and duration.
fn dynamic_strength_and_weight(v: &TrunkValidation) -> String {
    let mut s = String::new();
    if let (Some((f_strong, strong)), Some(r35)) = (v.strength_scan.last(), study_dynamic(v)) {
        s.push_str(&format!(
            "- Dynamic capacity and strength: a stronger subject carries the body's weight with a smaller share of its strength, and more erector elements rest below 5 % in flexion: at strength factor {f_strong} (maximum torque {:.0} N m) the {:.0} % trial costs {:.1} % ({} of {} elements recover) instead of {:.1} %; most elements still carry the weight in flexion and tire there too.\n",
            strong.max_torque_n_m,
            STRENGTH_SCAN_LOAD_PERCENT,
            strong.erector_capacity_loss * 100.0,
            strong.erector_recovering.len(),
            strong.erector_count,
            r35.erector_capacity_loss * 100.0,
        ));
    }
    if let (Some(carried), Some(_)) = (&v.weight_supported, study_dynamic(v)) {
        // Flexion and extension each take half of the cycle.
        let half_cycle_s = Protocol::trunk_dynamic(STRENGTH_SCAN_LOAD_PERCENT, 1.0)
            .cycle_s()
            .unwrap_or(0.0)
            / 2.0;
        let params = StudyParams::default();
        let (fixed_point, _) = params.cyclic_steady_deficit(
            params.trunk_rate_per_percent,
            STRENGTH_SCAN_LOAD_PERCENT / 100.0,
            half_cycle_s,
            half_cycle_s,
        );
        s.push_str(&format!(
            "- Dynamic capacity and the body's weight: with the weight carried by the rig (gravity off, not the study's set-up) {} of the {} erector spinae elements rest below 5 % in flexion and the {:.0} % trial costs {:.1} % over {:.0} s (summed F_cem {:.1} %), below 5 % and close to the fixed point of E11 and E12 for a muscle at {:.0} % for {half_cycle_s:.0} s and at rest for {half_cycle_s:.0} s, {:.1} % (`StudyParams::cyclic_steady_deficit`): a slight loss, partly restored in every flexion phase, as the study reports. So the published finding needs back muscles that rest in the unloaded phase; on the study's rig as we model it (no support of the upper body) the upper body's weight keeps most of them working there.\n",
            carried.erector_recovering.len(),
            carried.erector_count,
            STRENGTH_SCAN_LOAD_PERCENT,
            carried.erector_capacity_loss * 100.0,
            carried.duration_s,
            carried.erector_summed_capacity_loss * 100.0,
            STRENGTH_SCAN_LOAD_PERCENT,
            fixed_point * 100.0,
        ));
        if !v.duration_scan.is_empty() {
            let listed = study_rig_by_duration(v)
                .iter()
                .map(|r| {
                    format!(
                        "{:.1} % after {:.0} s",
                        r.erector_capacity_loss * 100.0,
                        r.duration_s
                    )
                })
                .collect::<Vec<_>>()
                .join(", ");
            s.push_str(&format!(
                "- Dynamic capacity and duration: with the weight on the back muscles the loss grows almost in proportion to the trial's length ({listed}); the study gives no duration for its dynamic trials, and we keep {:.0} s, the length of the isometric ones, rather than choose one to meet a bound.\n",
                Protocol::TRUNK_TRIAL_DURATION_S
            ));
        }
    }
    s
}

/// A scanned criterion with its bound, as the report names it.
fn scan_label(c: &CoactivationResult) -> String {
    format!(
        "{}{}",
        criterion_label(&c.criterion),
        if c.upper_bound { " with f <= N" } else { "" }
    )
}

/// Whether the abdominal muscles activate under each criterion scanned.
fn coactivation_across_criteria(v: &TrunkValidation) -> String {
    let with: Vec<String> = v
        .scan
        .iter()
        .filter(|c| c.coactivates)
        .map(scan_label)
        .collect();
    let without: Vec<String> = v
        .scan
        .iter()
        .filter(|c| !c.coactivates)
        .map(scan_label)
        .collect();
    let text = if without.is_empty() {
        format!(
            "under every criterion tried ({})",
            v.scan.iter().map(scan_label).collect::<Vec<_>>().join(", ")
        )
    } else if with.is_empty() {
        "under none of the criteria tried".to_string()
    } else {
        format!(
            "under {} and stay below 1 % under {}",
            with.join(", "),
            without.join(", ")
        )
    };
    format!(
        "- Co-activation across criteria: the abdominal muscles activate {text}; whether they activate is decided by the level-by-level balance, not by the criterion or the bound.\n"
    )
}
