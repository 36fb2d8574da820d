//! Widgets and looks the panels share: grid rows (also of one dragged
//! value), series colours, plot thinning and titles, colour keys, error
//! text and the colour legend.

use egui::{Color32, Pos2, Rect, Stroke, Vec2};
use egui_plot::{uniform_grid_spacer, AxisHints, GridInput, GridMark, Plot};

use crate::scene::Legend;

/// Colour of error text.
pub const ERROR_COLOR: Color32 = Color32::from_rgb(190, 30, 30);

/// An error in red.
pub fn error_label(ui: &mut egui::Ui, text: impl Into<egui::RichText>) {
    ui.colored_label(ERROR_COLOR, text);
}

/// Labelled row of a two-column grid (every widget added directly to a
/// grid would take a column of its own, so the value side is one cell).
/// Returns what `add` returns.
pub fn row<R>(ui: &mut egui::Ui, label: &str, add: impl FnOnce(&mut egui::Ui) -> R) -> R {
    ui.label(label);
    let inner = ui.horizontal(add).inner;
    ui.end_row();
    inner
}

/// The set-up panels' most common [`row`]: a label and one dragged value
/// (its range, speed and unit set on `value`). Returns the value's response,
/// for hover text or to see whether it changed.
pub fn drag_row(ui: &mut egui::Ui, label: &str, value: egui::DragValue<'_>) -> egui::Response {
    row(ui, label, |ui| ui.add(value))
}

/// Most points per line handed to a plot; longer series are thinned.
pub const MAX_PLOT_POINTS: usize = 1500;

/// Every `k`-th point of `series` (and always the last), so that at most
/// about `max_points` remain. The curves are smooth at the step size, so
/// thinning does not hide detail a plot of this width could show.
pub fn thin(series: &[(f64, f64)], max_points: usize) -> Vec<[f64; 2]> {
    let max_points = max_points.max(2);
    let stride = series.len().div_ceil(max_points).max(1);
    let mut out: Vec<[f64; 2]> = series
        .iter()
        .step_by(stride)
        .map(|&(t, v)| [t, v])
        .collect();
    if let Some(&(t, v)) = series.last() {
        if out.last().is_some_and(|p| p[0] != t) {
            out.push([t, v]);
        }
    }
    out
}

/// Tableau 10: the first colours of [`series_color`].
const TABLEAU_10: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// Colour `k` of one sequence of distinct colours: Tableau 10, then hues a
/// golden angle apart at three lightnesses, so that however many series one
/// plot (or one key) shows, no two share a colour.
pub fn series_color(k: usize) -> Color32 {
    if let Some(&(r, g, b)) = TABLEAU_10.get(k) {
        return Color32::from_rgb(r, g, b);
    }
    let j = (k - TABLEAU_10.len()) as f64;
    let hue = (j * 0.618_033_988_749_895).fract();
    let lightness = [0.42, 0.58, 0.32][(k - TABLEAU_10.len()) % 3];
    let (r, g, b) = hsl_to_rgb(hue, 0.7, lightness);
    Color32::from_rgb(r, g, b)
}

/// HSL (each 0..1) to 8-bit sRGB.
fn hsl_to_rgb(h: f64, s: f64, l: f64) -> (u8, u8, u8) {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let hp = h * 6.0;
    let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - 0.5 * c;
    let to = |v: f64| ((v + m).clamp(0.0, 1.0) * 255.0).round() as u8;
    (to(r), to(g), to(b))
}

/// Axis titles: what each axis shows, in words (a y title fits the height
/// of the smallest plot; the plot's heading above it says the rest).
pub mod axis {
    /// Time, for every time series.
    pub const TIME: &str = "time [s]";
    /// F_cem / F_max.
    pub const STRENGTH: &str = "strength";
    /// f / N.
    pub const ACTIVITY: &str = "activity";
    /// State of fatigue [%].
    pub const FATIGUE: &str = "fatigue [%]";
    /// Region force of the fatigued run over the control run's.
    pub const FORCE_RATIO: &str = "force ratio";
    /// Moment about the moment coordinate.
    pub const MOMENT: &str = "moment [N m]";
    /// A raw EMG signal without a unit.
    pub const SIGNAL: &str = "signal";
    /// Windowed RMS of the EMG.
    pub const AMPLITUDE: &str = "amplitude";
    /// Windowed RMS normalised to the MVC.
    pub const AMPLITUDE_MVC: &str = "amplitude [% MVC]";
    /// Median power frequency.
    pub const FREQUENCY: &str = "frequency [Hz]";

    /// Every title above, for the test that they are words.
    #[cfg(test)]
    pub const ALL: [&str; 10] = [
        TIME,
        STRENGTH,
        ACTIVITY,
        FATIGUE,
        FORCE_RATIO,
        MOMENT,
        SIGNAL,
        AMPLITUDE,
        AMPLITUDE_MVC,
        FREQUENCY,
    ];

    /// Longest y-axis title \[characters\] that fits beside the smallest plot.
    #[cfg(test)]
    pub const MAX_Y_TITLE_CHARS: usize = 18;

    /// Whether `title` says what it plots in words: it begins with a word of
    /// at least four lower-case letters (not a symbol such as "f/N" or
    /// "SoF"), and is short enough to stand beside a plot.
    #[cfg(test)]
    pub fn is_words(title: &str) -> bool {
        let first: String = title.chars().take_while(|c| !c.is_whitespace()).collect();
        first.len() >= 4
            && first.chars().all(|c| c.is_ascii_lowercase())
            && title.chars().count() <= MAX_Y_TITLE_CHARS
    }
}

/// Smallest distance between labelled time ticks [points].
const TIME_TICK_LABEL_GAP: f32 = 34.0;

/// Grid spacing of time axes [points]: egui_plot's default.
const TIME_GRID_MIN: f32 = 8.0;

/// Step sizes of a time axis (thin, middle, labelled lines): 1, 2 or 5
/// times a power of ten, the labelled ones at least
/// [`TIME_TICK_LABEL_GAP`] apart, so that a narrow plot still has numbers
/// under it.
pub fn time_steps(input: GridInput) -> [f64; 3] {
    let per_point = input.base_step_size / f64::from(TIME_GRID_MIN);
    let wanted = per_point * f64::from(TIME_TICK_LABEL_GAP);
    if !(wanted.is_finite() && wanted > 0.0) {
        return [1.0, 5.0, 10.0];
    }
    let pow = 10f64.powf(wanted.log10().floor());
    let large = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * pow)
        .find(|s| *s >= wanted)
        .unwrap_or(10.0 * pow);
    [large / 10.0, large / 2.0, large]
}

/// A time tick's label with the decimals its step needs (the fewest that
/// write the step exactly): marks 0.25 s apart read "0.25", "0.75", 0.5 s
/// apart "0.5", "1.5", where egui_plot's own formatter rounds -log10(step)
/// and writes "0.2", "0.8" and "0", "2".
pub fn time_label(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let step = mark.step_size.abs();
    let decimals = (0..=12)
        .find(|&d| {
            let scaled = step * 10f64.powi(d);
            (scaled - scaled.round()).abs() <= 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(12) as usize;
    egui::emath::format_with_decimals_in_range(mark.value, decimals..=decimals)
}

/// A plot of something over time: time axis with labelled ticks, the y
/// title in small type, no scroll zoom (the panel scrolls).
pub fn time_plot(id: &str, y_title: &str) -> Plot<'static> {
    Plot::new(id.to_string())
        .custom_x_axes(vec![AxisHints::new_x()
            .formatter(time_label)
            .label(egui::RichText::new(axis::TIME).size(11.5))
            .label_spacing(TIME_TICK_LABEL_GAP..=TIME_TICK_LABEL_GAP + 20.0)])
        .x_grid_spacer(uniform_grid_spacer(time_steps))
        .grid_spacing(TIME_GRID_MIN..=300.0)
        .y_axis_label(egui::RichText::new(y_title.to_string()).size(11.5))
        .allow_scroll(false)
}

/// How heavily a key or a plotted series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Emphasis {
    Plain,
    /// The selected muscle's: bold text, a thicker line.
    Strong,
}

impl Emphasis {
    /// `Strong` for muscle `muscle` when it is the `selected` one.
    pub fn for_muscle(selected: Option<usize>, muscle: usize) -> Self {
        if selected == Some(muscle) {
            Emphasis::Strong
        } else {
            Emphasis::Plain
        }
    }
}

/// A coloured swatch and a name, for the keys above plots.
pub fn key_item(ui: &mut egui::Ui, color: Color32, name: &str, emphasis: Emphasis) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(16.0, 9.0), egui::Sense::hover());
    ui.painter().rect_filled(rect, 2.0, color);
    let text = egui::RichText::new(name);
    ui.label(match emphasis {
        Emphasis::Strong => text.strong(),
        Emphasis::Plain => text,
    });
}

/// One line of bold text that is cut, not wrapped, when the column is
/// narrow.
pub fn title(ui: &mut egui::Ui, text: &str) {
    ui.add(egui::Label::new(egui::RichText::new(text).strong()).truncate());
}

/// An sRGB colour with straight alpha (0..1 per channel) for egui.
pub fn to_color32(c: [f32; 4]) -> Color32 {
    let b = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color32::from_rgba_unmultiplied(b(c[0]), b(c[1]), b(c[2]), b(c[3]))
}

/// Width of the legend strip at the right of the viewport \[points\].
pub const LEGEND_STRIP_W: f32 = 112.0;

/// The colour legend (ticks and labels from [`Legend::ticks`], as the
/// rendered frames have them) in the top right of `area`.
pub fn colour_legend(ui: &egui::Ui, area: Rect, legend: &Legend) {
    let bar = Vec2::new(16.0, (area.height() - 90.0).clamp(40.0, 150.0));
    let panel = Rect::from_min_size(
        Pos2::new(area.right() - LEGEND_STRIP_W + 8.0, area.top() + 10.0),
        Vec2::new(LEGEND_STRIP_W - 14.0, bar.y + 58.0),
    );
    if panel.left() < area.left() + 10.0 {
        return;
    }
    let painter = ui.painter();
    painter.rect(
        panel,
        4.0,
        Color32::from_white_alpha(215),
        Stroke::new(1.0, Color32::from_gray(150)),
        egui::StrokeKind::Inside,
    );
    let text = Color32::from_rgb(34, 40, 49);
    painter.text(
        panel.left_top() + Vec2::new(8.0, 6.0),
        egui::Align2::LEFT_TOP,
        &legend.title,
        egui::FontId::proportional(12.0),
        text,
    );
    let mut bar_top = panel.top() + 26.0;
    if let (Some(c), Some(label)) = (legend.overload_color, legend.overload_label()) {
        let sw = Rect::from_min_size(
            Pos2::new(panel.left() + 10.0, bar_top),
            Vec2::new(bar.x, 10.0),
        );
        painter.rect_filled(sw, 0.0, to_color32(c));
        painter.text(
            sw.right_center() + Vec2::new(6.0, 0.0),
            egui::Align2::LEFT_CENTER,
            label,
            egui::FontId::proportional(11.0),
            text,
        );
        bar_top += 16.0;
    }
    let bar_rect = Rect::from_min_size(
        Pos2::new(panel.left() + 10.0, bar_top),
        Vec2::new(bar.x, panel.bottom() - 10.0 - bar_top),
    );
    let mut mesh = egui::Mesh::default();
    let steps = 32;
    for k in 0..=steps {
        let t = k as f32 / steps as f32;
        let y = bar_rect.bottom() - t * bar_rect.height();
        let c = to_color32(legend.colormap.sample(t));
        mesh.colored_vertex(Pos2::new(bar_rect.left(), y), c);
        mesh.colored_vertex(Pos2::new(bar_rect.right(), y), c);
        if k > 0 {
            let i = 2 * k as u32;
            mesh.add_triangle(i - 2, i - 1, i);
            mesh.add_triangle(i - 1, i + 1, i);
        }
    }
    painter.add(egui::Shape::mesh(mesh));
    painter.rect_stroke(
        bar_rect,
        0.0,
        Stroke::new(1.0, Color32::from_gray(120)),
        egui::StrokeKind::Outside,
    );
    for tick in legend.ticks() {
        let y = bar_rect.bottom() - tick.fraction * bar_rect.height();
        painter.line_segment(
            [
                Pos2::new(bar_rect.right(), y),
                Pos2::new(bar_rect.right() + 4.0, y),
            ],
            Stroke::new(1.0, text),
        );
        painter.text(
            Pos2::new(bar_rect.right() + 7.0, y),
            egui::Align2::LEFT_CENTER,
            tick.label,
            egui::FontId::proportional(11.0),
            text,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series colours are pairwise distinct for more series than the
    /// trunk has muscles and regions together.
    #[test]
    fn series_colours_are_pairwise_distinct() {
        let n = 400;
        let colours: Vec<Color32> = (0..n).map(series_color).collect();
        let mut sorted: Vec<[u8; 4]> = colours.iter().map(|c| c.to_array()).collect();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), n);
        // The first ones, which most plots use, are far apart.
        let d = |a: Color32, b: Color32| {
            (0..3)
                .map(|k| (i32::from(a.to_array()[k]) - i32::from(b.to_array()[k])).abs())
                .max()
                .unwrap_or(0)
        };
        for i in 0..16 {
            for j in 0..i {
                assert!(d(colours[i], colours[j]) > 24, "{i} {j}");
            }
        }
    }

    /// Axis titles are words that fit beside a plot: "activity", not "f/N".
    #[test]
    fn axis_titles_are_words() {
        for title in axis::ALL {
            assert!(axis::is_words(title), "{title}");
        }
        for symbol in ["f/N", "F_cem/F_max", "SoF [%]", "t [s]", "MPF [Hz]", "raw"] {
            assert!(!axis::is_words(symbol), "{symbol}");
        }
    }

    /// Time ticks are 1, 2 or 5 times a power of ten and at least the label
    /// gap apart: 70 s over 170 points gets labels every 20 s.
    #[test]
    fn time_ticks_are_nice_and_far_enough_apart_for_labels() {
        let per_point = 70.0 / 170.0;
        let input = GridInput {
            bounds: (0.0, 70.0),
            base_step_size: per_point * f64::from(TIME_GRID_MIN),
        };
        let [thin, mid, large] = time_steps(input);
        assert!((large - 20.0).abs() < 1e-9, "{large}");
        assert!((mid - 10.0).abs() < 1e-9 && (thin - 2.0).abs() < 1e-9);
        assert!(large / per_point >= f64::from(TIME_TICK_LABEL_GAP));
    }

    /// Time ticks carry the decimals of their step: the half-step lines
    /// too ("0.5", not "0").
    #[test]
    fn time_labels_keep_the_decimals_of_their_step() {
        let label =
            |value: f64, step_size: f64| time_label(GridMark { value, step_size }, &(0.0..=1.0));
        assert_eq!(label(0.5, 0.5), "0.5");
        assert_eq!(label(0.25, 0.25), "0.25");
        assert_eq!(label(0.75, 0.25), "0.75");
        assert_eq!(label(2.5, 2.5), "2.5");
        assert_eq!(label(1.5, 0.5), "1.5");
        assert_eq!(label(0.4, 0.2), "0.4");
        assert_eq!(label(0.3, 0.1), "0.3");
        assert_eq!(label(0.25, 0.05), "0.25");
        assert_eq!(label(10.0, 5.0), "10");
        assert_eq!(label(3.0, 1.0), "3");
        assert_eq!(label(40.0, 20.0), "40");
    }

    /// Thinning keeps the first and last point, at most about the asked
    /// number of points, and leaves short series alone.
    #[test]
    fn thinning_keeps_the_ends_and_bounds_the_count() {
        let series: Vec<(f64, f64)> = (0..10_001).map(|k| (k as f64 * 0.01, k as f64)).collect();
        let out = thin(&series, 1000);
        assert!(out.len() <= 1002, "{}", out.len());
        assert_eq!(out[0], [0.0, 0.0]);
        assert_eq!(*out.last().expect("points"), [100.0, 10_000.0]);
        let short = thin(&series[..10], 1000);
        assert_eq!(short.len(), 10);
    }
}
