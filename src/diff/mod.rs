//! The diff of a test frame (Gouraud) against a reference (Phong): error map →
//! statistics → highlights. Pure functions on [`Frame`]s: no GPU, no files, no pictures
//! (those are the presentation's), so it works on any two images.

mod banded;
mod error_map;
mod highlights;
mod reduce;
mod simd;
mod stats;

pub use banded::{BandedDiff, DisplayedColours};
pub(crate) use error_map::{check_dimensions, check_sizes};
pub use error_map::{Compared, ErrorMap};
pub use highlights::{
    analyze, HighlightAnalysis, Highlights, Region, Totals, Verdict, ATTENUATED_BELOW, EXTENT_BAND, MISSED_BELOW,
    OVERLAP_AT_LEAST, OVERSHOOT_ABOVE,
};
pub use reduce::{max_reduce, reduce_to_height};
pub(crate) use simd::F32x4;
pub(crate) use stats::larger;
pub use stats::{statistics, FractionAbove, InLevels, Statistics, LEVEL_THRESHOLDS, PERCENTILES};

use serde::{Deserialize, Serialize};

use crate::frame::{Frame, Pixels8};
use crate::shading::LightingParams;

/// FLIP's default viewing condition: a 0.7 m distance to a 0.69 m wide 3840-pixel monitor
/// (67 pixels per degree of visual angle).
pub const DEFAULT_PIXELS_PER_DEGREE: f64 = nv_flip::DEFAULT_PIXELS_PER_DEGREE as f64;

/// Top of the heatmaps' colour scale unless a caller picks another: a quarter of full
/// scale, where per-vertex lighting's typical misses sit mid-scale.
pub const DEFAULT_HEATMAP_SCALE: f64 = 0.25;

/// Settings of a diff.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffOptions {
    /// τ: a pixel is highlighted where its specular factor is ≥ τ.
    pub threshold: f64,
    /// FLIP's viewing condition.
    pub pixels_per_degree: f64,
    /// Whether to compute FLIP, by far the slowest part of a diff on large images.
    pub flip: bool,
    /// Which pixels are compared.
    pub compared: Compared,
}

impl Default for DiffOptions {
    fn default() -> Self {
        DiffOptions {
            threshold: 0.1,
            pixels_per_degree: DEFAULT_PIXELS_PER_DEGREE,
            flip: true,
            compared: Compared::Either,
        }
    }
}

/// How the two frames' coverage compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coverage {
    /// Pixels the reference covers.
    pub reference: u64,
    /// Pixels the test covers.
    pub test: u64,
    /// Pixels exactly one of them covers.
    pub mismatched: u64,
}

impl Coverage {
    /// Adds another part's counts.
    pub fn add(&mut self, part: Coverage) {
        self.reference += part.reference;
        self.test += part.test;
        self.mismatched += part.mismatched;
    }

    /// `mismatched` as a fraction of the reference's covered pixels (of one pixel when the
    /// reference covers none).
    pub fn mismatch_fraction(&self) -> f64 {
        self.mismatched as f64 / self.reference.max(1) as f64
    }
}

/// Two frames that cannot be compared.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DiffError {
    /// Different sizes.
    #[error("reference is {}×{} but test is {}×{}; compare images of the same size", reference.0, reference.1, test.0, test.1)]
    SizeMismatch {
        /// Reference width and height.
        reference: (u32, u32),
        /// Test width and height.
        test: (u32, u32),
    },
    /// A band that does not continue a banded diff.
    #[error(
        "a band of {band_width}×{band_height} at row {at} does not continue a {width}×{height} diff{terms}; give the \
         frames' next rows at full width"
    )]
    Band {
        /// The diff's width and height.
        width: u32,
        /// The diff's height.
        height: u32,
        /// Rows added so far.
        at: u32,
        /// The band's width.
        band_width: u32,
        /// The band's height.
        band_height: u32,
        /// What else is wrong: the band lacks the terms the diff was built for.
        terms: &'static str,
    },
    /// A banded diff finished before its last band.
    #[error("the diff has {rows} of its {height} rows; add every band before finishing it")]
    Incomplete {
        /// Rows added.
        rows: u32,
        /// Rows it needs.
        height: u32,
    },
}

/// How much one unit of each factor moves each colour channel, to split the colour error
/// between the diffuse and specular terms: kd · light · material and ks · light.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TermWeights {
    /// kd · uLightColor · uMaterialColor, per channel.
    pub diffuse: [f64; 3],
    /// ks · uLightColor, per channel.
    pub specular: [f64; 3],
}

impl TermWeights {
    /// The weights of a scene's uniforms.
    pub fn from_params(params: &LightingParams) -> Self {
        TermWeights {
            diffuse: (params.kd * params.light_color * params.material_color).to_array(),
            specular: (params.ks * params.light_color).to_array(),
        }
    }
}

/// The colour error attributed to the diffuse and the specular factor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Attribution {
    /// |test − reference| of the diffuse factor max(0, n·l).
    pub diffuse: Statistics,
    /// |test − reference| of the specular factor max(0, r·v)^m.
    pub specular: Statistics,
    /// The fraction of the squared colour error (Σ e², what RMSE and PSNR summarize) that
    /// the diffuse term explains. Each pixel's e² is split between the terms in proportion
    /// to |Δdiffuse · w_d| and |Δspecular · w_s| in the channel where e occurs (the
    /// [`TermWeights`] of that channel). Null without weights or when nothing differs.
    pub diffuse_share: Option<f64>,
    /// 1 − `diffuse_share`: the fraction of Σ e² the specular term explains.
    pub specular_share: Option<f64>,
    /// The same split of Σ e (the mean error) instead of Σ e²: the specular fraction.
    pub specular_share_of_mean: Option<f64>,
}

/// FLIP's result.
pub struct Flip {
    /// Per-pixel FLIP error (0..1), on the 8-bit displayed images.
    pub map: Vec<f32>,
    /// Mean FLIP error over the compared pixels.
    pub mean: f64,
}

/// The diff of two 8-bit images (no lighting terms): the same as [`diff`] on their frames,
/// from their bytes in one pass.
pub fn diff_pixels(reference: &Pixels8, test: &Pixels8, options: &DiffOptions) -> Result<Diff, DiffError> {
    let (error, max_channel, euclidean, coverage) = ErrorMap::of_pixels(reference, test, options.compared)?;
    let flip = options.flip.then(|| {
        let (width, height) = (error.width, error.height);
        let map = flip_map(&reference.rgb(), &test.rgb(), width, height, options.pixels_per_degree, FLIP_BAND_ROWS);
        flip_with_mean(map, &error.mask)
    });
    Ok(Diff { error, max_channel, euclidean, coverage, flip, attribution: None, highlights: None, light_pools: None })
}

/// Rows per band of a banded FLIP: enough that the margins add little.
const FLIP_BAND_ROWS: u32 = 256;

/// The `q` quantile (nearest rank) of FLIP over the compared pixels of `mask`; 0 with none.
pub fn flip_percentile(flip: &Flip, mask: &[bool], q: f64) -> f64 {
    let mut values: Vec<f32> = flip.map.iter().zip(mask).filter(|(_, &m)| m).map(|(&f, _)| f).collect();
    if values.is_empty() {
        return 0.0;
    }
    let rank = ((q * values.len() as f64).ceil() as usize).clamp(1, values.len());
    // The value a sort would put at that rank, found in linear time.
    f64::from(*values.select_nth_unstable_by(rank - 1, f32::total_cmp).1)
}

/// FLIP's map with its mean over the compared pixels of `mask`.
fn flip_with_mean(map: Vec<f32>, mask: &[bool]) -> Flip {
    let (mut sum, mut count) = (0f64, 0u64);
    for (&f, &m) in map.iter().zip(mask) {
        if m {
            sum += f64::from(f);
            count += 1;
        }
    }
    Flip { map, mean: if count == 0 { 0.0 } else { sum / count as f64 } }
}

/// FLIP's error map of two 8-bit RGB images, computed on bands of `band` rows in parallel
/// (nv-flip runs on one core). FLIP's separable filters reach ⌈0.135 · ppd⌉ pixels (its
/// spatial filter; the feature filter ⌈0.123 · ppd⌉), so a pixel's value depends only on
/// the pixels within a wider margin of it: each band is computed on its rows with that
/// margin around them, and only across the columns where the two images differ (with the
/// margin twice: the pixels a difference reaches, and what they read). Everywhere else both
/// images are the same within the margin, and FLIP is exactly 0 (no colour and no feature
/// difference). These are exactly the whole-image values.
fn flip_map(reference: &[u8], test: &[u8], width: u32, height: u32, pixels_per_degree: f64, band: u32) -> Vec<f32> {
    use rayon::prelude::*;
    let margin = (0.2 * pixels_per_degree).ceil() as u32 + 2;
    let row = width as usize * 3;
    // Each row's first and last column where the images differ.
    let differing: Vec<Option<(u32, u32)>> = reference
        .par_chunks(row)
        .zip(test.par_chunks(row))
        .map(|(r, t)| {
            let differs = |x: &usize| r[3 * x..3 * x + 3] != t[3 * x..3 * x + 3];
            let first = (0..width as usize).find(differs)?;
            let last = (0..width as usize).rev().find(differs)?;
            Some((first as u32, last as u32))
        })
        .collect();
    let bands: Vec<Vec<f32>> = (0..height.div_ceil(band))
        .into_par_iter()
        .map(|k| {
            let (start, end) = (k * band, ((k + 1) * band).min(height));
            let mut own = vec![0f32; (end - start) as usize * width as usize];
            let (top, bottom) = (start.saturating_sub(margin), (end + margin).min(height));
            let spans = differing[top as usize..bottom as usize].iter().flatten();
            let Some((first, last)) = spans.fold(None, |span: Option<(u32, u32)>, &(a, b)| {
                Some(span.map_or((a, b), |(lo, hi)| (lo.min(a), hi.max(b))))
            }) else {
                return own;
            };
            // The columns whose values a difference reaches, and those they read.
            let (kept_left, kept_right) = (first.saturating_sub(margin), (last + 1 + margin).min(width));
            let (left, right) = (kept_left.saturating_sub(margin), (kept_right + margin).min(width));
            let crop = |rgb: &[u8]| -> Vec<u8> {
                let columns = 3 * left as usize..3 * right as usize;
                rgb[top as usize * row..bottom as usize * row]
                    .chunks(row)
                    .flat_map(|r| &r[columns.clone()])
                    .copied()
                    .collect()
            };
            let (cropped_width, rows) = (right - left, bottom - top);
            let errors = nv_flip::flip(
                nv_flip::FlipImageRgb8::with_data(cropped_width, rows, &crop(reference)),
                nv_flip::FlipImageRgb8::with_data(cropped_width, rows, &crop(test)),
                pixels_per_degree as f32,
            )
            .to_vec();
            let kept = (kept_left - left) as usize..(kept_right - left) as usize;
            for (y, out) in (start..end).zip(own.chunks_mut(width as usize)) {
                let at = (y - top) as usize * cropped_width as usize;
                out[kept_left as usize..kept_right as usize].copy_from_slice(&errors[at..][kept.clone()]);
            }
            own
        })
        .collect();
    bands.concat()
}

/// A pixel is in a lit pool where the colour the scene's other (point, spot and extra
/// directional) lights add is at least this in its largest channel: 0.1, about 26 of 255
/// levels, a pool a reader sees. Pools are judged as highlights are: peak ratio, extent
/// overlap and the largest error inside.
pub const LIGHT_POOL_THRESHOLD: f64 = 0.1;

/// Everything a diff computes.
pub struct Diff {
    /// Per-pixel colour errors and the compared-pixel mask.
    pub error: ErrorMap,
    /// Statistics of the max-channel error.
    pub max_channel: Statistics,
    /// Statistics of the Euclidean RGB error.
    pub euclidean: Statistics,
    /// Both frames' coverage.
    pub coverage: Coverage,
    /// FLIP, unless the options turned it off.
    pub flip: Option<Flip>,
    /// Error per lighting term; only when both frames carry terms.
    pub attribution: Option<Attribution>,
    /// Highlight comparison; only when both frames carry terms.
    pub highlights: Option<HighlightAnalysis>,
    /// The lit pools of the scene's other lights, compared like highlights; only when
    /// both frames carry terms and the reference has such light somewhere.
    pub light_pools: Option<HighlightAnalysis>,
}

/// Compares `test` against `reference`. `weights` enable the colour-error shares. The
/// frames are one band of a [`BandedDiff`]: the same values, however the rows arrive.
pub fn diff(
    reference: &Frame,
    test: &Frame,
    options: &DiffOptions,
    weights: Option<TermWeights>,
) -> Result<Diff, DiffError> {
    check_sizes(reference, test)?;
    let terms = reference.terms.is_some() && test.terms.is_some();
    let mut banded = BandedDiff::new(reference.width, reference.height, options, weights, terms, false);
    banded.add_band(reference, test)?;
    Ok(banded.finish()?.0)
}

#[cfg(test)]
mod tests {
    use super::flip_map;

    /// FLIP of two whole images, as nv-flip computes it.
    fn whole_image_flip(reference: &[u8], test: &[u8], width: u32, height: u32, ppd: f64) -> Vec<f32> {
        let image = |rgb: &[u8]| nv_flip::FlipImageRgb8::with_data(width, height, rgb);
        nv_flip::flip(image(reference), image(test), ppd as f32).to_vec()
    }

    #[test]
    fn flip_computed_only_where_the_images_differ_is_the_whole_images_flip() {
        // Noise, the same in both images but for small patches: at a corner, on an edge,
        // in the middle, and two far apart in one band of rows.
        let (width, height) = (230u32, 190u32);
        let mut state = 0x9e37_79b9_u32;
        let reference: Vec<u8> = (0..width * height * 3)
            .map(|_| {
                state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                (state >> 24) as u8
            })
            .collect();
        let mut test = reference.clone();
        for (x0, y0) in [(0, 0), (225, 80), (110, 95), (20, 150), (200, 152)] {
            for y in y0..(y0 + 4).min(height) {
                for x in x0..(x0 + 5).min(width) {
                    let at = 3 * (y * width + x) as usize;
                    test[at] = test[at].wrapping_add(90);
                }
            }
        }
        for ppd in [67.0, 20.0] {
            let whole = whole_image_flip(&reference, &test, width, height, ppd);
            assert!(whole.iter().filter(|&&e| e == 0.0).count() > whole.len() / 4, "most pixels are far from a patch");
            assert!(whole.iter().any(|&e| e > 0.1), "the patches differ");
            for band in [height, 64, 7] {
                let computed = flip_map(&reference, &test, width, height, ppd, band);
                let differing = whole.iter().zip(&computed).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
                assert_eq!(differing, 0, "ppd {ppd}, bands of {band} rows: pixels not the whole image's");
            }
        }
        // Identical images: nothing to compute, and FLIP is 0 everywhere, as nv-flip says.
        let same = whole_image_flip(&reference, &reference, width, height, 67.0);
        assert!(same.iter().all(|&e| e.to_bits() == 0));
        assert_eq!(flip_map(&reference, &reference, width, height, 67.0, 64), same);
    }

    #[test]
    fn banded_flip_equals_whole_image_flip() {
        // Edges, a gradient and pseudo-random noise, so that both of FLIP's filters see
        // structure near every band boundary.
        let (width, height) = (48u32, 301u32);
        let mut state = 0x1234_5678_u32;
        let mut image = |shift: u32| -> Vec<u8> {
            (0..width * height)
                .flat_map(|i| {
                    let (x, y) = (i % width, i / width);
                    state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                    let edge = if (x / 7 + y / 11 + shift).is_multiple_of(2) { 40 } else { 210 };
                    [edge as u8, (x * 5 + y) as u8, (state >> 24) as u8]
                })
                .collect()
        };
        let (reference, test) = (image(0), image(1));
        for ppd in [67.0, 20.0, 150.0] {
            let whole = flip_map(&reference, &test, width, height, ppd, height);
            assert!(whole.iter().any(|&e| e > 0.1), "the images differ");
            for band in [1, 17, 64] {
                let banded = flip_map(&reference, &test, width, height, ppd, band);
                assert!(whole == banded, "ppd {ppd}, bands of {band} rows");
            }
        }
    }
}
