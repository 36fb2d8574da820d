//! Time series of the simulation: strength F_cem/F_max and activity of the
//! plotted muscles, region forces normalised to the control run (with the
//! upper/lower-back and abdomen/lower-back ratios where the model has those
//! regions) and the state of fatigue. A vertical line marks the shown
//! instant; the selected muscle is drawn bold.

use egui::Color32;
use egui_plot::{FilledArea, Legend, Line, LineStyle, Plot, PlotPoints, VLine};

use super::frame::{Action, FrameCtx, Panel};
use super::widgets::{axis, key_item, series_color, thin, time_plot, title, MAX_PLOT_POINTS};
use crate::sim::{History, Quantity, RunKind, RunRecord};

/// Regions whose peak control force is below this share of the largest
/// region's are left out of the region plot.
pub const REGION_MIN_SHARE: f64 = 0.05;

/// Smallest plot height [points]; shorter panels scroll.
pub const MIN_PLOT_HEIGHT: f32 = 110.0;

/// Muscles plotted when the user picked none.
pub const AUTO_PLOTTED: usize = 4;

/// Colours of the ratio lines: black and a deep magenta, outside the
/// series colours.
const RATIO_COLORS: [Color32; 2] = [
    Color32::from_rgb(20, 20, 20),
    Color32::from_rgb(200, 0, 120),
];

fn ratio_color(k: usize) -> Color32 {
    RATIO_COLORS[k % RATIO_COLORS.len()]
}

/// Colours of the plots' series in one frame, from one sequence: the
/// plotted muscles first, then every region of the model (by its index in
/// the history), so a muscle never shares a colour with a region or
/// another muscle, and a region has the same colour in the region and the
/// moment plots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeriesColors {
    /// Muscles plotted.
    pub muscles: usize,
}

impl SeriesColors {
    /// Colour of the `k`-th plotted muscle.
    pub fn muscle(self, k: usize) -> Color32 {
        series_color(k)
    }

    /// Colour of the region with index `region` in the history.
    pub fn region(self, region: usize) -> Color32 {
        series_color(self.muscles + region)
    }
}

/// Muscles the plots show: the user's choice, else the most active ones of
/// the control run at the newest step (the selected muscle always).
pub fn plotted_muscles(ctx: &FrameCtx<'_>) -> Vec<usize> {
    let h = ctx.history;
    let mut out: Vec<usize> = ctx
        .view
        .plotted_muscles
        .iter()
        .filter_map(|n| h.muscle_index(n))
        .collect();
    if out.is_empty() {
        if let Some(last) = h.last() {
            let mut order: Vec<usize> = (0..h.muscle_names.len()).collect();
            order.sort_by(|&a, &b| {
                let act = |i: usize| last.control.activity.get(i).copied().unwrap_or(0.0);
                let (x, y) = (act(a), act(b));
                y.total_cmp(&x)
            });
            out.extend(order.into_iter().take(AUTO_PLOTTED));
        }
    }
    if let Some(s) = ctx.selected {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

fn muscle_line(
    h: &History,
    muscle: usize,
    run: RunKind,
    q: Quantity,
    color: Color32,
    bold: bool,
) -> Option<Line<'static>> {
    let name = h.muscle_names.get(muscle)?;
    let series = h.muscle_series(name, run, q)?;
    let mut line = Line::new(
        name.clone(),
        PlotPoints::new(thin(&series, MAX_PLOT_POINTS)),
    )
    .color(color)
    .width(if bold { 3.0 } else { 1.5 });
    if run == RunKind::Control {
        line = line.style(LineStyle::Dashed { length: 6.0 });
    }
    Some(line)
}

fn base_plot(id: &str, y_label: &str, height: f32) -> Plot<'static> {
    time_plot(id, y_label).height(height)
}

fn cursor(t: Option<f64>) -> Option<VLine> {
    t.map(|t| {
        // No name: the cursor stays out of the legend.
        VLine::new("", t)
            .color(Color32::from_gray(90))
            .style(LineStyle::Dashed { length: 4.0 })
    })
}

/// One plot of a per-muscle quantity for the plotted muscles.
fn muscle_plot(
    ctx: &FrameCtx<'_>,
    ui: &mut egui::Ui,
    id: &str,
    y_label: &str,
    q: Quantity,
    with_control: bool,
    height: f32,
) {
    let h = ctx.history;
    let muscles = plotted_muscles(ctx);
    let t = ctx.shown_time_s();
    let selected = ctx.selected;
    let colors = SeriesColors {
        muscles: muscles.len(),
    };
    let mut plot = base_plot(id, y_label, height);
    if q == Quantity::StrengthFraction {
        plot = plot.include_y(1.0).include_y(0.9);
    }
    plot.show(ui, |p| {
        for (k, &m) in muscles.iter().enumerate() {
            let bold = selected == Some(m);
            let color = colors.muscle(k);
            if let Some(l) = muscle_line(h, m, RunKind::Fatigued, q, color, bold) {
                p.line(l);
            }
            if with_control {
                if let Some(l) = muscle_line(h, m, RunKind::Control, q, color, false) {
                    p.line(l);
                }
            }
        }
        if let Some(v) = cursor(t) {
            p.vline(v);
        }
    });
}

/// (t, fatigued / control) of a region's force.
fn normalised(h: &History, region: &str) -> Option<Vec<(f64, f64)>> {
    let s = h.region_normalised_series(region)?;
    Some(s.into_iter().filter(|(_, v)| v.is_finite()).collect())
}

/// (t, normalised `num` / normalised `den`): the shift of force from one
/// region to another relative to the control run.
fn ratio_series(h: &History, num: &str, den: &str) -> Option<Vec<(f64, f64)>> {
    let a = h.region_normalised_series(num)?;
    let b = h.region_normalised_series(den)?;
    Some(
        a.iter()
            .zip(&b)
            .map(|(&(t, x), &(_, y))| (t, x / y))
            .filter(|(_, v)| v.is_finite())
            .collect(),
    )
}

/// Regions shown in the region plot: those that carry a noticeable share
/// of the load in the control run (the ratio of two tiny forces says
/// nothing).
fn shown_regions(h: &History) -> Vec<(usize, String)> {
    let peak = |k: usize| {
        h.records
            .iter()
            .map(|r| r.control.region_force_n.get(k).copied().unwrap_or(0.0))
            .fold(0.0, f64::max)
    };
    let largest = (0..h.regions.len()).map(peak).fold(0.0, f64::max);
    h.regions
        .iter()
        .enumerate()
        .filter(|(k, _)| largest > 0.0 && peak(*k) > REGION_MIN_SHARE * largest)
        .map(|(k, r)| (k, r.clone()))
        .collect()
}

/// Ratio lines the model's regions allow: (numerator, denominator, label).
fn shown_ratios(h: &History) -> Vec<(&'static str, &'static str, &'static str)> {
    [
        ("upper_back", "lower_back", "upper/lower back"),
        ("abdomen", "lower_back", "abdomen/lower back"),
    ]
    .into_iter()
    .filter(|(a, b, _)| h.region_index(a).is_some() && h.region_index(b).is_some())
    .collect()
}

/// Region forces normalised to the control run.
fn region_plot(ctx: &FrameCtx<'_>, colors: SeriesColors, ui: &mut egui::Ui, height: f32) {
    let h = ctx.history;
    let t = ctx.shown_time_s();
    let active = shown_regions(h);
    let ratios = shown_ratios(h);
    base_plot("region_plot", axis::FORCE_RATIO, height)
        .include_y(1.0)
        .show(ui, |p| {
            for (k, region) in &active {
                if let Some(s) = normalised(h, region) {
                    p.line(
                        Line::new(
                            region.to_string(),
                            PlotPoints::new(thin(&s, MAX_PLOT_POINTS)),
                        )
                        .color(colors.region(*k))
                        .width(1.8),
                    );
                }
            }
            for (k, (num, den, label)) in ratios.iter().enumerate() {
                if let Some(s) = ratio_series(h, num, den) {
                    p.line(
                        Line::new(*label, PlotPoints::new(thin(&s, MAX_PLOT_POINTS)))
                            .color(ratio_color(k))
                            .width(1.6)
                            .style(LineStyle::Dashed { length: 8.0 }),
                    );
                }
            }
            if let Some(v) = cursor(t) {
                p.vline(v);
            }
        });
}

/// Record indices a plot of at most `max_points` points shows: every k-th
/// and the last.
fn thinned_indices(n: usize, max_points: usize) -> Vec<usize> {
    let step = n.div_ceil(max_points.max(1)).max(1);
    let mut idx: Vec<usize> = (0..n).step_by(step).collect();
    if n > 0 && idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    idx
}

/// Who holds the joint: the moment each region's muscles supply about the
/// history's moment coordinate (r_ij f_i summed by region), stacked, one
/// run; positive parts above zero, negative (antagonist) parts below.
fn moment_plot(
    ctx: &FrameCtx<'_>,
    colors: SeriesColors,
    ui: &mut egui::Ui,
    id: &str,
    run: RunKind,
    height: f32,
) {
    let h = ctx.history;
    let idx = thinned_indices(h.records.len(), MAX_PLOT_POINTS / 2);
    let record = |i: usize| -> &RunRecord {
        match run {
            RunKind::Fatigued => &h.records[i].fatigued,
            RunKind::Control => &h.records[i].control,
        }
    };
    let xs: Vec<f64> = idx.iter().map(|&i| h.records[i].t_s).collect();
    let t = ctx.shown_time_s();
    base_plot(id, axis::MOMENT, height)
        .legend(Legend::default().background_alpha(0.35))
        .show(ui, |p| {
            let (mut up, mut down) = (vec![0.0; xs.len()], vec![0.0; xs.len()]);
            for (k, region) in h.regions.iter().enumerate() {
                let vals: Vec<f64> = idx
                    .iter()
                    .map(|&i| record(i).region_moment_n_m.get(k).copied().unwrap_or(0.0))
                    .collect();
                if vals.iter().all(|v| v.abs() < 1e-6) {
                    continue;
                }
                let color = colors.region(k).gamma_multiply(0.75);
                let top: Vec<f64> = up.iter().zip(&vals).map(|(b, v)| b + v.max(0.0)).collect();
                let bottom: Vec<f64> = down
                    .iter()
                    .zip(&vals)
                    .map(|(b, v)| b + v.min(0.0))
                    .collect();
                p.add(FilledArea::new(region.as_str(), &xs, &up, &top).fill_color(color));
                if vals.iter().any(|v| *v < -1e-6) {
                    p.add(FilledArea::new(region.as_str(), &xs, &bottom, &down).fill_color(color));
                }
                up = top;
                down = bottom;
            }
            if let Some(v) = cursor(t) {
                p.vline(v);
            }
        });
}

/// The colour keys of the plotted muscles and of the regions.
fn keys_ui(ctx: &FrameCtx<'_>, colors: SeriesColors, ui: &mut egui::Ui) {
    let h = ctx.history;
    ui.horizontal_wrapped(|ui| {
        ui.label("Muscles:");
        for (k, &m) in plotted_muscles(ctx).iter().enumerate() {
            if let Some(name) = h.muscle_names.get(m) {
                key_item(ui, colors.muscle(k), name, ctx.selected == Some(m));
            }
        }
        ui.weak("(solid: fatigued, dashed: control)");
        ui.separator();
        ui.label("Regions:");
        for (k, r) in shown_regions(h) {
            key_item(ui, colors.region(k), &r, false);
        }
        for (k, (_, _, label)) in shown_ratios(h).iter().enumerate() {
            key_item(ui, ratio_color(k), label, false);
        }
    });
}

/// The plots tab; it keeps no state of its own (what is plotted is part
/// of the view settings a session keeps).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PlotsPanel;

impl Panel for PlotsPanel {
    fn ui(&mut self, ctx: &FrameCtx<'_>, ui: &mut egui::Ui) -> Vec<Action> {
        plots_ui(ctx, ui);
        Vec::new()
    }
}

/// The plots of the simulation, two by two, and below them the moments
/// about the history's moment coordinate by region, fatigued beside control.
fn plots_ui(ctx: &FrameCtx<'_>, ui: &mut egui::Ui) {
    if ctx.history.is_empty() {
        ui.label("Nothing recorded yet.");
        return;
    }
    let colors = SeriesColors {
        muscles: plotted_muscles(ctx).len(),
    };
    keys_ui(ctx, colors, ui);
    // Heights from what is left after the keys, so the panel never grows;
    // in a short panel the plots keep a readable height and scroll.
    let spacing = ui.spacing().item_spacing.y;
    let title_h = ui.text_style_height(&egui::TextStyle::Body);
    // Two rows of plots, three with the moment plots (who holds the joint).
    let rows = if ctx.history.moment_coordinate.is_some() {
        3.0
    } else {
        2.0
    };
    let height = ((ui.available_height() - rows * title_h - spacing * (2.0 * rows + 1.0)) / rows)
        .max(MIN_PLOT_HEIGHT);
    egui::ScrollArea::vertical()
        .id_salt("plots_scroll")
        .show(ui, |ui| {
            ui.columns(2, |cols| {
                title(&mut cols[0], "Strength (F_cem / F_max)");
                muscle_plot(
                    ctx,
                    &mut cols[0],
                    "strength_plot",
                    axis::STRENGTH,
                    Quantity::StrengthFraction,
                    false,
                    height,
                );
                title(&mut cols[0], "Region force, normalised to the control run");
                region_plot(ctx, colors, &mut cols[0], height);
                title(&mut cols[1], "Activity (force / current strength)");
                muscle_plot(
                    ctx,
                    &mut cols[1],
                    "activity_plot",
                    axis::ACTIVITY,
                    Quantity::Activity,
                    true,
                    height,
                );
                title(&mut cols[1], "State of fatigue [%]");
                muscle_plot(
                    ctx,
                    &mut cols[1],
                    "sof_plot",
                    axis::FATIGUE,
                    Quantity::StateOfFatigue,
                    false,
                    height,
                );
                if let Some(coord) = ctx.history.moment_coordinate.as_deref() {
                    for (col, run, label) in [
                        (0, RunKind::Fatigued, "fatigued"),
                        (1, RunKind::Control, "control"),
                    ] {
                        title(
                            &mut cols[col],
                            &format!("Who holds {coord}: moment by region, {label} run"),
                        );
                        moment_plot(
                            ctx,
                            colors,
                            &mut cols[col],
                            &format!("moment_plot_{label}"),
                            run,
                            height,
                        );
                    }
                }
            });
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::trials::StudyTrial;
    use crate::sim::Simulation;

    /// With every muscle of the trunk plotted beside all its regions (the
    /// 222 series of the trunk's keys), no two series share a colour, and
    /// the ratio lines' colours are none of them.
    #[test]
    fn muscles_and_regions_of_the_trunk_never_share_a_colour() {
        let sim = Simulation::new(StudyTrial::TrunkIsometric.config(0.01)).expect("trunk trial");
        let h = sim.history();
        let (muscles, regions) = (h.muscle_names.len(), h.regions.len());
        assert!(
            muscles > 100 && regions > 3,
            "{muscles} muscles, {regions} regions"
        );
        let colors = SeriesColors { muscles };
        let mut all: Vec<[u8; 4]> = (0..muscles)
            .map(|k| colors.muscle(k))
            .chain((0..regions).map(|k| colors.region(k)))
            .chain(RATIO_COLORS)
            .map(|c| c.to_array())
            .collect();
        let n = all.len();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), n, "{} of {n} colours distinct", all.len());
        // The default plot: the four most active muscles and the selected one.
        let few = SeriesColors { muscles: 5 };
        for m in 0..5 {
            for r in 0..regions {
                assert_ne!(few.muscle(m), few.region(r), "muscle {m}, region {r}");
            }
        }
    }
}
