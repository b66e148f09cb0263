//! A diff's pictures: the error heatmap with its colour bar, the highlight overlay and
//! the test | reference | heatmap composite. Pure pixel work; encoding is the I/O edge's.

use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_filled_rect_mut, draw_line_segment_mut};
use imageproc::rect::Rect;
use rayon::prelude::*;

use crate::diff::{larger, Diff, ErrorMap, HighlightAnalysis, Region, Verdict};
use crate::pictured::{composite_factor, Shown};
pub use crate::presentation::draw::error_color;
use crate::presentation::draw::{draw_color_bar, paste, text, text_extent, INK, PAPER, TEXT_SIZE};

/// Uncompared (background) pixels of a heatmap: an 8-pixel grey checkerboard, outside the
/// colormap's hues so "no data" never reads as "no error".
pub const BACKGROUND_CHECKER: [[u8; 3]; 2] = [[72, 72, 72], [104, 104, 104]];
const BAR_PANEL: u32 = 84;
const MIN_PANEL_HEIGHT: u32 = 160;
const CAPTION_HEIGHT: u32 = 20;

/// Outline colour of a verdict; `None` is a spurious highlight.
pub fn verdict_color(verdict: Option<Verdict>) -> [u8; 3] {
    match verdict {
        Some(Verdict::Missed) => [255, 40, 40],
        Some(Verdict::Attenuated) => [255, 170, 0],
        Some(Verdict::Distorted) => [255, 240, 0],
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

/// Entries of the colour table the heatmap is drawn from: finer than 8-bit output needs.
const TABLE: usize = 4096;

/// Pixels of a heatmap row checked at a time for having no error at all.
const RUN: usize = 64;

/// An error map's heatmap colours, reduced by `k`: each k × k block (clipped at the edges)
/// shows its largest error and is compared if any of its pixels is, the values of
/// [`max_reduce`](crate::diff::max_reduce)`(map, k)` without that map, so that the
/// composite draws from the full map.
struct ErrorColors<'a> {
    map: &'a ErrorMap,
    k: usize,
    scale: f32,
    /// The colormap at j/(TABLE − 1) of the scale: evaluating it per pixel dominated
    /// drawing, and the table keeps both ends exact.
    table: Vec<[u8; 3]>,
    /// The colour of no error: most compared pixels of a render pair have none, and
    /// theirs needs no lookup.
    no_error: [u8; 3],
}

impl<'a> ErrorColors<'a> {
    fn new(map: &'a ErrorMap, k: u32, scale: f32) -> Self {
        let table: Vec<[u8; 3]> =
            (0..TABLE).map(|j| error_color(scale * j as f32 / (TABLE - 1) as f32, scale)).collect();
        let mut colors = ErrorColors { map, k: k as usize, scale, table, no_error: [0; 3] };
        colors.no_error = colors.color(0.0);
        colors
    }

    fn width(&self) -> u32 {
        self.map.width.div_ceil(self.k as u32)
    }

    fn height(&self) -> u32 {
        self.map.height.div_ceil(self.k as u32)
    }

    fn color(&self, e: f32) -> [u8; 3] {
        let t = if self.scale > 0.0 { e / self.scale } else { 1.0 };
        self.table[((t * (TABLE - 1) as f32 + 0.5) as usize).min(TABLE - 1)] // t ≥ 0: rounds to nearest
    }

    /// Row `y`'s colours into `pixels` ([`Self::width`] of them); uncompared pixels as the
    /// grey checkerboard.
    fn row(&self, y: usize, pixels: &mut [[u8; 3]]) {
        if self.k > 1 {
            return self.reduced_row(y, pixels);
        }
        let row = y * self.map.width as usize..(y + 1) * self.map.width as usize;
        let (mask, errors) = (&self.map.mask[row.clone()], &self.map.max_channel[row]);
        // A run of compared pixels without error is copied at once.
        let no_error = self.no_error;
        let no_error_run = [no_error; RUN];
        let runs = pixels.chunks_mut(RUN).zip(mask.chunks(RUN).zip(errors.chunks(RUN)));
        for (run, (pixels, (mask, errors))) in runs.enumerate() {
            // Both folds are plain vector loops; ±0 alone has no bits but the sign.
            let compared = mask.iter().fold(true, |all, &on| all & on);
            if compared && errors.iter().fold(0, |bits, e| bits | e.to_bits()) << 1 == 0 {
                pixels.copy_from_slice(&no_error_run[..pixels.len()]);
                continue;
            }
            for (x, (pixel, (&on, &e))) in (run * RUN..).zip(pixels.iter_mut().zip(mask.iter().zip(errors))) {
                *pixel = match (on, e == 0.0) {
                    (true, true) => no_error,
                    (true, false) => self.color(e),
                    (false, _) => BACKGROUND_CHECKER[(x / 8 + y / 8) % 2],
                };
            }
        }
    }

    fn reduced_row(&self, y: usize, pixels: &mut [[u8; 3]]) {
        let (width, k) = (self.map.width as usize, self.k);
        // Down the block's rows column by column (plain vector loops), then across each
        // block's columns. Uncompared pixels hold 0, so the largest over all of a block's
        // pixels is exact.
        let (mut on, mut largest) = (vec![false; width], vec![0f32; width]);
        for r in y * k..(y * k + k).min(self.map.height as usize) {
            let source = r * width..(r + 1) * width;
            for (on, &o) in on.iter_mut().zip(&self.map.mask[source.clone()]) {
                *on |= o;
            }
            for (largest, &e) in largest.iter_mut().zip(&self.map.max_channel[source]) {
                *largest = larger(*largest, e);
            }
        }
        let blocks = on.chunks(k).zip(largest.chunks(k));
        for (x, (pixel, (on, largest))) in pixels.iter_mut().zip(blocks).enumerate() {
            *pixel = if on.contains(&true) {
                match largest.iter().fold(0f32, |a, &e| larger(a, e)) {
                    0.0 => self.no_error,
                    e => self.color(e),
                }
            } else {
                BACKGROUND_CHECKER[(x / 8 + y / 8) % 2]
            };
        }
    }

    /// The heatmap panel's size: the colours with the colour bar's panel beside them, at
    /// least [`MIN_PANEL_HEIGHT`] tall.
    fn panel_size(&self) -> (u32, u32) {
        (self.width() + BAR_PANEL, self.height().max(MIN_PANEL_HEIGHT))
    }

    /// Draws the heatmap panel into `canvas` at (x, y): the colours, and the colour bar
    /// with its ticks beside them (`paper` as for [`Self::draw`]).
    fn draw_panel(&self, canvas: &mut RgbImage, (x, y): (u32, u32), paper: bool) {
        self.draw(canvas, (x, y), paper);
        let bottom = y + self.panel_size().1 - 9;
        draw_color_bar(canvas, x + self.width() + 8, y + 8, bottom, self.scale, tick_label);
    }

    /// Draws the colours into `canvas` with their top-left corner at (x, y), rows in
    /// parallel; with `paper`, the rest of each row and the rows below them are filled with
    /// paper, so that a fresh canvas need not be filled first.
    fn draw(&self, canvas: &mut RgbImage, (x, y): (u32, u32), paper: bool) {
        let (row_bytes, (x, w, h)) = (canvas.width() as usize * 3, (x as usize, self.width() as usize, self.height()));
        canvas.par_chunks_mut(row_bytes).skip(y as usize).enumerate().for_each(|(row, canvas_row)| {
            let pixels = canvas_row.as_chunks_mut::<3>().0;
            if row < h as usize {
                self.row(row, &mut pixels[x..x + w]);
                if paper {
                    pixels[..x].fill(PAPER.0);
                    pixels[x + w..].fill(PAPER.0);
                }
            } else if paper {
                pixels.fill(PAPER.0);
            }
        });
    }
}

/// The max-channel error as magma on 0..`scale`, compared pixels only, with a colour bar
/// and six numeric ticks to the right.
pub fn heatmap_image(map: &ErrorMap, scale: f32) -> RgbImage {
    let errors = ErrorColors::new(map, 1, scale);
    let (width, height) = errors.panel_size();
    // Every byte is written below, paper where there is no colour: the image need not be
    // filled first.
    let mut image = RgbImage::new(width, height);
    errors.draw_panel(&mut image, (0, 0), true);
    image
}

/// The max-channel error as magma on 0..`scale`, without colour bar, at the map's size.
pub fn plain_heatmap(map: &ErrorMap, scale: f32) -> RgbImage {
    let mut image = RgbImage::new(map.width, map.height);
    ErrorColors::new(map, 1, scale).draw(&mut image, (0, 0), false);
    image
}

/// The reference with each highlight region's boundary drawn in its verdict's colour and
/// its id beside it, and a legend strip below.
pub fn highlight_overlay(reference: &Shown, analysis: &HighlightAnalysis) -> RgbImage {
    let (w, h) = reference.image.dimensions();
    let legend = 22;
    let mut image = RgbImage::from_pixel(w.max(360), h + legend, PAPER);
    paste(&mut image, &reference.image, 0, 0);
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
    }
    let all: Vec<&Region> = highlights.regions.iter().chain(&highlights.spurious).collect();
    let labels: Vec<(String, (u32, u32))> = all
        .iter()
        .map(|r| {
            let label = region_label(r.id, r.verdict.is_none());
            let size = text_extent(&label);
            (label, size)
        })
        .collect();
    let boxes: Vec<[u32; 4]> = all.iter().map(|r| r.bbox).collect();
    let sizes: Vec<(u32, u32)> = labels.iter().map(|l| l.1).collect();
    for ((region, (label, _)), place) in all.iter().zip(&labels).zip(place_labels(&boxes, &sizes, w, h)) {
        let Some(rect) = place else { continue };
        let color = Rgb(verdict_color(region.verdict));
        let b = region.bbox;
        let touching = rect.left() <= b[2] as i32 + 3
            && rect.right() >= b[0] as i32 - 3
            && rect.top() <= b[3] as i32 + 3
            && rect.bottom() >= b[1] as i32 - 3;
        if !touching {
            // A label pushed away by its neighbours points back at its region.
            let from = ((rect.left() + rect.right()) as f32 / 2.0, (rect.top() + rect.bottom()) as f32 / 2.0);
            let to = (region.centroid[0] as f32, region.centroid[1] as f32);
            draw_line_segment_mut(&mut image, from, to, color);
        }
        text(&mut image, color, rect.left(), rect.top(), label);
    }
    let mut x = 4;
    for (name, verdict) in [
        ("missed", Some(Verdict::Missed)),
        ("attenuated", Some(Verdict::Attenuated)),
        ("distorted", Some(Verdict::Distorted)),
        ("captured", Some(Verdict::Captured)),
        ("spurious (s)", None),
    ] {
        draw_filled_rect_mut(&mut image, Rect::at(x, h as i32 + 5).of_size(12, 12), Rgb(verdict_color(verdict)));
        text(&mut image, INK, x + 16, h as i32 + 4, name);
        x += 20 + text_extent(name).0 as i32 + 10;
    }
    image
}

/// Where each region's label goes: `sizes[k]` is label k's text size, `boxes[k]` its
/// region's inclusive bounding box. Labels never overlap one another and stay inside the
/// `width` × `height` image: each takes the first free spot beside its region (right, left,
/// above, below), then spots further out; a label with no free spot within the image is
/// left out (`None`). Deterministic: regions in order.
pub fn place_labels(boxes: &[[u32; 4]], sizes: &[(u32, u32)], width: u32, height: u32) -> Vec<Option<Rect>> {
    let mut placed: Vec<Rect> = Vec::new();
    let overlaps = |a: &Rect, b: &Rect| {
        a.left() <= b.right() && b.left() <= a.right() && a.top() <= b.bottom() && b.top() <= a.bottom()
    };
    let step = TEXT_SIZE as i32;
    boxes
        .iter()
        .zip(sizes)
        .map(|(b, &(tw, th))| {
            let (tw, th) = (tw.max(1), th.max(1));
            if tw > width || th > height {
                return None;
            }
            let (x0, y0, x1, y1) = (b[0] as i32, b[1] as i32, b[2] as i32, b[3] as i32);
            let (tw_i, th_i) = (tw as i32, th as i32);
            let fits = |x: i32, y: i32| x >= 0 && y >= 0 && x + tw_i <= width as i32 && y + th_i <= height as i32;
            let reach = width.max(height) as i32;
            let mut ring = 0;
            while ring * step <= reach {
                let d = ring * step;
                let spots = [
                    (x1 + 2 + d, y0 - th_i),
                    (x0 - 2 - tw_i - d, y0 - th_i),
                    (x1 + 2 + d, y1 + 1),
                    (x0 - 2 - tw_i - d, y1 + 1),
                    (x0, y0 - th_i - 1 - d),
                    (x0, y1 + 2 + d),
                    (x1 + 2 + d, y0 - th_i - d),
                    (x0 - 2 - tw_i - d, y1 + 1 + d),
                ];
                for (x, y) in spots {
                    // Clamped into the image, then checked against every placed label.
                    let (x, y) = (x.clamp(0, width as i32 - tw_i), y.clamp(0, height as i32 - th_i));
                    let rect = Rect::at(x, y).of_size(tw, th);
                    if fits(x, y) && !placed.iter().any(|p| overlaps(p, &rect)) {
                        placed.push(rect);
                        return Some(rect);
                    }
                }
                ring += 1;
            }
            None
        })
        .collect()
}

fn region_label(id: u32, spurious: bool) -> String {
    if spurious {
        format!("s{id}")
    } else {
        id.to_string()
    }
}

/// test | reference | heatmap side by side, each under its caption, reduced by
/// ⌈height / [`COMPOSITE_MAX_HEIGHT`](crate::pictured::COMPOSITE_MAX_HEIGHT)⌉ when the frames are taller than that.
pub fn composite(test: &Shown, reference: &Shown, map: &ErrorMap, scale: f32, captions: [&str; 3]) -> RgbImage {
    let k = composite_factor(test.image.height());
    // The heatmap panel is heatmap_image's of the reduced map, drawn in place.
    let errors = ErrorColors::new(map, k, scale);
    let sizes = [test.panel().dimensions(), reference.panel().dimensions(), errors.panel_size()];
    let gap = 6;
    let width = sizes.iter().map(|s| s.0).sum::<u32>() + gap * 2;
    let height = CAPTION_HEIGHT + sizes.iter().map(|s| s.1).max().unwrap_or(0);
    let mut image = RgbImage::from_pixel(width, height, PAPER);
    let mut x = 0;
    for ((panel, size), caption) in
        [Some(test.panel()), Some(reference.panel()), None].into_iter().zip(sizes).zip(captions)
    {
        let caption = if k == 1 { caption.to_owned() } else { format!("{caption} (1/{k} size)") };
        text(&mut image, INK, x as i32 + 2, 3, &caption);
        if let Some(panel) = panel {
            paste(&mut image, panel, x, CAPTION_HEIGHT);
        } else {
            errors.draw_panel(&mut image, (x, CAPTION_HEIGHT), false);
        }
        x += size.0 + gap;
    }
    image
}

/// The diff's pictures, ready to encode.
pub struct DiffImages {
    /// The max-channel error in magma with its colour bar.
    pub heatmap: image::RgbImage,
    /// The reference with its highlight regions outlined; only with terms.
    pub highlights: Option<image::RgbImage>,
    /// test | reference | heatmap with captions.
    pub composite: image::RgbImage,
}

/// Draws a diff's heatmap (on 0..`scale`), highlight overlay and composite. `names` are
/// what the test and the reference are, for the captions.
pub fn images(diff: &Diff, reference: &Shown, test: &Shown, scale: f64, names: [&str; 2]) -> DiffImages {
    let captions =
        [format!("test: {}", names[0]), format!("reference: {}", names[1]), format!("max-channel error, 0..{scale}")];
    let ((heatmap, highlights), composite) = rayon::join(
        || {
            rayon::join(
                || heatmap_image(&diff.error, scale as f32),
                || diff.highlights.as_ref().map(|analysis| highlight_overlay(reference, analysis)),
            )
        },
        || composite(test, reference, &diff.error, scale as f32, [&captions[0], &captions[1], &captions[2]]),
    );
    DiffImages { heatmap, highlights, composite }
}
