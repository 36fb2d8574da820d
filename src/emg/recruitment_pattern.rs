//! Recruitment pattern from EMG onsets (SCIENCE.md section 4, step 12).
//!
//! Per movement cycle (one motion onset each): the delay of each muscle's
//! onset to the motion onset, the spread (sample standard deviation) of
//! those onsets across muscles, and the number of muscles of each region
//! with an onset inside a window around the motion onset (500 ms by
//! default, centred); then the same measures averaged over each fifth of
//! the exercise (the cycles split into five consecutive groups).
//!
//! Choices: a cycle runs from halfway after the previous motion onset to
//! halfway before the next (the first and last cycles extend by half their
//! one neighbouring interval); a muscle's onset for a cycle is the onset in
//! that span nearest to the motion onset, so one early or late burst per
//! cycle is matched and extra bursts are ignored. Delays are signed
//! (negative: the muscle fired before the motion began).

use crate::emg::EmgError;
use serde::Serialize;

/// Onsets of one muscle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MuscleOnsets {
    /// Muscle (or channel) name.
    pub muscle: String,
    /// Region the muscle belongs to (e.g. "back", "abdomen").
    pub region: String,
    /// Onset times \[s\], on the same clock as the motion onsets.
    pub onsets_s: Vec<f64>,
}

/// Window for counting active muscles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PatternParams {
    /// Window start before the motion onset \[s\].
    pub window_before_s: f64,
    /// Window end after the motion onset \[s\].
    pub window_after_s: f64,
}

impl Default for PatternParams {
    /// 500 ms centred on the motion onset.
    fn default() -> Self {
        Self {
            window_before_s: 0.25,
            window_after_s: 0.25,
        }
    }
}

/// Active-muscle count of one region.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionCount {
    /// Region name.
    pub region: String,
    /// Muscles of the region with an onset inside the window.
    pub active: usize,
}

/// Measures of one cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CyclePattern {
    /// 0-based cycle number.
    pub cycle: usize,
    /// Motion onset \[s\].
    pub motion_onset_s: f64,
    /// Per muscle (input order): onset minus motion onset \[s\], `None` when
    /// the muscle has no onset in this cycle.
    pub delays_s: Vec<Option<f64>>,
    /// Sample SD of the onsets across the muscles that have one; `None`
    /// with fewer than two.
    pub spread_s: Option<f64>,
    /// Per region (order of first appearance): active muscles in the window.
    pub active_per_region: Vec<RegionCount>,
}

/// Averages over one fifth of the exercise.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FifthPattern {
    /// 1 to 5.
    pub fifth: usize,
    /// First cycle of the fifth.
    pub first_cycle: usize,
    /// Number of cycles (0 when there are fewer than five cycles in all).
    pub cycles: usize,
    /// Per muscle: mean delay over the cycles where it has an onset.
    pub mean_delays_s: Vec<Option<f64>>,
    /// Mean spread over the cycles where it is defined.
    pub mean_spread_s: Option<f64>,
    /// Per region: mean number of active muscles per cycle.
    pub mean_active_per_region: Vec<(String, f64)>,
}

/// Cycle-by-cycle and per-fifth recruitment pattern.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecruitmentPattern {
    /// Muscle names in input order.
    pub muscles: Vec<String>,
    /// Region names in order of first appearance.
    pub regions: Vec<String>,
    /// One entry per motion onset.
    pub cycles: Vec<CyclePattern>,
    /// The five fifths of the exercise.
    pub fifths: Vec<FifthPattern>,
}

/// Finds motion onsets in an angle channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MotionOnsetParams {
    /// Angular speed that counts as moving [deg/s].
    pub velocity_threshold_deg_s: f64,
    /// Time the joint must have been below that speed before an onset \[s\].
    pub min_rest_s: f64,
    /// Which direction of motion starts a cycle.
    pub direction: MotionDirection,
    /// Width of the centred moving average applied to the angle before
    /// differentiating \[s\] (goniometer noise); 0 = none.
    pub smoothing_s: f64,
}

impl Default for MotionOnsetParams {
    /// 10 deg/s after 0.2 s below it, angle increasing, 50 ms smoothing.
    fn default() -> Self {
        Self {
            velocity_threshold_deg_s: 10.0,
            min_rest_s: 0.2,
            direction: MotionDirection::Increasing,
            smoothing_s: 0.05,
        }
    }
}

/// Direction of the angle change that starts a cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum MotionDirection {
    /// The angle rises (e.g. flexion angle of the elbow).
    Increasing,
    /// The angle falls (e.g. a goniometer that reads flexion as negative).
    Decreasing,
    /// Either.
    Either,
}

/// Motion onsets \[s\]: each first sample where the angular velocity in the
/// chosen direction exceeds the threshold after at least `min_rest_s`
/// below it (the start of the recording counts as rest).
pub fn motion_onsets(
    angle_deg: &[f64],
    rate_hz: f64,
    params: &MotionOnsetParams,
) -> Result<Vec<f64>, EmgError> {
    if !(rate_hz > 0.0 && rate_hz.is_finite()) {
        return Err(invalid("rate_hz", format!("must be > 0, got {rate_hz}")));
    }
    for (name, v) in [
        ("velocity_threshold_deg_s", params.velocity_threshold_deg_s),
        ("min_rest_s", params.min_rest_s),
        ("smoothing_s", params.smoothing_s),
    ] {
        if !(v >= 0.0 && v.is_finite()) {
            return Err(invalid(
                name,
                format!("must be a finite value >= 0, got {v}"),
            ));
        }
    }
    if let Some(i) = angle_deg.iter().position(|v| !v.is_finite()) {
        return Err(EmgError::Signal {
            channel: "angle".into(),
            message: format!("sample {i} is not finite; fill missing samples first"),
        });
    }
    if angle_deg.len() < 3 {
        return Err(EmgError::TooFewPoints {
            what: "motion onsets (angle samples)".into(),
            needed: 3,
            got: angle_deg.len(),
        });
    }
    // Both lengths are capped where a longer one would change nothing (a
    // window over the whole signal; a rest no run of samples can reach), so
    // huge parameters cannot overflow the index arithmetic below.
    let n = angle_deg.len();
    let half = (((params.smoothing_s * rate_hz) / 2.0).round() as usize).min(n);
    let smooth = moving_average(angle_deg, half);
    let rest_needed = ((params.min_rest_s * rate_hz).round() as usize).min(n + 1);
    let mut onsets = Vec::new();
    // Start as if the joint had rested long enough before the recording.
    let mut still = rest_needed;
    for i in 0..n {
        let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
        let v = (smooth[b] - smooth[a]) * rate_hz / (b - a) as f64;
        let v = match params.direction {
            MotionDirection::Increasing => v,
            MotionDirection::Decreasing => -v,
            MotionDirection::Either => v.abs(),
        };
        if v > params.velocity_threshold_deg_s {
            if still >= rest_needed {
                onsets.push(i as f64 / rate_hz);
            }
            still = 0;
        } else {
            still = still.saturating_add(1);
        }
    }
    Ok(onsets)
}

/// The recruitment pattern of `muscles` around `motion_onsets_s`.
pub fn recruitment_pattern(
    muscles: &[MuscleOnsets],
    motion_onsets_s: &[f64],
    params: &PatternParams,
) -> Result<RecruitmentPattern, EmgError> {
    for (name, v) in [
        ("window_before_s", params.window_before_s),
        ("window_after_s", params.window_after_s),
    ] {
        if !(v >= 0.0 && v.is_finite()) {
            return Err(invalid(
                name,
                format!("must be a finite value >= 0, got {v}"),
            ));
        }
    }
    if motion_onsets_s.is_empty() {
        return Err(EmgError::TooFewPoints {
            what: "recruitment pattern (motion onsets)".into(),
            needed: 1,
            got: 0,
        });
    }
    if motion_onsets_s.iter().any(|t| !t.is_finite())
        || motion_onsets_s.windows(2).any(|w| w[1] <= w[0])
    {
        return Err(invalid(
            "motion_onsets_s",
            "must be finite and strictly increasing".into(),
        ));
    }
    let mut regions: Vec<String> = Vec::new();
    for m in muscles {
        if m.onsets_s.iter().any(|t| !t.is_finite()) {
            return Err(invalid(
                &format!("onsets of muscle {}", m.muscle),
                "contain a value that is not finite".into(),
            ));
        }
        if !regions.contains(&m.region) {
            regions.push(m.region.clone());
        }
    }
    let count = motion_onsets_s.len();
    let cycles: Vec<CyclePattern> = (0..count)
        .map(|c| cycle_pattern(c, muscles, motion_onsets_s, &regions, params))
        .collect();
    let fifths = (0..5)
        .map(|g| fifth_pattern(g, &cycles, muscles.len(), &regions))
        .collect();
    Ok(RecruitmentPattern {
        muscles: muscles.iter().map(|m| m.muscle.clone()).collect(),
        regions,
        cycles,
        fifths,
    })
}

fn cycle_pattern(
    c: usize,
    muscles: &[MuscleOnsets],
    motion: &[f64],
    regions: &[String],
    params: &PatternParams,
) -> CyclePattern {
    let m = motion[c];
    let before = if c > 0 {
        (m - motion[c - 1]) / 2.0
    } else {
        motion.get(1).map_or(f64::INFINITY, |next| (next - m) / 2.0)
    };
    let after = match motion.get(c + 1) {
        Some(next) => (next - m) / 2.0,
        None if c > 0 => (m - motion[c - 1]) / 2.0,
        None => f64::INFINITY,
    };
    let delays_s: Vec<Option<f64>> = muscles
        .iter()
        .map(|mu| {
            mu.onsets_s
                .iter()
                .map(|t| t - m)
                .filter(|d| *d >= -before && *d < after)
                .min_by(|a, b| a.abs().total_cmp(&b.abs()))
        })
        .collect();
    let present: Vec<f64> = delays_s.iter().flatten().copied().collect();
    let spread_s = sample_sd(&present);
    let active_per_region = regions
        .iter()
        .map(|r| RegionCount {
            region: r.clone(),
            active: muscles
                .iter()
                .filter(|mu| &mu.region == r)
                .filter(|mu| {
                    mu.onsets_s.iter().any(|t| {
                        *t >= m - params.window_before_s && *t <= m + params.window_after_s
                    })
                })
                .count(),
        })
        .collect();
    CyclePattern {
        cycle: c,
        motion_onset_s: m,
        delays_s,
        spread_s,
        active_per_region,
    }
}

/// Fifth `g` (0-based) holds cycles `floor(g n / 5) .. floor((g + 1) n / 5)`.
fn fifth_pattern(
    g: usize,
    cycles: &[CyclePattern],
    muscles: usize,
    regions: &[String],
) -> FifthPattern {
    let n = cycles.len();
    let (first, end) = (g * n / 5, (g + 1) * n / 5);
    let part = cycles.get(first..end).unwrap_or(&[]);
    let mean_delays_s = (0..muscles)
        .map(|k| {
            mean(
                part.iter()
                    .filter_map(|c| c.delays_s.get(k).copied().flatten()),
            )
        })
        .collect();
    let mean_spread_s = mean(part.iter().filter_map(|c| c.spread_s));
    let mean_active_per_region = regions
        .iter()
        .enumerate()
        .map(|(r, name)| {
            let counts = part
                .iter()
                .filter_map(|c| c.active_per_region.get(r).map(|rc| rc.active as f64));
            (name.clone(), mean(counts).unwrap_or(0.0))
        })
        .collect();
    FifthPattern {
        fifth: g + 1,
        first_cycle: first,
        cycles: part.len(),
        mean_delays_s,
        mean_spread_s,
        mean_active_per_region,
    }
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (sum, count) = values.fold((0.0, 0usize), |(s, c), v| (s + v, c + 1));
    (count > 0).then(|| sum / count as f64)
}

fn sample_sd(values: &[f64]) -> Option<f64> {
    if values.len() < 2 {
        return None;
    }
    let m = values.iter().sum::<f64>() / values.len() as f64;
    let ss: f64 = values.iter().map(|v| (v - m).powi(2)).sum();
    Some((ss / (values.len() - 1) as f64).sqrt())
}

/// Centred moving average over `2 half + 1` samples, shrinking at the ends.
fn moving_average(x: &[f64], half: usize) -> Vec<f64> {
    if half == 0 {
        return x.to_vec();
    }
    let mut prefix = Vec::with_capacity(x.len() + 1);
    prefix.push(0.0);
    for v in x {
        let last = prefix.last().copied().unwrap_or(0.0);
        prefix.push(last + v);
    }
    (0..x.len())
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half + 1).min(x.len());
            (prefix[hi] - prefix[lo]) / (hi - lo) as f64
        })
        .collect()
}

fn invalid(name: &str, message: String) -> EmgError {
    EmgError::InvalidParameter {
        name: name.to_string(),
        message,
    }
}
