//! The diff's pictures: the error heatmap with its colour bar, the highlight overlay and
//! the test | reference | heatmap composite. Pure pixel work; encoding is the I/O edge's.

use std::sync::OnceLock;

use ab_glyph::{FontRef, PxScale};
use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_filled_rect_mut, draw_text_mut, text_size};
use imageproc::rect::Rect;

use super::{ErrorMap, HighlightAnalysis, Verdict};
use crate::frame::Frame;

/// Uncompared (background) pixels of a heatmap: an 8-pixel grey checkerboard, outside the
/// colormap's hues so "no data" never reads as "no error".
pub const BACKGROUND_CHECKER: [[u8; 3]; 2] = [[72, 72, 72], [104, 104, 104]];
const PAPER: Rgb<u8> = Rgb([255, 255, 255]);
const INK: Rgb<u8> = Rgb([0, 0, 0]);
const TEXT_SIZE: f32 = 13.0;
const BAR_PANEL: u32 = 84;
const MIN_PANEL_HEIGHT: u32 = 160;
const CAPTION_HEIGHT: u32 = 20;

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(dejavu::sans::regular()).expect("DejaVu Sans parses"))
}

fn text(image: &mut RgbImage, color: Rgb<u8>, x: i32, y: i32, label: &str) {
    draw_text_mut(image, color, x, y, PxScale::from(TEXT_SIZE), font(), label);
}

/// The magma colour of error `e` on the scale 0..`scale`: 0 is magma's dark end, `scale`
/// and above its light end.
pub fn error_color(e: f32, scale: f32) -> [u8; 3] {
    let t = if scale > 0.0 { f64::from(e / scale).clamp(0.0, 1.0) } else { 1.0 };
    let c = colorous::MAGMA.eval_continuous(if t.is_nan() { 1.0 } else { t });
    [c.r, c.g, c.b]
}

/// Outline colour of a verdict; `None` is a spurious highlight.
pub fn verdict_color(verdict: Option<Verdict>) -> [u8; 3] {
    match verdict {
        Some(Verdict::Missed) => [255, 40, 40],
        Some(Verdict::Attenuated) => [255, 170, 0],
        Some(Verdict::Captured) => [0, 200, 255],
        None => [255, 0, 255],
    }
}

/// A tick value with the fewest decimals (up to 6) that write every multiple of `step`
/// exactly.
fn tick_label(value: f32, step: f32) -> String {
    let exact = |d: i32| {
        let scaled = f64::from(step) * 10f64.powi(d);
        (scaled - scaled.round()).abs() < 1e-4
    };
    let decimals = (0..=6).find(|&d| exact(d)).unwrap_or(6) as usize;
    format!("{value:.decimals$}")
}

/// The max-channel error as magma on 0..`scale`, compared pixels only, with a colour bar
/// and six numeric ticks to the right.
pub fn heatmap_image(map: &ErrorMap, scale: f32) -> RgbImage {
    let (w, h) = (map.width, map.height);
    let height = h.max(MIN_PANEL_HEIGHT);
    let mut image = RgbImage::from_pixel(w + BAR_PANEL, height, PAPER);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let color = if map.mask[i] {
                error_color(map.max_channel[i], scale)
            } else {
                BACKGROUND_CHECKER[((x / 8 + y / 8) % 2) as usize]
            };
            image.put_pixel(x, y, Rgb(color));
        }
    }
    // The bar: top is `scale`, bottom 0.
    let (bar_x, bar_top, bar_bottom) = (w + 8, 8u32, height - 9);
    let span = (bar_bottom - bar_top) as f32;
    for y in bar_top..=bar_bottom {
        let e = scale * (bar_bottom - y) as f32 / span;
        draw_filled_rect_mut(&mut image, Rect::at(bar_x as i32, y as i32).of_size(14, 1), Rgb(error_color(e, scale)));
    }
    let step = scale / 5.0;
    for k in 0..=5 {
        let value = step * k as f32;
        let y = bar_bottom as f32 - span * k as f32 / 5.0;
        draw_filled_rect_mut(&mut image, Rect::at(bar_x as i32 + 14, y as i32).of_size(4, 1), INK);
        let label = if k == 5 { format!("≥{}", tick_label(value, step)) } else { tick_label(value, step) };
        text(&mut image, INK, bar_x as i32 + 21, y as i32 - 7, &label);
    }
    image
}

/// A frame's displayed colours as an image.
fn frame_image(frame: &Frame) -> RgbImage {
    RgbImage::from_raw(frame.width, frame.height, frame.to_rgb8()).expect("frame buffer matches its size")
}

/// The reference with each highlight region's boundary drawn in its verdict's colour and
/// its id beside it, and a legend strip below.
pub fn highlight_overlay(reference: &Frame, analysis: &HighlightAnalysis) -> RgbImage {
    let (w, h) = (reference.width, reference.height);
    let legend = 22;
    let mut image = RgbImage::from_pixel(w.max(360), h + legend, PAPER);
    image::imageops::replace(&mut image, &frame_image(reference), 0, 0);
    let highlights = &analysis.highlights;
    let layers = [(&analysis.reference_labels, &highlights.regions), (&analysis.spurious_labels, &highlights.spurious)];
    for (labels, regions) in layers {
        let at = |x: i64, y: i64| -> u32 {
            if x < 0 || y < 0 || x >= i64::from(w) || y >= i64::from(h) {
                0
            } else {
                labels[(y as u32 * w + x as u32) as usize]
            }
        };
        for y in 0..h {
            for x in 0..w {
                let id = labels[(y * w + x) as usize];
                let (xi, yi) = (i64::from(x), i64::from(y));
                let boundary =
                    id != 0 && [(-1, 0), (1, 0), (0, -1), (0, 1)].iter().any(|(dx, dy)| at(xi + dx, yi + dy) != id);
                if boundary {
                    image.put_pixel(x, y, Rgb(verdict_color(regions[id as usize - 1].verdict)));
                }
            }
        }
        for region in regions.iter() {
            let color = Rgb(verdict_color(region.verdict));
            let label = region_label(region.id, region.verdict.is_none());
            let (tw, th) = text_size(PxScale::from(TEXT_SIZE), font(), &label);
            let x = (i64::from(region.bbox[2]) + 2).min(i64::from(w) - i64::from(tw)).max(0);
            let y = (i64::from(region.bbox[1]) - i64::from(th)).max(0);
            text(&mut image, color, x as i32, y as i32, &label);
        }
    }
    let mut x = 4;
    for (name, verdict) in [
        ("missed", Some(Verdict::Missed)),
        ("attenuated", Some(Verdict::Attenuated)),
        ("captured", Some(Verdict::Captured)),
        ("spurious (s)", None),
    ] {
        draw_filled_rect_mut(&mut image, Rect::at(x, h as i32 + 5).of_size(12, 12), Rgb(verdict_color(verdict)));
        text(&mut image, INK, x + 16, h as i32 + 4, name);
        x += 20 + text_size(PxScale::from(TEXT_SIZE), font(), name).0 as i32 + 10;
    }
    image
}

fn region_label(id: u32, spurious: bool) -> String {
    if spurious {
        format!("s{id}")
    } else {
        id.to_string()
    }
}

/// test | reference | heatmap side by side, each under its caption.
pub fn composite(test: &Frame, reference: &Frame, heatmap: &RgbImage, captions: [&str; 3]) -> RgbImage {
    let panels = [frame_image(test), frame_image(reference), heatmap.clone()];
    let gap = 6;
    let width = panels.iter().map(|p| p.width()).sum::<u32>() + gap * 2;
    let height = CAPTION_HEIGHT + panels.iter().map(|p| p.height()).max().unwrap_or(0);
    let mut image = RgbImage::from_pixel(width, height, PAPER);
    let mut x = 0;
    for (panel, caption) in panels.iter().zip(captions) {
        text(&mut image, INK, x as i32 + 2, 3, caption);
        image::imageops::replace(&mut image, panel, i64::from(x), i64::from(CAPTION_HEIGHT));
        x += panel.width() + gap;
    }
    image
}
