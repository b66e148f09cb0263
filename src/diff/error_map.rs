//! Per-pixel colour error between a reference and a test frame, on displayed values.

use rayon::prelude::*;

use crate::frame::Frame;

use super::stats::{finish, Accumulator, Statistics, CHUNK};
use super::DiffError;

/// Per-pixel errors of a test frame against a reference, on displayed values (each channel
/// clamped to 0..1 and NaN shown as 0, as an 8-bit framebuffer shows them; differences
/// below 1e-15 count as 0). Uncompared pixels hold 0 and are excluded by `mask`.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorMap {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Whether a pixel is compared: covered in either frame.
    pub mask: Vec<bool>,
    /// max over R, G, B of |test − reference|, in 0..1.
    pub max_channel: Vec<f32>,
    /// Euclidean RGB distance ‖test − reference‖, in 0..√3.
    pub euclidean: Vec<f32>,
}

/// Differences this small are flushed to 0 before squaring: their squares would be
/// subnormal, which x86 computes two orders of magnitude slower, for no visible effect.
const NEGLIGIBLE: f32 = 1e-15;

/// A displayed channel: clamped to 0..1, NaN as 0 (what conversion to an 8-bit UNORM
/// framebuffer gives). Compare-and-select compiles to plain min/max instructions, where
/// f32::clamp's NaN rules make this loop several times slower.
#[inline(always)]
fn displayed(value: f32) -> f32 {
    let low = if value > 0.0 { value } else { 0.0 };
    if low < 1.0 {
        low
    } else {
        1.0
    }
}

#[inline(always)]
fn larger(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

/// Checks that two frames can be compared pixel for pixel.
pub(crate) fn check_sizes(reference: &Frame, test: &Frame) -> Result<(), DiffError> {
    if (reference.width, reference.height) != (test.width, test.height) {
        return Err(DiffError::SizeMismatch {
            reference: (reference.width, reference.height),
            test: (test.width, test.height),
        });
    }
    Ok(())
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
        let mut map =
            ErrorMap { width: 0, height: 0, mask: Vec::new(), max_channel: Vec::new(), euclidean: Vec::new() };
        let (max_channel, euclidean) = map.recompute(reference, test)?;
        Ok((map, max_channel, euclidean))
    }

    /// Recomputes this map for another frame pair, reusing its buffers (a sweep of
    /// same-size diffs then allocates once), and returns the statistics of both errors.
    pub fn recompute(&mut self, reference: &Frame, test: &Frame) -> Result<(Statistics, Statistics), DiffError> {
        check_sizes(reference, test)?;
        let n = reference.color.len();
        self.width = reference.width;
        self.height = reference.height;
        for buffer in [&mut self.max_channel, &mut self.euclidean] {
            buffer.resize(n, 0.0);
        }
        self.mask.resize(n, false);
        let map = self;
        let inputs = reference.color.par_chunks(CHUNK).zip(test.color.par_chunks(CHUNK));
        let outputs = map
            .mask
            .par_chunks_mut(CHUNK)
            .zip(map.max_channel.par_chunks_mut(CHUNK))
            .zip(map.euclidean.par_chunks_mut(CHUNK));
        let partials: Vec<(Accumulator, Accumulator)> = inputs
            .zip(outputs)
            .map(|((reference, test), ((mask, max_channel), euclidean))| {
                let (mut max_stats, mut euclidean_stats) = (Accumulator::new(), Accumulator::new());
                let pixels = reference.iter().zip(test);
                let outputs = mask.iter_mut().zip(max_channel.iter_mut()).zip(euclidean.iter_mut());
                // Zipped iterators and a scalar channel loop: indexing and per-pixel arrays
                // here measured three times slower.
                for ((r, t), ((mask, max_channel), euclidean)) in pixels.zip(outputs) {
                    let on = (r[3] > 0.5) | (t[3] > 0.5);
                    let (mut largest, mut squares) = (0f32, 0f32);
                    for c in 0..3 {
                        let d = (displayed(t[c]) - displayed(r[c])).abs();
                        let d = if (d >= NEGLIGIBLE) & on { d } else { 0.0 };
                        largest = larger(largest, d);
                        squares += d * d;
                    }
                    let distance = squares.sqrt();
                    *mask = on;
                    *max_channel = largest;
                    *euclidean = distance;
                    if on {
                        max_stats.add(largest);
                        euclidean_stats.add(distance);
                    }
                }
                (max_stats, euclidean_stats)
            })
            .collect();
        let (max_parts, euclidean_parts): (Vec<Accumulator>, Vec<Accumulator>) = partials.into_iter().unzip();
        let max_channel = finish(&max_parts, &map.max_channel, &map.mask, map.width);
        let euclidean = finish(&euclidean_parts, &map.euclidean, &map.mask, map.width);
        Ok((max_channel, euclidean))
    }
}
