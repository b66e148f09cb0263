//! [`Shown`]: a frame as the pictures show it, built from the whole frame or band by band
//! (so a large frame's floats never need to exist at once).

use image::RgbImage;
use rayon::prelude::*;

use crate::diff::{
    check_dimensions, check_sizes, BandedDiff, Coverage, Diff, DiffError, DiffOptions, F32x4, TermWeights,
};
use crate::frame::{levels_of, to_level, Frame, Pixels8};

/// Tallest panel in a composite: larger inputs are reduced by an integer factor, so the
/// composite stays viewable (the full-resolution heatmap is its own file).
pub const COMPOSITE_MAX_HEIGHT: u32 = 1024;

/// The integer reduction that brings `height` within [`COMPOSITE_MAX_HEIGHT`].
pub(crate) fn composite_factor(height: u32) -> u32 {
    height.div_ceil(COMPOSITE_MAX_HEIGHT).max(1)
}

/// A frame's displayed 8-bit colours and, for a frame taller than
/// [`COMPOSITE_MAX_HEIGHT`], the composite's panel reduced from its float colours.
pub struct Shown {
    /// The displayed colours.
    pub image: RgbImage,
    /// The reduced panel; none when the frame fits the composite as it is.
    reduced: Option<RgbImage>,
}

impl Shown {
    /// A whole frame.
    pub fn of(frame: &Frame) -> Shown {
        let mut panel = ReducedPanel::new(frame.width, frame.height);
        panel.add_band(frame);
        panel.finish(frame.to_rgb8())
    }

    /// 8-bit RGB colours as shown: the panel reduced from them as [`Shown::of`] reduces a
    /// frame's (to the same levels), its rows in parallel.
    pub fn of_rgb8(width: u32, height: u32, rgb: Vec<u8>) -> Shown {
        let reduced = reduced_panel(width, height, &rgb);
        Shown { image: RgbImage::from_raw(width, height, rgb).expect("colours match the image's size"), reduced }
    }

    /// An 8-bit image as shown ([`Shown::of_rgb8`] of its colours, alpha dropped).
    pub fn of_pixels(pixels: Pixels8) -> Shown {
        let (width, height) = (pixels.width, pixels.height);
        Shown::of_rgb8(width, height, pixels.into_rgb())
    }

    /// The composite's panel: the reduced one, or the image itself.
    pub fn panel(&self) -> &RgbImage {
        self.reduced.as_ref().unwrap_or(&self.image)
    }
}

/// The reduced panel of [`Shown::of_rgb8`]; none when the image fits the composite as it is.
fn reduced_panel(width: u32, height: u32, rgb: &[u8]) -> Option<RgbImage> {
    assert_eq!(rgb.len(), 3 * width as usize * height as usize, "colours match the image's size");
    let k = composite_factor(height);
    if k == 1 {
        return None;
    }
    let (w, h) = (width.div_ceil(k), height.div_ceil(k));
    let (source_row, k) = (3 * width as usize, k as usize);
    let mut out = vec![0u8; 3 * w as usize * h as usize];
    // Whole blocks' means by their sums: a division per channel per block would cost
    // more than the sums.
    let means: Vec<u16> = (0..=255 * (k * k) as u32).map(|s| rounded_mean(s, (k * k) as u32)).collect();
    let rows = rgb.par_chunks(source_row * k);
    out.par_chunks_mut(3 * w as usize).zip(rows).for_each(|(out, rows)| {
        reduce_block_row(rows, width as usize, k, &means, out);
    });
    Some(RgbImage::from_raw(w, h, out).expect("one reduced row per block of rows"))
}

/// The largest reduction whose float block means ([`ReducedPanel`]'s) round to the level
/// the exact mean rounds to, wherever that is not a half level. A sum of n ≤ k² levels
/// j/255 in f32 is off by at most n²·2⁻²³ (each of n sums rounds by at most n·2⁻²⁴, each
/// level by 2⁻²⁵), its mean by n·2⁻²³ + 2⁻²⁴: at k = 8, under 0.002 of a level, while an
/// exact mean that is not a half level lies at least 1/(2n) = 1/128 of a level from one.
const FLOAT_MEAN_EXACT_UP_TO: usize = 8;

/// [`rounded_mean`]'s mark of an exact half level.
const HALF_LEVEL: u16 = 1 << 8;

/// The level of the mean of n levels that sum to `s`, rounded; [`HALF_LEVEL`] at an exact
/// half level, where the float mean's rounding error decides.
fn rounded_mean(s: u32, n: u32) -> u16 {
    if (2 * s) % (2 * n) == n {
        HALF_LEVEL
    } else {
        ((2 * s + n) / (2 * n)) as u16
    }
}

/// One row of a reduced panel: each block of `k` columns of `rows` (RGB bytes, `width`
/// pixels a row) as its mean displayed colour, the level [`ReducedPanel`] gives: the
/// exact mean's, from `means` (of whole blocks' sums) or [`rounded_mean`], and the float
/// mean where that is a half level or `k` is too large for them to agree.
fn reduce_block_row(rows: &[u8], width: usize, k: usize, means: &[u16], out: &mut [u8]) {
    let source_row = 3 * width;
    let columns_of = |x: usize| x * k..(x * k + k).min(width);
    if k > FLOAT_MEAN_EXACT_UP_TO {
        for (x, o) in out.chunks_exact_mut(3).enumerate() {
            o.copy_from_slice(&float_mean(rows, source_row, columns_of(x)));
        }
        return;
    }
    // Each column's sums down the rows (a plain vector loop), then each block's across.
    let mut down = vec![0u16; source_row];
    for row in rows.chunks(source_row) {
        for (sum, &level) in down.iter_mut().zip(row) {
            *sum += u16::from(level);
        }
    }
    let block_rows = rows.len() / source_row;
    let float_mean_of = |x: usize| float_mean(rows, source_row, columns_of(x));
    // Whole blocks with the block's size a constant (its sums unrolled), the clipped
    // ones after them.
    let whole = if block_rows == k { width / k } else { 0 };
    let (whole_out, clipped_out) = out.split_at_mut(3 * whole);
    let whole_down = &down[..3 * k * whole];
    match k {
        2 => whole_blocks::<2>(whole_down, means, whole_out, float_mean_of),
        3 => whole_blocks::<3>(whole_down, means, whole_out, float_mean_of),
        4 => whole_blocks::<4>(whole_down, means, whole_out, float_mean_of),
        5 => whole_blocks::<5>(whole_down, means, whole_out, float_mean_of),
        6 => whole_blocks::<6>(whole_down, means, whole_out, float_mean_of),
        7 => whole_blocks::<7>(whole_down, means, whole_out, float_mean_of),
        8 => whole_blocks::<8>(whole_down, means, whole_out, float_mean_of),
        _ => unreachable!("reductions from 2 to {FLOAT_MEAN_EXACT_UP_TO} come here"),
    }
    let clipped = clipped_out.chunks_exact_mut(3).zip(down[3 * k * whole..].chunks(3 * k));
    for (x, (o, block)) in (whole..).zip(clipped) {
        let mut sum = [0u32; 3];
        for pixel in block.as_chunks::<3>().0 {
            for c in 0..3 {
                sum[c] += u32::from(pixel[c]);
            }
        }
        let n = block_rows * block.len() / 3;
        o.copy_from_slice(&block_levels(sum.map(|s| rounded_mean(s, n as u32)), || float_mean_of(x)));
    }
}

/// A block's levels from its exact mean's (`levels`, as [`rounded_mean`] gives them), or
/// its float mean where one is an exact half level.
#[inline(always)]
fn block_levels(levels: [u16; 3], float_mean: impl FnOnce() -> [u8; 3]) -> [u8; 3] {
    if (levels[0] | levels[1] | levels[2]) & HALF_LEVEL == 0 {
        levels.map(|l| l as u8)
    } else {
        float_mean()
    }
}

/// The levels of whole K × K blocks from their columns' sums down the rows (`down`, RGB),
/// by `means` of their sums, or `float_mean_of(x)` for block x where that is a half level.
#[inline(always)]
fn whole_blocks<const K: usize>(down: &[u16], means: &[u16], out: &mut [u8], float_mean_of: impl Fn(usize) -> [u8; 3]) {
    let means = &means[..=255 * K * K];
    for (x, (o, block)) in out.chunks_exact_mut(3).zip(down.chunks_exact(3 * K)).enumerate() {
        let mut sum = [0usize; 3];
        for j in 0..K {
            for c in 0..3 {
                sum[c] += usize::from(block[3 * j + c]);
            }
        }
        o.copy_from_slice(&block_levels(sum.map(|s| means[s]), || float_mean_of(x)));
    }
}

/// The mean displayed colour of columns `columns` of `rows` (RGB bytes, `source_row` a
/// row) as [`ReducedPanel`] computes it: f32 sums of k/255, rows in order, then divided.
fn float_mean(rows: &[u8], source_row: usize, columns: std::ops::Range<usize>) -> [u8; 3] {
    let mut sum = F32x4::splat(0.0);
    let mut count = 0u32;
    for row in rows.chunks(source_row) {
        for pixel in row[3 * columns.start..3 * columns.end].chunks_exact(3) {
            sum = sum.add(F32x4::new(levels_of(pixel)));
            count += 1;
        }
    }
    let mean = sum.to_array().map(|c| c / count as f32);
    [to_level(mean[0]), to_level(mean[1]), to_level(mean[2])]
}

/// The composite's reduced panel, fed band by band: each k × k block (clipped at the
/// edges) becomes its mean displayed colour, in 8-bit levels.
pub struct ReducedPanel {
    k: u32,
    width: u32,
    height: u32,
    out: Vec<u8>,
    /// The current output row's sums and pixel counts, one per block.
    sums: Vec<(F32x4, u32)>,
    /// Source rows added to the current output row.
    rows_in_block: u32,
}

impl ReducedPanel {
    /// The panel of a `width` × `height` frame.
    pub fn new(width: u32, height: u32) -> ReducedPanel {
        let k = composite_factor(height);
        let blocks = if k == 1 { 0 } else { width.div_ceil(k) as usize };
        ReducedPanel {
            k,
            width,
            height,
            out: Vec::with_capacity(3 * blocks * height.div_ceil(k) as usize),
            sums: vec![(F32x4::splat(0.0), 0); blocks],
            rows_in_block: 0,
        }
    }

    /// Adds the next band of the frame's rows.
    pub fn add_band(&mut self, band: &Frame) {
        if self.k == 1 {
            return;
        }
        let (zero, one) = (F32x4::splat(0.0), F32x4::splat(1.0));
        for source in band.color.chunks(self.width as usize) {
            for ((sum, count), block) in self.sums.iter_mut().zip(source.chunks(self.k as usize)) {
                for &pixel in block {
                    *sum = sum.add(F32x4::new(pixel).max(zero).min(one));
                }
                *count += block.len() as u32;
            }
            self.rows_in_block += 1;
            if self.rows_in_block == self.k {
                self.emit_row();
            }
        }
    }

    fn emit_row(&mut self) {
        for (sum, count) in &mut self.sums {
            let mean = sum.to_array().map(|c| c / *count as f32);
            self.out.extend_from_slice(&[to_level(mean[0]), to_level(mean[1]), to_level(mean[2])]);
            *sum = F32x4::splat(0.0);
            *count = 0;
        }
        self.rows_in_block = 0;
    }

    /// The shown frame, from its displayed colours (`rgb`, as [`Frame::to_rgb8`] gives).
    pub fn finish(mut self, rgb: Vec<u8>) -> Shown {
        let image = RgbImage::from_raw(self.width, self.height, rgb).expect("colours match the frame's size");
        if self.k == 1 {
            return Shown { image, reduced: None };
        }
        if self.rows_in_block > 0 {
            self.emit_row();
        }
        let (w, h) = (self.width.div_ceil(self.k), self.height.div_ceil(self.k));
        let reduced = RgbImage::from_raw(w, h, self.out).expect("one reduced row per block of rows");
        Shown { image, reduced: Some(reduced) }
    }
}

/// A diff and both frames as shown, built from the same bands: each frame's 8-bit colours
/// are computed once, for FLIP and for the pictures.
pub struct ShownDiff {
    diff: BandedDiff,
    /// The reference's panel, the test's.
    panels: [ReducedPanel; 2],
}

impl ShownDiff {
    /// A diff of two `width` × `height` frames (see [`BandedDiff::new`]).
    pub fn new(width: u32, height: u32, options: &DiffOptions, weights: Option<TermWeights>, terms: bool) -> Self {
        ShownDiff {
            diff: BandedDiff::new(width, height, options, weights, terms, true),
            panels: [ReducedPanel::new(width, height), ReducedPanel::new(width, height)],
        }
    }

    /// Adds the next band of rows of both frames.
    pub fn add_band(&mut self, reference: &Frame, test: &Frame) -> Result<(), DiffError> {
        self.diff.add_band(reference, test)?;
        self.panels[0].add_band(reference);
        self.panels[1].add_band(test);
        Ok(())
    }

    /// Both frames' coverage over the bands added so far.
    pub fn coverage(&self) -> Coverage {
        self.diff.coverage()
    }

    /// The diff, the reference as shown and the test as shown.
    pub fn finish(self) -> Result<(Diff, Shown, Shown), DiffError> {
        let (diff, colours) = self.diff.finish()?;
        let colours = colours.expect("a shown diff keeps the colours");
        let [reference, test] = self.panels;
        Ok((diff, reference.finish(colours.reference), test.finish(colours.test)))
    }
}

/// Diffs two whole frames and shows both: one band of a [`ShownDiff`].
pub fn diff_and_show(
    reference: &Frame,
    test: &Frame,
    options: &DiffOptions,
    weights: Option<TermWeights>,
) -> Result<(Diff, Shown, Shown), DiffError> {
    check_sizes(reference, test)?;
    let terms = reference.terms.is_some() && test.terms.is_some();
    let mut shown = ShownDiff::new(reference.width, reference.height, options, weights, terms);
    shown.add_band(reference, test)?;
    shown.finish()
}

/// Diffs two 8-bit images and shows both: the same diff and pictures as [`diff_and_show`]
/// on their frames, from their bytes (the frames, 32 bytes a pixel, never exist).
pub fn diff_and_show_pixels(
    reference: Pixels8,
    test: Pixels8,
    options: &DiffOptions,
) -> Result<(Diff, Shown, Shown), DiffError> {
    let (width, height) = (reference.width, reference.height);
    check_dimensions((width, height), (test.width, test.height))?;
    let colours = [reference.rgb(), test.rgb()];
    // The panels need only the colours: they are reduced while the kernel runs.
    let (d, panels) = rayon::join(
        || crate::diff::diff_pixels(&reference, &test, options),
        || rayon::join(|| reduced_panel(width, height, &colours[0]), || reduced_panel(width, height, &colours[1])),
    );
    let d = d?;
    // RGBA colours were copied without their alpha; RGB ones are the bytes themselves.
    let [reference_rgb, test_rgb] = colours.map(|c| match c {
        std::borrow::Cow::Owned(rgb) => Some(rgb),
        std::borrow::Cow::Borrowed(_) => None,
    });
    let shown = |rgb: Option<Vec<u8>>, pixels: Pixels8, reduced| Shown {
        image: RgbImage::from_raw(width, height, rgb.unwrap_or_else(|| pixels.into_rgb())).expect("one image's size"),
        reduced,
    };
    Ok((d, shown(reference_rgb, reference, panels.0), shown(test_rgb, test, panels.1)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diff::Compared;

    /// Pseudo-random 8-bit images of `channels` channels, alpha 0 on some rows when it has
    /// alpha, the test a few levels off the reference where `differs`.
    fn images(width: u32, height: u32, channels: [usize; 2], differs: impl Fn(u32, u32) -> bool) -> [Pixels8; 2] {
        let mut state = 0x2545_f491_u32;
        let mut next = move || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 24) as u8
        };
        let mut pixels = [Vec::new(), Vec::new()];
        for y in 0..height {
            for x in 0..width {
                let reference = [next(), next(), next()];
                let test = if differs(x, y) { reference.map(|c| c.saturating_add(next() % 40)) } else { reference };
                for (k, (out, rgb)) in pixels.iter_mut().zip([reference, test]).enumerate() {
                    out.extend_from_slice(&rgb);
                    if channels[k] == 4 {
                        // Uncovered bands of rows, different in the two images, rows uncovered
                        // in both, and a faint alpha.
                        let alpha = if (y / 37 + k as u32).is_multiple_of(5) || y % 37 == 19 {
                            0
                        } else if x.is_multiple_of(9) {
                            1
                        } else {
                            255
                        };
                        out.push(alpha);
                    }
                }
            }
        }
        let [reference, test] = pixels;
        [
            Pixels8 { width, height, channels: channels[0], data: reference },
            Pixels8 { width, height, channels: channels[1], data: test },
        ]
    }

    #[test]
    fn a_diff_of_8_bit_images_is_the_diff_of_their_frames() {
        // 389 × 1031: several of the kernel's chunks and a last partial one, an odd width,
        // and taller than the composite, so its panels are reduced (by 2) with partial blocks.
        // The second pattern leaves the top half the same in both images (the kernel's blocks
        // of equal pixels, which it skips).
        let patterns: [fn(u32, u32) -> bool; 2] =
            [|x, y| (x + 2 * y) % 7 < 3 || y > 1000, |x, y| y > 500 && (x * y) % 5 == 1];
        for (channels, differs) in [[3, 3], [4, 4], [3, 4], [4, 3]].into_iter().flat_map(|c| patterns.map(|p| (c, p))) {
            let [reference, test] = images(389, 1031, channels, differs);
            for compared in [Compared::Either, Compared::Both] {
                let options = DiffOptions { flip: channels == [4, 4], compared, ..DiffOptions::default() };
                let (whole, whole_reference, whole_test) =
                    diff_and_show(&reference.to_frame(), &test.to_frame(), &options, None).unwrap();
                let (d, shown_reference, shown_test) =
                    diff_and_show_pixels(reference.clone(), test.clone(), &options).unwrap();
                let what = format!("{channels:?}, {compared:?}");
                assert!(d.error == whole.error, "{what}: error map");
                assert_eq!((&d.max_channel, &d.euclidean), (&whole.max_channel, &whole.euclidean), "{what}");
                // Coverage counted from the bytes here, apart from both kernels.
                let covers = |image: &Pixels8| -> Vec<bool> {
                    image.data.chunks_exact(image.channels).map(|p| p.len() == 3 || p[3] > 0).collect()
                };
                let (r, t) = (covers(&reference), covers(&test));
                let count = |v: &[bool]| v.iter().filter(|&&c| c).count() as u64;
                let mismatched = r.iter().zip(&t).filter(|(a, b)| a != b).count() as u64;
                let expected = Coverage { reference: count(&r), test: count(&t), mismatched };
                assert_eq!((d.coverage, whole.coverage), (expected, expected), "{what}: coverage");
                assert!(mismatched > 0 || channels == [3, 3], "{what}: coverage differs somewhere");
                assert_eq!(d.flip.map(|f| (f.map, f.mean)), whole.flip.map(|f| (f.map, f.mean)), "{what}: FLIP");
                for (shown, frame) in [(&shown_reference, &whole_reference), (&shown_test, &whole_test)] {
                    assert!(shown.image == frame.image && shown.reduced.is_some(), "{what}: colours");
                    assert!(shown.reduced == frame.reduced, "{what}: the reduced panel");
                }
            }
        }
    }

    #[test]
    fn reduced_panels_of_bytes_are_those_of_their_frames_at_every_reduction() {
        // Every reduction from 2 to 8 (the largest rounded exactly; each its own code) and 9
        // (all in floats), with partial blocks at the right and bottom edges, and by 8
        // without partial rows. Random levels make exact half-level means, where the float
        // rounding decides, common enough: one channel in 64 of the 8 × 8 blocks, one in 4
        // of the 2 × 2 ones, and the partial blocks of an even count.
        let clipped = (2..=9).map(|k| (1024 * (k - 1) + 1..).find(|h| h % k != 0).expect("a height"));
        for height in clipped.chain([8192]) {
            assert_eq!(height % composite_factor(height) == 0, height == 8192, "partial rows at {height}");
            let [pixels, _] = images(37, height, [3, 3], |_, _| false);
            let from_frame = Shown::of(&pixels.to_frame());
            let from_bytes = Shown::of_rgb8(37, height, pixels.data);
            let reduced = from_bytes.reduced.as_ref().expect("taller than the composite");
            assert_eq!(reduced.height(), height.div_ceil(composite_factor(height)));
            assert!(Some(reduced) == from_frame.reduced.as_ref(), "{height} rows");
        }
    }

    #[test]
    fn images_of_different_sizes_are_refused() {
        // Of the same pixel count, and not: both are refused, neither panics.
        for (size, channels) in [((10, 20), 4), ((3000, 1100), 3)] {
            let [reference, _] = images(20, 10, [3, 3], |_, _| false);
            let [test, _] = images(size.0, size.1, [channels, channels], |_, _| false);
            let refused = diff_and_show_pixels(reference, test, &DiffOptions::default()).err();
            assert_eq!(refused, Some(DiffError::SizeMismatch { reference: (20, 10), test: size }));
        }
    }
}
