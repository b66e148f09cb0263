//! Statistics of an error over the compared pixels: moments, exact percentiles, the
//! share above fixed 8-bit thresholds, in 0..1 units and in 8-bit levels.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::simd::{Counts, F32x4};

/// Summary of one per-pixel error over the compared pixels. Every value is in the error's
/// own units (0..1 of full scale for colours and factors); with no compared pixels every
/// value is 0 and `max_at` and `psnr_db` are null.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Statistics {
    /// Number of compared pixels.
    pub count: u64,
    /// Mean error.
    pub mean: f64,
    /// Root mean square error.
    pub rmse: f64,
    /// Largest error.
    pub max: f64,
    /// Pixel [x, y] of the first (row-major) largest error; null when nothing is compared.
    pub max_at: Option<[u32; 2]>,
    /// 20·log10(1 / rmse) in dB (peak 1); null when rmse is 0 (identical images).
    pub psnr_db: Option<f64>,
    /// Median: the nearest-rank 50th percentile.
    pub p50: f64,
    /// Nearest-rank 90th percentile.
    pub p90: f64,
    /// Nearest-rank 99th percentile.
    pub p99: f64,
    /// Nearest-rank 99.9th percentile.
    pub p999: f64,
    /// Fractions of compared pixels whose error exceeds 1, 2, 8 and 32 levels of 255.
    pub fraction_above: FractionAbove,
    /// mean, rmse, max and the percentiles again, in 8-bit levels (× 255).
    pub levels: InLevels,
}

/// Fractions of compared pixels whose error exceeds k/255 (strictly, with 1e-6 of slack so
/// that f32 rounding of an exact k-level difference does not count as above it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FractionAbove {
    /// Error > 1/255.
    pub level_1: f64,
    /// Error > 2/255.
    pub level_2: f64,
    /// Error > 8/255.
    pub level_8: f64,
    /// Error > 32/255.
    pub level_32: f64,
}

/// Statistics in 8-bit levels: the 0..1 values times 255.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InLevels {
    /// Mean × 255.
    pub mean: f64,
    /// RMSE × 255.
    pub rmse: f64,
    /// Max × 255.
    pub max: f64,
    /// p50 × 255.
    pub p50: f64,
    /// p90 × 255.
    pub p90: f64,
    /// p99 × 255.
    pub p99: f64,
    /// p99.9 × 255.
    pub p999: f64,
}

/// The thresholds of [`FractionAbove`], in levels.
pub const LEVEL_THRESHOLDS: [u32; 4] = [1, 2, 8, 32];
/// The percentiles reported, as fractions.
pub const PERCENTILES: [f64; 4] = [0.50, 0.90, 0.99, 0.999];
const THRESHOLD_SLACK: f32 = 1e-6;
/// Values per work item; fixed, so sums are combined in the same order on any machine.
pub(crate) const CHUNK: usize = 1 << 16;
/// Values per block: the unit the accumulators take, small enough to stay in L1.
pub(crate) const BLOCK: usize = 256;
/// Values per recorded value range (a multiple of 4, dividing [`BLOCK`]).
const SPAN: usize = 64;

/// Histogram buckets, in order of value: 0 holds exact zeros, 1 the values below 2^-50,
/// then one per eighth of an octave (an f32's top 12 bits) up to 2, and the last every
/// value ≥ 2 (colour errors are at most √3).
const BUCKET_SHIFT: i32 = 20;
const OFFSET: i32 = 2 - (0x2680_0000 >> BUCKET_SHIFT); // 2^-50 → bucket 2
const TOP: i32 = (0x4000_0000 >> BUCKET_SHIFT) + OFFSET; // 2.0 and above
const BUCKETS: usize = TOP as usize + 1;
/// Interleaved copies of the histogram, so that runs of one bucket (smooth images) do not
/// all wait on one counter.
const COPIES: usize = 4;

fn bucket(value: f32) -> usize {
    F32x4::splat(value).buckets::<BUCKET_SHIFT>(OFFSET, TOP)[0] as usize
}

fn thresholds() -> [F32x4; 4] {
    LEVEL_THRESHOLDS.map(|k| F32x4::splat(k as f32 / 255.0 + THRESHOLD_SLACK))
}

/// Running statistics of one chunk of compared values; chunks merge in order.
pub(crate) struct Accumulator {
    count: u64,
    /// Sums by lane (value index mod 4), so that the SIMD and plain builds add alike.
    sum: [f64; 4],
    sum_sq: [f64; 4],
    /// Largest value added, 0 when none.
    max: f32,
    above: [u64; 4],
    /// `COPIES` histograms, one after another.
    histogram: Vec<u32>,
    /// Smallest and largest value of each [`SPAN`] values added (uncompared zeros
    /// included), so that the percentile gather can skip the spans that hold none of the
    /// buckets it wants.
    ranges: Vec<[f32; 2]>,
}

impl Accumulator {
    pub(crate) fn new() -> Self {
        Accumulator {
            count: 0,
            sum: [0.0; 4],
            sum_sq: [0.0; 4],
            max: 0.0,
            above: [0; 4],
            histogram: vec![0; COPIES * BUCKETS],
            ranges: Vec::with_capacity(CHUNK / SPAN),
        }
    }

    /// Adds a block of `len` (at most [`BLOCK`]) zeros of which `compared` are compared:
    /// what [`Accumulator::add_block`] does with them, without reading them.
    pub(crate) fn add_zeros(&mut self, len: usize, compared: u32) {
        debug_assert!(len <= BLOCK);
        self.count += u64::from(compared);
        self.ranges.extend(std::iter::repeat_n([0.0; 2], len.div_ceil(SPAN)));
    }

    /// Adds a block of at most [`BLOCK`] values (≥ 0, not NaN) of which `compared` are
    /// compared; the uncompared ones must be 0.
    pub(crate) fn add_block(&mut self, values: &[f32], compared: u32) {
        debug_assert!(values.len() <= BLOCK);
        self.count += u64::from(compared);
        if compared == 0 {
            // All zeros: nothing to add.
            return self.add_zeros(values.len(), 0);
        }
        let thresholds = thresholds();
        let (mut sum, mut sum_sq) = ([[0f64; 2]; 2], [[0f64; 2]; 2]);
        let mut above = [Counts::zero(); 4];
        let histogram = &mut self.histogram[..];
        let mut add = |v: F32x4| {
            for (half, wide) in v.widen().into_iter().enumerate() {
                for k in 0..2 {
                    sum[half][k] += wide[k];
                    sum_sq[half][k] += wide[k] * wide[k];
                }
            }
            for (count, threshold) in above.iter_mut().zip(thresholds) {
                *count = count.count(v.gt(threshold));
            }
            for (copy, b) in v.buckets::<BUCKET_SHIFT>(OFFSET, TOP).into_iter().enumerate() {
                histogram[copy * BUCKETS + b as usize] += 1;
            }
        };
        for span in values.chunks(SPAN) {
            if span.iter().fold(0, |bits, v| bits | v.to_bits()) == 0 {
                // All +0 (most of a render pair's errors): they would add nothing.
                self.ranges.push([0.0; 2]);
                continue;
            }
            let (mut min, mut max) = (F32x4::splat(f32::INFINITY), F32x4::splat(0.0));
            let mut add_quad = |quad: [f32; 4]| {
                let v = F32x4::new(quad);
                (min, max) = (min.min(v), max.max(v));
                add(v);
            };
            let (quads, rest) = span.as_chunks::<4>();
            quads.iter().for_each(|&quad| add_quad(quad));
            if !rest.is_empty() {
                let mut last = [0f32; 4];
                last[..rest.len()].copy_from_slice(rest);
                add_quad(last);
            }
            let (min, max) = (min.to_array(), max.to_array());
            let span_max = max.into_iter().fold(0.0, larger);
            self.ranges.push([min.into_iter().fold(f32::INFINITY, |a, b| if b < a { b } else { a }), span_max]);
            self.max = larger(self.max, span_max);
        }
        for k in 0..4 {
            self.sum[k] += sum[k / 2][k % 2];
            self.sum_sq[k] += sum_sq[k / 2][k % 2];
            self.above[k] += above[k].to_array().iter().map(|&n| u64::from(n)).sum::<u64>();
        }
    }
}

/// The larger of two values that are never NaN: a compare and select, which vectorizes
/// where f32::max, which must handle NaN, costs more.
#[inline(always)]
pub(crate) fn larger(a: f32, b: f32) -> f32 {
    if b > a {
        b
    } else {
        a
    }
}

/// Merges chunk accumulators in order and finishes the statistics of `values` (the
/// compared ones are where `mask` is set), which the accumulators were built from.
pub(crate) fn finish(chunks: &[Accumulator], values: &[f32], mask: &[bool], width: u32) -> Statistics {
    let mut total = Moments { count: 0, sum: 0.0, sum_sq: 0.0, max: 0.0, max_index: usize::MAX, above: [0; 4] };
    let mut histogram = vec![0u64; BUCKETS];
    let mut max_chunk = None;
    for (k, p) in chunks.iter().enumerate() {
        total.count += p.count;
        total.sum += p.sum.iter().sum::<f64>();
        total.sum_sq += p.sum_sq.iter().sum::<f64>();
        if p.count > 0 && (max_chunk.is_none() || p.max > total.max) {
            total.max = p.max;
            max_chunk = Some(k);
        }
        for k in 0..4 {
            total.above[k] += p.above[k];
        }
        for copy in p.histogram.chunks_exact(BUCKETS) {
            for (h, &n) in histogram.iter_mut().zip(copy) {
                *h += u64::from(n);
            }
        }
    }
    // Bucket 0 is not kept (uncompared zeros went in, `add_zeros` adds none): the compared
    // zeros are what the other buckets leave.
    histogram[0] = total.count - histogram[1..].iter().sum::<u64>();
    // The first compared pixel holding the maximum, in the first chunk that has it.
    if let Some(k) = max_chunk {
        let start = k * CHUNK;
        let end = (start + CHUNK).min(values.len());
        total.max_index = (start..end).find(|&i| mask[i] && values[i] == total.max).expect("the chunk holds its max");
    }
    let percentiles = select_ranks(values, mask, chunks, &histogram, total.count);
    build(&total, percentiles, width)
}

/// Statistics of `values` where `mask` is set. Percentiles are exact (nearest rank: the
/// k-th smallest value with k = ⌈p·n⌉), found by a radix select on the f32 bit patterns —
/// one counting pass and one gathering pass, no sort. Values must be ≥ 0 (errors) and not
/// NaN; `width` locates `max_at`. Chunks run in parallel and combine in a fixed order, so
/// the result is the same on any number of threads.
pub fn statistics(values: &[f32], mask: &[bool], width: u32) -> Statistics {
    assert_eq!(values.len(), mask.len(), "values and mask differ in length");
    let chunks: Vec<Accumulator> =
        values.par_chunks(CHUNK).zip(mask.par_chunks(CHUNK)).map(|(values, mask)| chunk_of(values, mask)).collect();
    finish(&chunks, values, mask, width)
}

/// The accumulator of one chunk of values (uncompared ones counted as 0), block by block.
pub(crate) fn chunk_of(values: &[f32], mask: &[bool]) -> Accumulator {
    let mut acc = Accumulator::new();
    let mut block = [0f32; BLOCK];
    for (values, mask) in values.chunks(BLOCK).zip(mask.chunks(BLOCK)) {
        let mut compared = 0;
        for ((b, &v), &on) in block.iter_mut().zip(values).zip(mask) {
            *b = if on { v } else { 0.0 };
            compared += u32::from(on);
        }
        acc.add_block(&block[..values.len()], compared);
    }
    acc
}

/// The combined chunk results.
struct Moments {
    count: u64,
    sum: f64,
    sum_sq: f64,
    max: f32,
    max_index: usize,
    above: [u64; 4],
}

/// The nearest-rank percentiles: for each, the bucket holding its rank from the
/// histogram, then an exact selection among that bucket's values.
fn select_ranks(values: &[f32], mask: &[bool], chunks: &[Accumulator], histogram: &[u64], count: u64) -> [f64; 4] {
    if count == 0 {
        return [0.0; 4];
    }
    // 1-based ranks, then (bucket, rank within the bucket).
    let ranks = PERCENTILES.map(|p| ((p * count as f64).ceil() as u64).clamp(1, count));
    let targets = ranks.map(|rank| {
        let mut seen = 0u64;
        for (b, &n) in histogram.iter().enumerate() {
            if seen + n >= rank {
                return (b, rank - seen);
            }
            seen += n;
        }
        unreachable!("the histogram holds every compared value")
    });
    // The buckets to gather; bucket 0 holds only zeros and needs none.
    let mut wanted: Vec<usize> = targets.iter().map(|&(b, _)| b).filter(|&b| b != 0).collect();
    wanted.sort_unstable();
    wanted.dedup();
    let gathered = gather(values, mask, chunks, &wanted);
    targets.map(|(b, rank)| {
        if b == 0 {
            return 0.0;
        }
        let mut in_bucket = gathered[wanted.binary_search(&b).expect("a wanted bucket")].clone();
        let (_, nth, _) = in_bucket.select_nth_unstable_by((rank - 1) as usize, f32::total_cmp);
        f64::from(*nth)
    })
}

/// The f32 bit patterns of a bucket's values: `start..end`.
fn bucket_bits(b: usize) -> std::ops::Range<u32> {
    let first = |b: i32| ((b - OFFSET) as u32) << BUCKET_SHIFT;
    match b as i32 {
        0 => 0..1,
        1 => 1..first(2),
        TOP => first(TOP)..u32::MAX,
        b => first(b)..first(b + 1),
    }
}

/// The compared values of each `wanted` bucket (the order within one does not change a
/// rank's value), from the spans whose value range meets one of them.
fn gather(values: &[f32], mask: &[bool], chunks: &[Accumulator], wanted: &[usize]) -> Vec<Vec<f32>> {
    if wanted.is_empty() {
        return Vec::new();
    }
    let wanted_bits: Vec<std::ops::Range<u32>> = wanted.iter().map(|&b| bucket_bits(b)).collect();
    let meets = |[min, max]: [f32; 2]| wanted_bits.iter().any(|r| max.to_bits() >= r.start && min.to_bits() < r.end);
    const NONE: u8 = u8::MAX;
    // A power-of-two table, so that indexing it with a masked bucket needs no bounds check.
    const SLOTS: usize = BUCKETS.next_power_of_two();
    let mut slot_of = [NONE; SLOTS];
    for (k, &b) in wanted.iter().enumerate() {
        slot_of[b] = k as u8;
    }
    let parts: Vec<Vec<Vec<f32>>> = values
        .par_chunks(CHUNK)
        .zip(mask.par_chunks(CHUNK))
        .zip(chunks)
        .map(|((values, mask), chunk)| {
            let mut out = vec![Vec::new(); wanted.len()];
            let mut take = |slots: [u8; 4], quad: [f32; 4], mask: &[bool]| {
                for k in 0..mask.len() {
                    if slots[k] != NONE && mask[k] {
                        out[slots[k] as usize].push(quad[k]);
                    }
                }
            };
            debug_assert_eq!(chunk.ranges.len(), values.len().div_ceil(SPAN), "one range per span");
            let spans = values.chunks(SPAN).zip(mask.chunks(SPAN)).zip(&chunk.ranges);
            for ((values, mask), _) in spans.filter(|(_, &range)| meets(range)) {
                let (quads, rest) = values.as_chunks::<4>();
                let (mask_quads, mask_rest) = mask.as_chunks::<4>();
                for (&quad, mask) in quads.iter().zip(mask_quads) {
                    let slots = F32x4::new(quad)
                        .buckets::<BUCKET_SHIFT>(OFFSET, TOP)
                        .map(|b| slot_of[b as usize & (SLOTS - 1)]);
                    // Most quads hold no wanted value: one test skips them.
                    if slots.iter().fold(NONE, |a, &b| a & b) != NONE {
                        take(slots, quad, mask);
                    }
                }
                if !rest.is_empty() {
                    let mut last = [0f32; 4];
                    last[..rest.len()].copy_from_slice(rest);
                    take(last.map(|v| slot_of[bucket(v)]), last, mask_rest);
                }
            }
            out
        })
        .collect();
    let mut gathered = vec![Vec::new(); wanted.len()];
    for part in parts {
        for (all, some) in gathered.iter_mut().zip(part) {
            all.extend(some);
        }
    }
    gathered
}

fn build(m: &Moments, [p50, p90, p99, p999]: [f64; 4], width: u32) -> Statistics {
    let n = m.count as f64;
    let (mean, rmse) = if m.count == 0 { (0.0, 0.0) } else { (m.sum / n, (m.sum_sq / n).sqrt()) };
    let max = f64::from(m.max);
    let fraction = |k: usize| if m.count == 0 { 0.0 } else { m.above[k] as f64 / n };
    let width = width.max(1) as usize;
    Statistics {
        count: m.count,
        mean,
        rmse,
        max,
        max_at: (m.count > 0).then(|| [(m.max_index % width) as u32, (m.max_index / width) as u32]),
        psnr_db: (rmse > 0.0).then(|| -20.0 * rmse.log10()),
        p50,
        p90,
        p99,
        p999,
        fraction_above: FractionAbove {
            level_1: fraction(0),
            level_2: fraction(1),
            level_8: fraction(2),
            level_32: fraction(3),
        },
        levels: InLevels {
            mean: mean * 255.0,
            rmse: rmse * 255.0,
            max: max * 255.0,
            p50: p50 * 255.0,
            p90: p90 * 255.0,
            p99: p99 * 255.0,
            p999: p999 * 255.0,
        },
    }
}
