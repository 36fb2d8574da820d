//! The picture of `cohort report --png`: one panel per trial family, each
//! load a column of the runs' values (one dot per subject), its mean +- SD
//! as a bar, and the published mean as a dashed line where there is one.
//! Drawn on the CPU into an image (no GPU needed), with the embedded font.

use super::text::{blend_pixel, draw_text, font, text_width};
use crate::cohort::report::{published_mean, CohortReport, FamilyReport, LoadStats, Measure};
use image::{Rgba, RgbaImage};

const PANEL_W: u32 = 560;
const PANEL_H: u32 = 360;
const MARGIN_L: f32 = 70.0;
const MARGIN_R: f32 = 20.0;
const MARGIN_T: f32 = 44.0;
const MARGIN_B: f32 = 50.0;
const BACKGROUND: [u8; 4] = [250, 250, 248, 255];
const INK: [u8; 4] = [30, 30, 30, 255];
const GRID: [u8; 3] = [215, 215, 210];
const DOT: [u8; 3] = [40, 110, 180];
const MEAN: [u8; 3] = [200, 60, 40];
const PUBLISHED: [u8; 3] = [30, 150, 80];

/// The measure a family's panel shows: what the study reported for it.
pub fn panel_measure(family: &FamilyReport) -> Measure {
    if family.family == "trunk-isometric" {
        Measure::UpperBackShift
    } else if family.family.starts_with("trunk-") {
        Measure::RegionCapacity
    } else if family.measures.contains(&Measure::MuscleCapacity) {
        Measure::MuscleCapacity
    } else {
        Measure::RegionCapacity
    }
}

fn fill_rect(img: &mut RgbaImage, x0: f32, y0: f32, x1: f32, y1: f32, rgb: [u8; 3], a: f32) {
    let (xa, xb) = (x0.min(x1).round() as i64, x0.max(x1).round() as i64);
    let (ya, yb) = (y0.min(y1).round() as i64, y0.max(y1).round() as i64);
    for y in ya..=yb {
        for x in xa..=xb {
            blend_pixel(img, x, y, rgb, a);
        }
    }
}

fn dot(img: &mut RgbaImage, cx: f32, cy: f32, r: f32, rgb: [u8; 3]) {
    let ri = r.ceil() as i64 + 1;
    for dy in -ri..=ri {
        for dx in -ri..=ri {
            let d = ((dx * dx + dy * dy) as f32).sqrt();
            let a = (r + 0.5 - d).clamp(0.0, 1.0) * 0.8;
            blend_pixel(img, cx.round() as i64 + dx, cy.round() as i64 + dy, rgb, a);
        }
    }
}

/// A deterministic spread in [-1, 1] for the k-th dot of a column (so the
/// picture is the same every time).
fn jitter(k: usize) -> f32 {
    let golden = 0.618_034_f32;
    ((k as f32 * golden).fract() - 0.5) * 2.0
}

/// Rounded tick positions covering [lo, hi].
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-9);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    // From the tick at or below `lo` to the first at or above `hi`.
    let first = (lo / step).floor() as i64;
    let last = ((hi / step) - 1e-9).ceil() as i64;
    (first..=last.max(first + 1))
        .map(|k| k as f64 * step)
        .collect()
}

fn draw_panel(img: &mut RgbaImage, ox: f32, oy: f32, family: &FamilyReport) {
    let Some(font) = font() else { return };
    let measure = panel_measure(family);
    let Some(k) = family.measures.iter().position(|m| *m == measure) else {
        return;
    };
    let title = format!("{}: {}", family.family, measure.label());
    draw_text(img, &font, 15.0, ox + 12.0, oy + 22.0, &title, INK);
    let values: Vec<f64> = family
        .loads
        .iter()
        .flat_map(|l| l.values[k].iter().copied())
        .chain(published_mean(family, measure))
        .filter(|v| v.is_finite())
        .collect();
    if values.is_empty() {
        return;
    }
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let pad = ((hi - lo) * 0.1).max(1e-3);
    let ticks = ticks(lo - pad, hi + pad);
    let (y_lo, y_hi) = (
        ticks.first().copied().unwrap_or(lo),
        ticks.last().copied().unwrap_or(hi),
    );
    let plot_x0 = ox + MARGIN_L;
    let plot_x1 = ox + PANEL_W as f32 - MARGIN_R;
    let plot_y0 = oy + MARGIN_T;
    let plot_y1 = oy + PANEL_H as f32 - MARGIN_B;
    let y_of = |v: f64| -> f32 {
        let f = ((v - y_lo) / (y_hi - y_lo).max(1e-12)) as f32;
        plot_y1 - f * (plot_y1 - plot_y0)
    };
    for t in &ticks {
        let y = y_of(*t);
        fill_rect(img, plot_x0, y, plot_x1, y, GRID, 1.0);
        let label = format!("{t:.3}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string();
        let w = text_width(&font, 12.0, &label);
        draw_text(img, &font, 12.0, plot_x0 - 8.0 - w, y + 4.0, &label, INK);
    }
    fill_rect(img, plot_x0, plot_y0, plot_x0, plot_y1, [90, 90, 90], 1.0);
    fill_rect(img, plot_x0, plot_y1, plot_x1, plot_y1, [90, 90, 90], 1.0);
    if let Some(p) = published_mean(family, measure) {
        let y = y_of(p);
        let mut x = plot_x0;
        while x < plot_x1 {
            fill_rect(
                img,
                x,
                y - 0.5,
                (x + 8.0).min(plot_x1),
                y + 0.5,
                PUBLISHED,
                1.0,
            );
            x += 14.0;
        }
        draw_text(
            img,
            &font,
            12.0,
            plot_x0 + 4.0,
            y - 6.0,
            "published",
            [30, 150, 80, 255],
        );
    }
    let n = family.loads.len().max(1) as f32;
    let col_w = (plot_x1 - plot_x0) / n;
    for (c, load) in family.loads.iter().enumerate() {
        let cx = plot_x0 + col_w * (c as f32 + 0.5);
        let column = Column {
            cx,
            col_w,
            base_y: plot_y1,
            y_of: &y_of,
        };
        draw_column(img, &font, load, k, &column);
    }
    let legend = "dots: subjects   red: mean +- SD";
    draw_text(
        img,
        &font,
        12.0,
        plot_x0,
        oy + PANEL_H as f32 - 10.0,
        legend,
        [90, 90, 90, 255],
    );
}

/// Where one load's column sits in a panel.
struct Column<'a> {
    cx: f32,
    col_w: f32,
    /// The plot's bottom edge (the load's label goes below).
    base_y: f32,
    y_of: &'a dyn Fn(f64) -> f32,
}

/// One load's dots (a subject each), mean +- SD bar and label.
fn draw_column(
    img: &mut RgbaImage,
    font: &ab_glyph::FontRef<'_>,
    load: &LoadStats,
    k: usize,
    col: &Column<'_>,
) {
    let (cx, col_w, plot_y1, y_of) = (col.cx, col.col_w, col.base_y, col.y_of);
    // A column of dots about as wide as the mean's bar is far from it,
    // however few loads share the panel.
    let spread = (col_w * 0.22).min(40.0);
    for (j, v) in load.values[k].iter().enumerate() {
        if v.is_finite() {
            dot(img, cx + jitter(j) * spread, y_of(*v), 3.5, DOT);
        }
    }
    let s = &load.summaries[k];
    if s.n > 0 && s.mean.is_finite() {
        let sd = if s.sd.is_finite() { s.sd } else { 0.0 };
        let bx = cx + (col_w * 0.32).min(60.0);
        fill_rect(
            img,
            bx - 1.0,
            y_of(s.mean - sd),
            bx + 1.0,
            y_of(s.mean + sd),
            MEAN,
            1.0,
        );
        fill_rect(
            img,
            bx - 9.0,
            y_of(s.mean) - 1.0,
            bx + 9.0,
            y_of(s.mean) + 1.0,
            MEAN,
            1.0,
        );
    }
    let label = if load.load_percent.is_nan() {
        "all".to_string()
    } else {
        format!("{} %", load.load_percent)
    };
    let w = text_width(font, 13.0, &label);
    draw_text(img, font, 13.0, cx - w / 2.0, plot_y1 + 20.0, &label, INK);
}

/// The report's picture: one panel per family, two panels per row.
pub fn cohort_chart(report: &CohortReport) -> RgbaImage {
    let count = report.families.len().max(1) as u32;
    let cols = count.min(2);
    let rows = count.div_ceil(2);
    let mut img = RgbaImage::from_pixel(PANEL_W * cols, PANEL_H * rows, Rgba(BACKGROUND));
    for (i, family) in report.families.iter().enumerate() {
        let (c, r) = (i as u32 % 2, i as u32 / 2);
        draw_panel(&mut img, (c * PANEL_W) as f32, (r * PANEL_H) as f32, family);
    }
    img
}

#[cfg(test)]
mod tests {
    use super::ticks;

    /// Ticks start at or below the lowest value and end at or above the
    /// highest, on a 1-2-5 step (a dot above the last tick would be drawn
    /// outside the plot).
    #[test]
    fn ticks_cover_the_values() {
        for (lo, hi) in [
            (-1.3, 33.0),
            (0.8, 4.1),
            (10.0, 10.5),
            (-5.0, -1.0),
            (0.0, 300.0),
        ] {
            let t = ticks(lo, hi);
            assert!(t[0] <= lo && *t.last().unwrap() >= hi, "{lo}..{hi}: {t:?}");
            let step = t[1] - t[0];
            assert!(t.len() <= 12, "{t:?}");
            let mantissa = step / 10f64.powf(step.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9),
                "{step}"
            );
        }
    }
}
