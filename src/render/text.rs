//! Anti-aliased text on CPU images, for the legend of rendered frames.
//!
//! The font is DejaVu Sans reduced to Latin-1 letters and a few symbols
//! (`assets/fonts/`, Bitstream Vera licence, text kept beside it); it is
//! embedded so rendering never depends on fonts installed on the machine.

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use image::{Rgba, RgbaImage};

static FONT_DATA: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

/// The embedded font; `None` only if the embedded file were corrupt, which
/// a unit test rules out.
pub fn font() -> Option<FontRef<'static>> {
    FontRef::try_from_slice(FONT_DATA).ok()
}

/// Width of `text` at `px` pixels per em.
pub fn text_width(font: &FontRef<'_>, px: f32, text: &str) -> f32 {
    let scaled = font.as_scaled(PxScale::from(px));
    let mut width = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = prev {
            width += scaled.kern(p, id);
        }
        width += scaled.h_advance(id);
        prev = Some(id);
    }
    width
}

/// Height above the baseline of capital letters, approximately \[px\].
pub fn ascent(font: &FontRef<'_>, px: f32) -> f32 {
    font.as_scaled(PxScale::from(px)).ascent()
}

/// Draws `text` with its baseline at `baseline_y`, starting at `x`, in an
/// sRGB colour with straight alpha, blended over what is there.
pub fn draw_text(
    img: &mut RgbaImage,
    font: &FontRef<'_>,
    px: f32,
    x: f32,
    baseline_y: f32,
    text: &str,
    color: [u8; 4],
) {
    let scale = PxScale::from(px);
    let scaled = font.as_scaled(scale);
    let mut caret = x;
    let mut prev = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = prev {
            caret += scaled.kern(p, id);
        }
        let glyph = id.with_scale_and_position(scale, point(caret, baseline_y));
        caret += scaled.h_advance(id);
        prev = Some(id);
        let Some(outline) = font.outline_glyph(glyph) else {
            continue;
        };
        let bounds = outline.px_bounds();
        outline.draw(|gx, gy, coverage| {
            let px_x = bounds.min.x as i64 + i64::from(gx);
            let px_y = bounds.min.y as i64 + i64::from(gy);
            let a = f32::from(color[3]) / 255.0 * coverage.clamp(0.0, 1.0);
            blend_pixel(img, px_x, px_y, [color[0], color[1], color[2]], a);
        });
    }
}

/// Blends an sRGB colour with opacity `alpha` over pixel (x, y) ("over"
/// with straight alpha); pixels outside the image are ignored.
pub fn blend_pixel(img: &mut RgbaImage, x: i64, y: i64, rgb: [u8; 3], alpha: f32) {
    if x < 0 || y < 0 || x >= i64::from(img.width()) || y >= i64::from(img.height()) {
        return;
    }
    if alpha <= 0.0 {
        return;
    }
    let dst = img.get_pixel(x as u32, y as u32).0;
    let da = f32::from(dst[3]) / 255.0;
    let out_a = alpha + da * (1.0 - alpha);
    let mut out = [0u8; 4];
    for k in 0..3 {
        let s = f32::from(rgb[k]);
        let d = f32::from(dst[k]);
        let v = if out_a > 0.0 {
            (s * alpha + d * da * (1.0 - alpha)) / out_a
        } else {
            0.0
        };
        out[k] = v.round().clamp(0.0, 255.0) as u8;
    }
    out[3] = (out_a * 255.0).round().clamp(0.0, 255.0) as u8;
    img.put_pixel(x as u32, y as u32, Rgba(out));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The embedded font parses and has every glyph the legend uses.
    #[test]
    fn embedded_font_has_legend_glyphs() {
        let f = font().expect("embedded font parses");
        for c in "Activity F_cem / F_max 0123456789.,>-".chars() {
            assert_ne!(f.glyph_id(c).0, 0, "glyph for {c:?} missing");
        }
    }

    /// Drawing dark text on a white image darkens pixels inside the text
    /// box only.
    #[test]
    fn text_darkens_pixels_inside_its_box_only() {
        let f = font().expect("font");
        let mut img = RgbaImage::from_pixel(120, 40, Rgba([255, 255, 255, 255]));
        draw_text(&mut img, &f, 20.0, 5.0, 28.0, "Test", [0, 0, 0, 255]);
        let w = text_width(&f, 20.0, "Test");
        assert!(w > 30.0 && w < 60.0, "width {w}");
        let mut dark_inside = 0;
        for (x, y, p) in img.enumerate_pixels() {
            if p.0[0] < 128 {
                assert!(
                    x as f32 >= 4.0 && (x as f32) <= 6.0 + w && y <= 30,
                    "stray at {x},{y}"
                );
                dark_inside += 1;
            }
        }
        assert!(dark_inside > 40, "only {dark_inside} dark pixels");
    }
}
