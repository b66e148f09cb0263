//! Statistics of an error over the compared pixels: moments, exact percentiles, the
//! share above fixed 8-bit thresholds, in 0..1 units and in 8-bit levels.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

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
/// Histogram buckets are the top 12 bits of a non-negative f32 (exponent and 3 mantissa
/// bits): 16 KiB of counts, resident in L1 while a chunk is counted.
const BUCKET_SHIFT: u32 = 20;
const BUCKETS: usize = 1 << (32 - BUCKET_SHIFT);

fn bucket(value: f32) -> usize {
    (value.to_bits() >> BUCKET_SHIFT) as usize
}

/// Running statistics of one chunk of compared values; chunks merge in order.
pub(crate) struct Accumulator {
    count: u64,
    sum: f64,
    sum_sq: f64,
    /// Largest value added, 0 when none.
    max: f32,
    above: [u64; 4],
    thresholds: [f32; 4],
    histogram: Vec<u32>,
}

impl Accumulator {
    pub(crate) fn new() -> Self {
        Accumulator {
            count: 0,
            sum: 0.0,
            sum_sq: 0.0,
            max: 0.0,
            above: [0; 4],
            thresholds: LEVEL_THRESHOLDS.map(|k| k as f32 / 255.0 + THRESHOLD_SLACK),
            histogram: vec![0; BUCKETS],
        }
    }

    /// Adds one compared value (≥ 0, not NaN).
    #[inline(always)]
    pub(crate) fn add(&mut self, value: f32) {
        self.count += 1;
        let wide = f64::from(value);
        self.sum += wide;
        self.sum_sq += wide * wide;
        self.max = if value > self.max { value } else { self.max };
        for (a, t) in self.above.iter_mut().zip(self.thresholds) {
            *a += u64::from(value > t);
        }
        self.histogram[bucket(value)] += 1;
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
        total.sum += p.sum;
        total.sum_sq += p.sum_sq;
        if p.count > 0 && (max_chunk.is_none() || p.max > total.max) {
            total.max = p.max;
            max_chunk = Some(k);
        }
        for k in 0..4 {
            total.above[k] += p.above[k];
        }
        for (h, &n) in histogram.iter_mut().zip(&p.histogram) {
            *h += u64::from(n);
        }
    }
    // The first compared pixel holding the maximum, in the first chunk that has it.
    if let Some(k) = max_chunk {
        let start = k * CHUNK;
        let end = (start + CHUNK).min(values.len());
        total.max_index = (start..end).find(|&i| mask[i] && values[i] == total.max).expect("the chunk holds its max");
    }
    let percentiles = select_ranks(values, mask, &histogram, total.count);
    build(&total, percentiles, width)
}

/// Statistics of `values` where `mask` is set. Percentiles are exact (nearest rank: the
/// k-th smallest value with k = ⌈p·n⌉), found by a radix select on the f32 bit patterns —
/// one counting pass and one gathering pass, no sort. Values must be ≥ 0 (errors) and not
/// NaN; `width` locates `max_at`. Chunks run in parallel and combine in a fixed order, so
/// the result is the same on any number of threads.
pub fn statistics(values: &[f32], mask: &[bool], width: u32) -> Statistics {
    assert_eq!(values.len(), mask.len(), "values and mask differ in length");
    let chunks: Vec<Accumulator> = values
        .par_chunks(CHUNK)
        .zip(mask.par_chunks(CHUNK))
        .map(|(values, mask)| {
            let mut acc = Accumulator::new();
            for (&v, &on) in values.iter().zip(mask) {
                if on {
                    acc.add(v);
                }
            }
            acc
        })
        .collect();
    finish(&chunks, values, mask, width)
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
fn select_ranks(values: &[f32], mask: &[bool], histogram: &[u64], count: u64) -> [f64; 4] {
    if count == 0 {
        return [0.0; 4];
    }
    // 1-based ranks, then (bucket, rank within the bucket).
    let ranks = PERCENTILES.map(|p| ((p * count as f64).ceil() as u64).clamp(1, count));
    let mut targets = [(0usize, 0u64); 4];
    for (target, &rank) in targets.iter_mut().zip(&ranks) {
        let mut seen = 0u64;
        for (b, &n) in histogram.iter().enumerate() {
            if seen + n >= rank {
                *target = (b, rank - seen);
                break;
            }
            seen += n;
        }
    }
    // Slot of each bucket among the wanted ones (targets sharing a bucket share a slot).
    let mut slot_of = vec![u8::MAX; BUCKETS];
    let mut slots = 0u8;
    for (b, _) in targets {
        if slot_of[b] == u8::MAX {
            slot_of[b] = slots;
            slots += 1;
        }
    }
    // Each wanted bucket's values; the order of gathering does not change a rank's value.
    // Exact zeros are not gathered: they are the smallest values of bucket 0, and often
    // most of it (pixels where the two models agree), so their count stands in for them.
    let gathered: Vec<[Vec<f32>; 4]> = values
        .par_chunks(CHUNK)
        .zip(mask.par_chunks(CHUNK))
        .map(|(values, mask)| {
            let mut out: [Vec<f32>; 4] = Default::default();
            for (&value, &on) in values.iter().zip(mask) {
                let slot = slot_of[bucket(value)];
                if slot != u8::MAX && on && value != 0.0 {
                    out[slot as usize].push(value);
                }
            }
            out
        })
        .collect();
    std::array::from_fn(|k| {
        let (b, rank) = targets[k];
        let slot = slot_of[b] as usize;
        let mut in_bucket: Vec<f32> = gathered.iter().flat_map(|g| g[slot].iter().copied()).collect();
        let zeros = histogram[b] - in_bucket.len() as u64;
        if rank <= zeros {
            return 0.0;
        }
        let (_, nth, _) = in_bucket.select_nth_unstable_by((rank - zeros - 1) as usize, f32::total_cmp);
        f64::from(*nth)
    })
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
