//! The colour legend as a CPU image: a translucent panel with the title, a
//! vertical colour bar with ticks and labels, and the overload swatch. The
//! renderer uploads it as a texture and draws it in the top-right corner,
//! so the window and the PNG show the same legend.

use image::{Rgba, RgbaImage};

use super::text::{self, blend_pixel};
use crate::scene::Legend;

const TEXT: [u8; 4] = [34, 40, 49, 255];
const PANEL: [u8; 3] = [255, 255, 255];
const PANEL_ALPHA: f32 = 0.82;
const BORDER: [u8; 3] = [120, 128, 140];

/// Size factor of legend elements for a frame of `frame_height_px`
/// (1 at 720 px).
pub fn ui_scale(frame_height_px: u32) -> f32 {
    (frame_height_px as f32 / 720.0).clamp(0.6, 3.0)
}

/// Margin between the legend and the frame edge [px].
pub fn margin_px(frame_height_px: u32) -> u32 {
    (12.0 * ui_scale(frame_height_px)).round() as u32
}

/// Draws the legend for a frame of the given height.
pub fn rasterize(legend: &Legend, frame_height_px: u32) -> RgbaImage {
    let s = ui_scale(frame_height_px);
    let Some(font) = text::font() else {
        return RgbaImage::new(1, 1);
    };
    let pad = 10.0 * s;
    let title_px = 17.0 * s;
    let label_px = 14.0 * s;
    let bar_w = 16.0 * s;
    let bar_h = (0.4 * frame_height_px as f32).max(60.0);
    let tick_len = 5.0 * s;
    let gap = 4.0 * s;
    let ticks = legend.ticks();
    let over_label = legend.overload_label();
    let label_w = ticks
        .iter()
        .map(|t| &t.label)
        .chain(over_label.iter())
        .map(|l| text::text_width(&font, label_px, l))
        .fold(0.0, f32::max);
    let title_w = text::text_width(&font, title_px, &legend.title);
    let content_w = title_w.max(bar_w + tick_len + gap + label_w);
    let width = (pad * 2.0 + content_w).ceil();
    let title_h = text::ascent(&font, title_px) + 8.0 * s;
    let swatch_h = if over_label.is_some() {
        14.0 * s + 8.0 * s
    } else {
        0.0
    };
    let label_half = 0.5 * text::ascent(&font, label_px);
    let height = (pad * 2.0 + title_h + swatch_h + bar_h + label_half).ceil();
    let mut img = RgbaImage::new(width as u32, height as u32);
    rounded_panel(&mut img, 6.0 * s);

    let mut y = pad + text::ascent(&font, title_px);
    text::draw_text(&mut img, &font, title_px, pad, y, &legend.title, TEXT);
    y += 8.0 * s;
    let bar_x = pad;
    if let (Some(over), Some(over_label)) = (legend.overload_color, &over_label) {
        let sw_h = 14.0 * s;
        fill_rect(&mut img, bar_x, y + label_half, bar_w, sw_h, to_u8(over));
        outline_rect(&mut img, bar_x, y + label_half, bar_w, sw_h);
        let baseline = y + label_half + 0.5 * sw_h + label_half;
        text::draw_text(
            &mut img,
            &font,
            label_px,
            bar_x + bar_w + tick_len + gap,
            baseline,
            over_label,
            TEXT,
        );
        y += swatch_h;
    }
    let bar_top = y + label_half;
    let rows = bar_h.round() as i64;
    for r in 0..rows {
        let t = 1.0 - (r as f32 + 0.5) / bar_h;
        let c = to_u8(legend.colormap.sample(t));
        for x in bar_x.round() as i64..(bar_x + bar_w).round() as i64 {
            blend_pixel(
                &mut img,
                x,
                bar_top.round() as i64 + r,
                [c[0], c[1], c[2]],
                1.0,
            );
        }
    }
    outline_rect(&mut img, bar_x, bar_top, bar_w, bar_h);
    for tick in &ticks {
        let ty = bar_top + bar_h * (1.0 - tick.fraction);
        fill_rect(
            &mut img,
            bar_x + bar_w,
            ty - 0.5 * s.max(1.0),
            tick_len,
            s.max(1.0),
            TEXT,
        );
        text::draw_text(
            &mut img,
            &font,
            label_px,
            bar_x + bar_w + tick_len + gap,
            ty + label_half,
            &tick.label,
            TEXT,
        );
    }
    img
}

fn to_u8(c: [f32; 4]) -> [u8; 4] {
    c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
}

fn fill_rect(img: &mut RgbaImage, x: f32, y: f32, w: f32, h: f32, c: [u8; 4]) {
    let a = f32::from(c[3]) / 255.0;
    for py in y.round() as i64..(y + h).round().max(y.round() + 1.0) as i64 {
        for px in x.round() as i64..(x + w).round() as i64 {
            blend_pixel(img, px, py, [c[0], c[1], c[2]], a);
        }
    }
}

fn outline_rect(img: &mut RgbaImage, x: f32, y: f32, w: f32, h: f32) {
    let (x0, y0) = (x.round() as i64, y.round() as i64);
    let (x1, y1) = ((x + w).round() as i64 - 1, (y + h).round() as i64 - 1);
    for px in x0..=x1 {
        blend_pixel(img, px, y0, BORDER, 1.0);
        blend_pixel(img, px, y1, BORDER, 1.0);
    }
    for py in y0..=y1 {
        blend_pixel(img, x0, py, BORDER, 1.0);
        blend_pixel(img, x1, py, BORDER, 1.0);
    }
}

/// Fills the image with a translucent rounded rectangle with a thin border,
/// anti-aliased by the distance to the rounded outline.
fn rounded_panel(img: &mut RgbaImage, radius: f32) {
    let (w, h) = (img.width() as f32, img.height() as f32);
    for (x, y, p) in img.enumerate_pixels_mut() {
        let (cx, cy) = (x as f32 + 0.5, y as f32 + 0.5);
        let qx = (cx - w * 0.5).abs() - (w * 0.5 - radius);
        let qy = (cy - h * 0.5).abs() - (h * 0.5 - radius);
        let outside = (qx.max(0.0).powi(2) + qy.max(0.0).powi(2)).sqrt() + qx.max(qy).min(0.0);
        let d = outside - radius; // < 0 inside
        let cover = (0.5 - d).clamp(0.0, 1.0);
        let border = (1.0 - (d + 0.75).abs()).clamp(0.0, 1.0);
        let a = cover * PANEL_ALPHA;
        let mut rgb = PANEL;
        if border > 0.0 {
            for k in 0..3 {
                rgb[k] = (f32::from(PANEL[k]) * (1.0 - border) + f32::from(BORDER[k]) * border)
                    .round() as u8;
            }
        }
        *p = Rgba([rgb[0], rgb[1], rgb[2], (a * 255.0).round() as u8]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ColorMode;

    /// The legend image shows the colour map's ends at the bar's ends (within
    /// 8 of 255 per channel: the bar's end rows sit half a row inside) and
    /// the overload colour above the bar, on a translucent panel.
    #[test]
    fn legend_shows_map_ends_and_overload_swatch() {
        let legend = Legend::for_mode(ColorMode::Activity);
        let img = rasterize(&legend, 720);
        let find = |c: [f32; 4]| {
            let c = to_u8(c);
            img.enumerate_pixels()
                .filter(|(_, _, p)| {
                    (0..3).all(|k| (i32::from(p.0[k]) - i32::from(c[k])).abs() <= 8)
                })
                .map(|(_, y, _)| y)
                .collect::<Vec<u32>>()
        };
        let top = find(legend.colormap.sample(1.0));
        let bottom = find(legend.colormap.sample(0.0));
        let over = find(crate::scene::colormap::OVERLOAD_COLOR);
        assert!(!top.is_empty() && !bottom.is_empty() && !over.is_empty());
        let mean = |v: &Vec<u32>| v.iter().map(|&y| y as f32).sum::<f32>() / v.len() as f32;
        assert!(mean(&over) < mean(&top) && mean(&top) < mean(&bottom));
        let corner = img.get_pixel(0, 0).0[3];
        let centre = img.get_pixel(img.width() / 2, 5).0[3];
        assert!(
            corner < 60 && centre > 150,
            "corner alpha {corner}, panel {centre}"
        );
    }
}
