//! The drawing every picture shares: the error colormap, the embedded font, text, pasting
//! panels and the colour bar.

use std::sync::OnceLock;

use ab_glyph::{FontRef, PxScale};
use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_filled_rect_mut, draw_text_mut, text_size};
use imageproc::rect::Rect;
use rayon::prelude::*;

/// The magma colour of error `e` on the scale 0..`scale`: 0 is magma's dark end, `scale`
/// and above its light end.
pub fn error_color(e: f32, scale: f32) -> [u8; 3] {
    let t = if scale > 0.0 { f64::from(e / scale).clamp(0.0, 1.0) } else { 1.0 };
    let c = colorous::MAGMA.eval_continuous(if t.is_nan() { 1.0 } else { t });
    [c.r, c.g, c.b]
}

/// The background of every picture.
pub(crate) const PAPER: Rgb<u8> = Rgb([255, 255, 255]);
/// Text and tick marks.
pub(crate) const INK: Rgb<u8> = Rgb([0, 0, 0]);
/// Caption text height in pixels.
pub(crate) const TEXT_SIZE: f32 = 13.0;

pub(crate) fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(dejavu::sans::regular()).expect("DejaVu Sans parses"))
}

pub(crate) fn text(image: &mut RgbImage, color: Rgb<u8>, x: i32, y: i32, label: &str) {
    draw_text_mut(image, color, x, y, PxScale::from(TEXT_SIZE), font(), label);
}

/// The width and height `label` takes when drawn by [`text`].
pub(crate) fn text_extent(label: &str) -> (u32, u32) {
    text_size(PxScale::from(TEXT_SIZE), font(), label)
}

/// A colour bar at `x` from `top` (the scale) to `bottom` (0) with six ticks labelled by
/// `label(value, step)`.
pub(crate) fn draw_color_bar(
    image: &mut RgbImage,
    x: u32,
    top: u32,
    bottom: u32,
    scale: f32,
    label: impl Fn(f32, f32) -> String,
) {
    let span = (bottom - top) as f32;
    for y in top..=bottom {
        let e = scale * (bottom - y) as f32 / span;
        draw_filled_rect_mut(image, Rect::at(x as i32, y as i32).of_size(14, 1), Rgb(error_color(e, scale)));
    }
    let step = scale / 5.0;
    for k in 0..=5 {
        let value = step * k as f32;
        let y = bottom as f32 - span * k as f32 / 5.0;
        draw_filled_rect_mut(image, Rect::at(x as i32 + 14, y as i32).of_size(4, 1), INK);
        let text_label = if k == 5 { format!("≥{}", label(value, step)) } else { label(value, step) };
        text(image, INK, x as i32 + 21, y as i32 - 7, &text_label);
    }
}

/// Copies `panel` into `canvas` with its top-left corner at (x, y), row by row.
pub(crate) fn paste(canvas: &mut RgbImage, panel: &RgbImage, x: u32, y: u32) {
    let (canvas_row, panel_row) = (canvas.width() as usize * 3, panel.width() as usize * 3);
    let offset = x as usize * 3;
    let rows = canvas.par_chunks_mut(canvas_row).skip(y as usize).zip(panel.par_chunks(panel_row));
    rows.for_each(|(target, source)| target[offset..offset + panel_row].copy_from_slice(source));
}
