//! Statistics of an error over the compared pixels: moments, exact percentiles, the
//! share above fixed 8-bit thresholds, in 0..1 units and in 8-bit levels.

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
const CHUNK: usize = 1 << 16;

/// Partial sums of one chunk, combined in chunk order: the result never depends on how
/// the work is split.
#[derive(Clone)]
struct Moments {
    count: u64,
    sum: f64,
    sum_sq: f64,
    max: f32,
    max_index: usize,
    above: [u64; 4],
}

/// Statistics of `values` where `mask` is set. Percentiles are exact (nearest rank: the
/// k-th smallest value with k = ⌈p·n⌉), found by a radix select on the f32 bit patterns —
/// one histogram pass and one gathering pass, no sort. Values must be ≥ 0 (errors), and
/// `width` locates `max_at`.
pub fn statistics(values: &[f32], mask: &[bool], width: u32) -> Statistics {
    assert_eq!(values.len(), mask.len(), "values and mask differ in length");
    let thresholds = LEVEL_THRESHOLDS.map(|k| k as f32 / 255.0 + THRESHOLD_SLACK);
    let mut histogram = vec![0u32; 1 << 16];
    let mut total = Moments { count: 0, sum: 0.0, sum_sq: 0.0, max: 0.0, max_index: usize::MAX, above: [0; 4] };
    for (chunk_index, (chunk, chunk_mask)) in values.chunks(CHUNK).zip(mask.chunks(CHUNK)).enumerate() {
        let mut m = Moments { count: 0, sum: 0.0, sum_sq: 0.0, max: 0.0, max_index: usize::MAX, above: [0; 4] };
        let (mut sum, mut sum_sq) = (0f64, 0f64);
        for (i, (&value, &on)) in chunk.iter().zip(chunk_mask).enumerate() {
            if !on {
                continue;
            }
            m.count += 1;
            let v = f64::from(value);
            sum += v;
            sum_sq += v * v;
            if value > m.max || m.max_index == usize::MAX {
                m.max = value;
                m.max_index = chunk_index * CHUNK + i;
            }
            for (above, t) in m.above.iter_mut().zip(thresholds) {
                *above += u64::from(value > t);
            }
            histogram[(value.to_bits() >> 16) as usize] += 1;
        }
        m.sum = sum;
        m.sum_sq = sum_sq;
        total.count += m.count;
        total.sum += m.sum;
        total.sum_sq += m.sum_sq;
        if m.count > 0 && (m.max > total.max || total.max_index == usize::MAX) {
            total.max = m.max;
            total.max_index = m.max_index;
        }
        for k in 0..4 {
            total.above[k] += m.above[k];
        }
    }
    let percentiles = select_ranks(values, mask, &histogram, total.count);
    build(&total, percentiles, width)
}

/// The nearest-rank percentiles: for each, the bucket (top 16 bits) holding its rank from
/// the histogram, then an exact selection among that bucket's values.
fn select_ranks(values: &[f32], mask: &[bool], histogram: &[u32], count: u64) -> [f64; 4] {
    if count == 0 {
        return [0.0; 4];
    }
    // 1-based ranks, then (bucket, rank within bucket).
    let ranks = PERCENTILES.map(|p| ((p * count as f64).ceil() as u64).clamp(1, count));
    let mut targets = [(0usize, 0u64); 4];
    for (target, &rank) in targets.iter_mut().zip(&ranks) {
        let mut seen = 0u64;
        for (bucket, &n) in histogram.iter().enumerate() {
            if seen + u64::from(n) >= rank {
                *target = (bucket, rank - seen);
                break;
            }
            seen += u64::from(n);
        }
    }
    // Each distinct target bucket's values, gathered in one pass.
    let mut buckets: Vec<(usize, Vec<f32>)> = Vec::with_capacity(4);
    for (bucket, _) in targets {
        if !buckets.iter().any(|(b, _)| *b == bucket) {
            buckets.push((bucket, Vec::with_capacity(histogram[bucket] as usize)));
        }
    }
    for (&value, &on) in values.iter().zip(mask) {
        if on {
            let bucket = (value.to_bits() >> 16) as usize;
            if let Some((_, gathered)) = buckets.iter_mut().find(|(b, _)| *b == bucket) {
                gathered.push(value);
            }
        }
    }
    targets.map(|(bucket, rank)| {
        let (_, gathered) = buckets.iter_mut().find(|(b, _)| *b == bucket).expect("gathered bucket");
        let (_, nth, _) = gathered.select_nth_unstable_by((rank - 1) as usize, f32::total_cmp);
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
