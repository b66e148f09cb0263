//! Per-pixel colour error between a reference and a test frame, on displayed values.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::frame::{covered, levels_of, Frame, Pixels8};

use super::simd::F32x4;
use super::stats::{finish, Accumulator, Statistics, BLOCK, CHUNK};
use super::{Coverage, DiffError};

/// Which pixels a diff compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Compared {
    /// Those covered in either frame, so coverage differences count as error: two renders
    /// of one mesh (whose coverage is identical), or two images.
    #[default]
    Either,
    /// Those covered in both: renders of different meshes of one surface, whose
    /// silhouettes differ by geometry, not shading (measured apart as coverage mismatch).
    Both,
}

/// Per-pixel errors of a test frame against a reference, on displayed values (each channel
/// clamped to 0..1 and NaN shown as 0, as an 8-bit framebuffer shows them; differences
/// below 1e-15 count as 0). Uncompared pixels hold 0 and are excluded by `mask`.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorMap {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Whether a pixel is compared: covered in either frame, or in both ([`Compared`]).
    pub mask: Vec<bool>,
    /// max over R, G, B of |test − reference|, in 0..1.
    pub max_channel: Vec<f32>,
    /// Euclidean RGB distance ‖test − reference‖, in 0..√3.
    pub euclidean: Vec<f32>,
}

/// Differences this small are flushed to 0 before squaring: their squares would be
/// subnormal, which x86 computes two orders of magnitude slower, for no visible effect.
const NEGLIGIBLE: f32 = 1e-15;

/// The errors of four pixels, channel by channel across the pixels: which are compared
/// (bit k for pixel k), which each frame covers (reference, test), the max-channel errors
/// and the Euclidean ones. A displayed channel is max(0, ·) then min(·, 1), which also
/// shows NaN as 0.
#[inline(always)]
fn quad_errors<const BOTH: bool>(reference: &[[f32; 4]; 4], test: &[[f32; 4]; 4]) -> (u32, [u32; 2], F32x4, F32x4) {
    let (zero, one) = (F32x4::splat(0.0), F32x4::splat(1.0));
    let (r, t) = (F32x4::transpose(reference), F32x4::transpose(test));
    let half = F32x4::splat(0.5);
    let (r_covers, t_covers) = (r[3].gt(half), t[3].gt(half));
    let on = if BOTH { r_covers.and(t_covers) } else { r_covers.or(t_covers) };
    let (mut largest, mut squares) = (zero, zero);
    for c in 0..3 {
        let d = t[c].max(zero).min(one).sub(r[c].max(zero).min(one)).abs();
        let d = d.select(d.ge(F32x4::splat(NEGLIGIBLE)).and(on));
        largest = largest.max(d);
        squares = squares.add(d.mul(d));
    }
    (on.bits(), [r_covers.bits(), t_covers.bits()], largest, squares.sqrt())
}

/// Adds four pixels' coverage bits (reference, test) to `coverage`.
#[inline(always)]
fn count_coverage(coverage: &mut Coverage, [r, t]: [u32; 2]) {
    coverage.reference += u64::from(r.count_ones());
    coverage.test += u64::from(t.count_ones());
    coverage.mismatched += u64::from((r ^ t).count_ones());
}

/// The mask entries of each 4-bit compared set.
const MASKS: [[bool; 4]; 16] = {
    let mut table = [[false; 4]; 16];
    let mut bits = 0;
    while bits < 16 {
        let mut k = 0;
        while k < 4 {
            table[bits][k] = bits >> k & 1 != 0;
            k += 1;
        }
        bits += 1;
    }
    table
};

/// Checks that two frames can be compared pixel for pixel.
pub(crate) fn check_sizes(reference: &Frame, test: &Frame) -> Result<(), DiffError> {
    check_dimensions((reference.width, reference.height), (test.width, test.height))
}

/// Checks that two images of these widths and heights can be compared pixel for pixel.
pub(crate) fn check_dimensions(reference: (u32, u32), test: (u32, u32)) -> Result<(), DiffError> {
    if reference == test {
        Ok(())
    } else {
        Err(DiffError::SizeMismatch { reference, test })
    }
}

impl ErrorMap {
    /// Compares `test` with `reference`. A pixel is compared where either frame covers it,
    /// so coverage differences count as error instead of hiding.
    pub fn new(reference: &Frame, test: &Frame) -> Result<ErrorMap, DiffError> {
        Ok(Self::with_statistics(reference, test)?.0)
    }

    /// The error map and the statistics of its max-channel and Euclidean errors, in one
    /// pass over the frames.
    pub fn with_statistics(reference: &Frame, test: &Frame) -> Result<(ErrorMap, Statistics, Statistics), DiffError> {
        Self::with_statistics_over(reference, test, Compared::Either)
    }

    /// [`ErrorMap::with_statistics`] over the chosen pixels.
    pub fn with_statistics_over(
        reference: &Frame,
        test: &Frame,
        compared: Compared,
    ) -> Result<(ErrorMap, Statistics, Statistics), DiffError> {
        check_sizes(reference, test)?;
        let n = reference.color.len();
        let mut map =
            ErrorMap { width: 0, height: 0, mask: vec![false; n], max_channel: vec![0.0; n], euclidean: vec![0.0; n] };
        let (max_channel, euclidean) = map.recompute_over(reference, test, compared)?;
        Ok((map, max_channel, euclidean))
    }

    /// Recomputes this map for another frame pair, reusing its buffers (a sweep of
    /// same-size diffs then allocates once), and returns the statistics of both errors.
    pub fn recompute(&mut self, reference: &Frame, test: &Frame) -> Result<(Statistics, Statistics), DiffError> {
        self.recompute_over(reference, test, Compared::Either)
    }

    /// [`ErrorMap::recompute`] over the chosen pixels.
    pub fn recompute_over(
        &mut self,
        reference: &Frame,
        test: &Frame,
        compared: Compared,
    ) -> Result<(Statistics, Statistics), DiffError> {
        check_sizes(reference, test)?;
        let n = reference.color.len();
        self.width = reference.width;
        self.height = reference.height;
        if [self.mask.len(), self.max_channel.len(), self.euclidean.len()] != [n; 3] {
            *self = ErrorMap {
                width: self.width,
                height: self.height,
                mask: vec![false; n],
                max_channel: vec![0.0; n],
                euclidean: vec![0.0; n],
            };
        }
        let inputs = reference.color.par_chunks(CHUNK).zip(test.color.par_chunks(CHUNK));
        let outputs = self
            .mask
            .par_chunks_mut(CHUNK)
            .zip(self.max_channel.par_chunks_mut(CHUNK))
            .zip(self.euclidean.par_chunks_mut(CHUNK));
        let partials: Vec<(Accumulator, Accumulator)> = inputs
            .zip(outputs)
            .map(|((reference, test), ((mask, max_channel), euclidean))| {
                chunk_errors(reference, test, (mask, max_channel, euclidean), compared, &mut Coverage::default())
            })
            .collect();
        let (max_parts, euclidean_parts): (Vec<Accumulator>, Vec<Accumulator>) = partials.into_iter().unzip();
        let max_channel = finish(&max_parts, &self.max_channel, &self.mask, self.width);
        let euclidean = finish(&euclidean_parts, &self.euclidean, &self.mask, self.width);
        Ok((max_channel, euclidean))
    }
}

/// The accumulators of both errors (max-channel, Euclidean) over one chunk of a map.
pub(crate) type ChunkStatistics = (Accumulator, Accumulator);

impl ErrorMap {
    /// Writes the errors of a band of rows of both frames (pixels `start`.. of this map),
    /// with the statistics of each of the map's chunks ([`CHUNK`] pixels from its start)
    /// that lies wholly in the band, as the pass over it computes them: (chunk, both
    /// errors' accumulators). A chunk the band cuts is left to be computed from the map.
    /// Also the band's coverage.
    pub(crate) fn fill_band(
        &mut self,
        start: usize,
        reference: &Frame,
        test: &Frame,
        compared: Compared,
    ) -> (Vec<(usize, ChunkStatistics)>, Coverage) {
        let (end, n) = (start + reference.color.len(), self.mask.len());
        let outputs = self
            .mask
            .par_chunks_mut(CHUNK)
            .zip(self.max_channel.par_chunks_mut(CHUNK))
            .zip(self.euclidean.par_chunks_mut(CHUNK));
        let parts = outputs
            .enumerate()
            .filter_map(|(c, ((mask, max_channel), euclidean))| {
                let (first, last) = (c * CHUNK, (c * CHUNK + CHUNK).min(n));
                let (a, b) = (first.max(start), last.min(end));
                if a >= b {
                    return None;
                }
                let (reference, test) = (&reference.color[a - start..b - start], &test.color[a - start..b - start]);
                let (mask, max_channel, euclidean) = (
                    &mut mask[a - first..b - first],
                    &mut max_channel[a - first..b - first],
                    &mut euclidean[a - first..b - first],
                );
                let mut coverage = Coverage::default();
                let statistics = chunk_errors(reference, test, (mask, max_channel, euclidean), compared, &mut coverage);
                // A chunk the band cuts has blocks that do not start where the chunk's do.
                Some((((a, b) == (first, last)).then_some((c, statistics)), coverage))
            })
            .collect::<Vec<_>>();
        let mut coverage = Coverage::default();
        let whole = parts.into_iter().filter_map(|(chunk, part)| {
            coverage.add(part);
            chunk
        });
        (whole.collect(), coverage)
    }
}

/// The errors of one chunk of both frames' pixels, the accumulators of both errors over
/// it, and its coverage counted into `coverage`.
fn chunk_errors(
    reference: &[[f32; 4]],
    test: &[[f32; 4]],
    (mask, max_channel, euclidean): (&mut [bool], &mut [f32], &mut [f32]),
    compared: Compared,
    coverage: &mut Coverage,
) -> ChunkStatistics {
    let (mut max_stats, mut euclidean_stats) = (Accumulator::new(), Accumulator::new());
    let blocks = reference.chunks(BLOCK).zip(test.chunks(BLOCK));
    let outputs = mask.chunks_mut(BLOCK).zip(max_channel.chunks_mut(BLOCK)).zip(euclidean.chunks_mut(BLOCK));
    for ((reference, test), ((mask, max_channel), euclidean)) in blocks.zip(outputs) {
        let out = (&mut *mask, &mut *max_channel, &mut *euclidean);
        let count = match compared {
            Compared::Either => errors_of_block::<false>(reference, test, out, coverage),
            Compared::Both => errors_of_block::<true>(reference, test, out, coverage),
        };
        max_stats.add_block(max_channel, count);
        euclidean_stats.add_block(euclidean, count);
    }
    (max_stats, euclidean_stats)
}

/// Writes the errors of one block of pixels, counts its coverage into `coverage` and
/// returns how many are compared.
fn errors_of_block<const BOTH: bool>(
    reference: &[[f32; 4]],
    test: &[[f32; 4]],
    (mask, max_channel, euclidean): (&mut [bool], &mut [f32], &mut [f32]),
    coverage: &mut Coverage,
) -> u32 {
    let mut compared = 0;
    let (reference_quads, reference_rest) = reference.as_chunks::<4>();
    let (test_quads, test_rest) = test.as_chunks::<4>();
    let (mask_quads, mask_rest) = mask.as_chunks_mut::<4>();
    let (max_quads, max_rest) = max_channel.as_chunks_mut::<4>();
    let (euclidean_quads, euclidean_rest) = euclidean.as_chunks_mut::<4>();
    let inputs = reference_quads.iter().zip(test_quads);
    let outputs = mask_quads.iter_mut().zip(max_quads.iter_mut()).zip(euclidean_quads.iter_mut());
    for ((reference, test), ((mask, max_channel), euclidean)) in inputs.zip(outputs) {
        let (on, covers, largest, distance) = quad_errors::<BOTH>(reference, test);
        count_coverage(coverage, covers);
        *mask = MASKS[on as usize];
        *max_channel = largest.to_array();
        *euclidean = distance.to_array();
        compared += on.count_ones();
    }
    if !reference_rest.is_empty() {
        // The frame's last pixels, padded with uncovered ones.
        let len = reference_rest.len();
        let (mut reference, mut test) = ([[0f32; 4]; 4], [[0f32; 4]; 4]);
        reference[..len].copy_from_slice(reference_rest);
        test[..len].copy_from_slice(test_rest);
        let (on, covers, largest, distance) = quad_errors::<BOTH>(&reference, &test);
        count_coverage(coverage, covers); // padding is never covered
        mask_rest.copy_from_slice(&MASKS[on as usize][..len]);
        max_rest.copy_from_slice(&largest.to_array()[..len]);
        euclidean_rest.copy_from_slice(&distance.to_array()[..len]);
        compared += on.count_ones(); // padding is never compared
    }
    compared
}

impl ErrorMap {
    /// The error map of two 8-bit images, the statistics of both errors and the images'
    /// coverage, in one pass over their bytes: the same values as [`ErrorMap::recompute_over`]
    /// on their frames (each channel k/255, covered where alpha > 0), without the frames.
    pub fn of_pixels(
        reference: &Pixels8,
        test: &Pixels8,
        compared: Compared,
    ) -> Result<(ErrorMap, Statistics, Statistics, Coverage), DiffError> {
        let (width, height) = (reference.width, reference.height);
        check_dimensions((width, height), (test.width, test.height))?;
        let n = width as usize * height as usize;
        let mut map =
            ErrorMap { width, height, mask: vec![false; n], max_channel: vec![0.0; n], euclidean: vec![0.0; n] };
        let (rc, tc) = (reference.channels, test.channels);
        let errors: PixelErrors = match (compared, rc, tc) {
            (Compared::Either, 3, 3) => errors_of_pixels::<false, 3, 3>,
            (Compared::Either, 3, _) => errors_of_pixels::<false, 3, 4>,
            (Compared::Either, _, 3) => errors_of_pixels::<false, 4, 3>,
            (Compared::Either, _, _) => errors_of_pixels::<false, 4, 4>,
            (Compared::Both, 3, 3) => errors_of_pixels::<true, 3, 3>,
            (Compared::Both, 3, _) => errors_of_pixels::<true, 3, 4>,
            (Compared::Both, _, 3) => errors_of_pixels::<true, 4, 3>,
            (Compared::Both, _, _) => errors_of_pixels::<true, 4, 4>,
        };
        let inputs = reference.data.par_chunks(CHUNK * rc).zip(test.data.par_chunks(CHUNK * tc));
        let outputs = map
            .mask
            .par_chunks_mut(CHUNK)
            .zip(map.max_channel.par_chunks_mut(CHUNK))
            .zip(map.euclidean.par_chunks_mut(CHUNK));
        let partials: Vec<(Accumulator, Accumulator, Coverage)> = inputs
            .zip(outputs)
            .map(|((reference, test), ((mask, max_channel), euclidean))| {
                let (mut max_stats, mut euclidean_stats) = (Accumulator::new(), Accumulator::new());
                let mut coverage = Coverage::default();
                let blocks = reference.chunks(BLOCK * rc).zip(test.chunks(BLOCK * tc));
                let outputs =
                    mask.chunks_mut(BLOCK).zip(max_channel.chunks_mut(BLOCK)).zip(euclidean.chunks_mut(BLOCK));
                for ((r, t), ((mask, max_channel), euclidean)) in blocks.zip(outputs) {
                    // Most of a render's pixels are the same in both images: their errors
                    // are the map's zeros already. A block of them adds only a count.
                    if rc == tc && r == t {
                        let count = same_pixels(r, rc, mask, &mut coverage);
                        max_stats.add_zeros(mask.len(), count);
                        euclidean_stats.add_zeros(mask.len(), count);
                        continue;
                    }
                    let mut count = 0;
                    let runs = r.chunks(SAME_RUN * rc).zip(t.chunks(SAME_RUN * tc));
                    let outputs = mask
                        .chunks_mut(SAME_RUN)
                        .zip(max_channel.chunks_mut(SAME_RUN))
                        .zip(euclidean.chunks_mut(SAME_RUN));
                    for ((r, t), ((mask, max_channel), euclidean)) in runs.zip(outputs) {
                        count += if rc == tc && r == t {
                            same_pixels(r, rc, mask, &mut coverage)
                        } else {
                            errors(r, t, (mask, max_channel, euclidean), &mut coverage)
                        };
                    }
                    max_stats.add_block(max_channel, count);
                    euclidean_stats.add_block(euclidean, count);
                }
                (max_stats, euclidean_stats, coverage)
            })
            .collect();
        let mut coverage = Coverage::default();
        let (mut max_parts, mut euclidean_parts) = (Vec::new(), Vec::new());
        for (max_stats, euclidean_stats, part) in partials {
            max_parts.push(max_stats);
            euclidean_parts.push(euclidean_stats);
            coverage.add(part);
        }
        let max_channel = finish(&max_parts, &map.max_channel, &map.mask, width);
        let euclidean = finish(&euclidean_parts, &map.euclidean, &map.mask, width);
        Ok((map, max_channel, euclidean, coverage))
    }
}

/// Pixels per run of a block that differs, checked for being the same in both images (a
/// multiple of 4: each run is computed in whole quads).
const SAME_RUN: usize = 64;

/// [`errors_of_pixels`] for one pairing of channels and one [`Compared`] rule.
type PixelErrors = fn(&[u8], &[u8], (&mut [bool], &mut [f32], &mut [f32]), &mut Coverage) -> u32;

/// Marks which of a block of pixels, the same in both images, are compared (those
/// covered: every one without alpha), counts their coverage into `coverage` and returns
/// how many are compared. Their errors are 0.
fn same_pixels(bytes: &[u8], channels: usize, mask: &mut [bool], coverage: &mut Coverage) -> u32 {
    for (on, pixel) in mask.iter_mut().zip(bytes.chunks_exact(channels)) {
        *on = covered(pixel);
    }
    let covered = mask.iter().filter(|&&on| on).count() as u64;
    coverage.reference += covered;
    coverage.test += covered;
    covered as u32
}

/// Four pixels of an 8-bit image of `C` channels from pixel `first` on, as a frame holds
/// them (k/255, coverage 0 or 1), padded with uncovered ones past its end.
#[inline(always)]
fn quad_of<const C: usize>(bytes: &[u8], first: usize) -> [[f32; 4]; 4] {
    std::array::from_fn(|k| bytes.get((first + k) * C..(first + k + 1) * C).map_or([0.0; 4], levels_of))
}

/// [`errors_of_block`] on a block of both images' pixels, of `RC` and `TC` channels,
/// counting their coverage into `coverage`.
fn errors_of_pixels<const BOTH: bool, const RC: usize, const TC: usize>(
    reference: &[u8],
    test: &[u8],
    (mask, max_channel, euclidean): (&mut [bool], &mut [f32], &mut [f32]),
    coverage: &mut Coverage,
) -> u32 {
    let mut compared = 0;
    let outputs = mask.chunks_mut(4).zip(max_channel.chunks_mut(4)).zip(euclidean.chunks_mut(4));
    for (k, ((mask, max_channel), euclidean)) in outputs.enumerate() {
        let (on, covers, largest, distance) =
            quad_errors::<BOTH>(&quad_of::<RC>(reference, 4 * k), &quad_of::<TC>(test, 4 * k));
        count_coverage(coverage, covers);
        let len = mask.len();
        mask.copy_from_slice(&MASKS[on as usize][..len]);
        max_channel.copy_from_slice(&largest.to_array()[..len]);
        euclidean.copy_from_slice(&distance.to_array()[..len]);
        compared += on.count_ones(); // padding is never compared
    }
    compared
}
