//! Widgets and looks the panels share: grid rows, series colours, plot
//! thinning and titles, colour keys, error text and the colour legend.

use egui::{Color32, Pos2, Rect, Stroke, Vec2};

use crate::scene::Legend;

/// Colour of error text.
pub const ERROR_COLOR: Color32 = Color32::from_rgb(190, 30, 30);

/// An error in red.
pub fn error_label(ui: &mut egui::Ui, text: impl Into<egui::RichText>) {
    ui.colored_label(ERROR_COLOR, text);
}

/// Labelled row of a two-column grid (every widget added directly to a
/// grid would take a column of its own, so the value side is one cell).
pub fn row(ui: &mut egui::Ui, label: &str, add: impl FnOnce(&mut egui::Ui)) {
    ui.label(label);
    ui.horizontal(add);
    ui.end_row();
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

/// A distinct colour per series of a plot (Tableau 10).
pub fn series_color(k: usize) -> Color32 {
    const PALETTE: [(u8, u8, u8); 10] = [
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
    let (r, g, b) = PALETTE[k % PALETTE.len()];
    Color32::from_rgb(r, g, b)
}

/// A coloured swatch and a name, for the keys above plots.
pub fn key_item(ui: &mut egui::Ui, color: Color32, name: &str, strong: bool) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(16.0, 9.0), egui::Sense::hover());
    ui.painter().rect_filled(rect, 2.0, color);
    let text = egui::RichText::new(name);
    ui.label(if strong { text.strong() } else { text });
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

/// Width of the legend strip at the right of the viewport [points].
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
