//! What the colour legend says, for every place that draws it: the tick
//! values at a "nice" step, their labels and the overload label. The
//! `render` layer rasterises it into rendered frames, the workbench paints
//! it with egui; both read the ticks and labels from here.

use super::Legend;

/// Tick values between `min` and `max` at a "nice" step (1, 2, 2.5 or 5
/// times a power of ten) giving about five ticks, and the number of
/// decimals that step needs.
pub fn ticks(min: f32, max: f32) -> (Vec<f32>, usize) {
    let range = max - min;
    if !(range.is_finite() && range > 0.0) {
        return (vec![min], 2);
    }
    let raw = range / 4.0;
    let pow = 10f32.powf(raw.log10().floor());
    let candidates = [1.0, 2.0, 2.5, 5.0, 10.0];
    let mut best = (f32::MAX, pow);
    for c in candidates {
        let step = c * pow;
        let count = (range / step).floor() + 1.0;
        let score = (count - 5.0).abs();
        if score < best.0 {
            best = (score, step);
        }
    }
    let step = best.1;
    let first = (min / step - 1e-4).ceil() * step;
    let mut out = Vec::new();
    let mut k = 0;
    loop {
        let v = first + step * k as f32;
        if v > max + 1e-4 * range || k > 50 {
            break;
        }
        out.push(if v.abs() < 1e-6 * range { 0.0 } else { v });
        k += 1;
    }
    let decimals = (-(step.log10() + 1e-4).floor()).max(0.0) as usize
        + usize::from((step / pow - 2.5).abs() < 1e-3);
    (out, decimals)
}

/// One tick of the colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendTick {
    /// Position along the bar, 0 at `min`, 1 at `max`.
    pub fraction: f32,
    /// The value written beside it.
    pub label: String,
}

impl Legend {
    /// The ticks of the colour bar, bottom (`min`) first.
    pub fn ticks(&self) -> Vec<LegendTick> {
        let (values, decimals) = ticks(self.min, self.max);
        let range = self.max - self.min;
        values
            .into_iter()
            .map(|v| LegendTick {
                fraction: if range > 0.0 {
                    (v - self.min) / range
                } else {
                    0.0
                },
                label: format!("{v:.decimals$}"),
            })
            .collect()
    }

    /// The label of the overload swatch ("> 1.00"), when there is one.
    pub fn overload_label(&self) -> Option<String> {
        let (_, decimals) = ticks(self.min, self.max);
        self.overload_color
            .map(|_| format!("> {:.decimals$}", self.max))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ColorMode;

    /// Activity 0..1 gets ticks 0, 0.25, .., 1 with two decimals; strength
    /// 0.7..1 gets 0.7, 0.8, 0.9, 1.0 with one.
    #[test]
    fn ticks_fall_on_nice_steps() {
        let (t, d) = ticks(0.0, 1.0);
        assert_eq!(t, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert_eq!(d, 2);
        let (t, d) = ticks(0.7, 1.0);
        assert_eq!(t.len(), 4);
        assert!(
            (t[0] - 0.7).abs() < 1e-5 && (t[3] - 1.0).abs() < 1e-5,
            "{t:?}"
        );
        assert_eq!(d, 1);
        let (t, d) = ticks(0.0, 200.0);
        assert_eq!(t, vec![0.0, 50.0, 100.0, 150.0, 200.0]);
        assert_eq!(d, 0);
    }

    /// The legend's ticks run from the bar's bottom to its top with the
    /// step's decimals; only the activity legend has an overload label.
    #[test]
    fn legend_ticks_and_overload_label() {
        let a = Legend::for_mode(ColorMode::Activity);
        let labels: Vec<String> = a.ticks().into_iter().map(|t| t.label).collect();
        assert_eq!(labels, ["0.00", "0.25", "0.50", "0.75", "1.00"]);
        let fractions: Vec<f32> = a.ticks().into_iter().map(|t| t.fraction).collect();
        assert_eq!(fractions, [0.0, 0.25, 0.5, 0.75, 1.0]);
        assert_eq!(a.overload_label().as_deref(), Some("> 1.00"));
        let s = Legend::for_mode(ColorMode::Strength);
        assert_eq!(s.ticks().first().map(|t| t.label.as_str()), Some("0.7"));
        assert_eq!(s.overload_label(), None);
    }
}
