//! A diff fed band by band: each band of rows of both frames is turned into the
//! per-pixel values the diff keeps (errors, the factors' errors, the specular maps, the
//! displayed colours) and then dropped, so that no whole frame of floats needs to exist.
//! The colour errors' statistics of each chunk of pixels a band holds whole are computed in
//! the pass that fills it; everything else that needs the whole image (the other chunks'
//! statistics, percentiles, FLIP, highlight regions) runs once the last band is in, on
//! exactly the values a whole-frame diff would hold: one band or many give the same bytes.

use rayon::prelude::*;

use super::error_map::{check_sizes, ChunkStatistics, ErrorMap};
use super::highlights::analyze;
use super::stats::{chunk_of, finish, statistics, Accumulator, CHUNK};
use super::{
    flip_map, flip_with_mean, Attribution, Coverage, Diff, DiffError, DiffOptions, TermWeights, FLIP_BAND_ROWS,
    LIGHT_POOL_THRESHOLD,
};
use crate::frame::Frame;

/// The per-pixel values a diff of two frames with lighting terms keeps.
struct TermMaps {
    /// |test − reference| of the diffuse factor.
    diffuse_error: Vec<f32>,
    /// |test − reference| of the specular factor.
    specular_error: Vec<f32>,
    /// Each frame's specular factor: reference, test.
    specular: [Vec<f32>; 2],
    /// Each frame's colour from the other lights; none until some pixel of either has
    /// any (all before were exactly 0), so one-light scenes keep none.
    others: Option<[Vec<f32>; 2]>,
    /// Covered in both frames.
    both_covered: Vec<bool>,
    /// Whether the reference has other lights' colour on a pixel both cover.
    lit: bool,
}

/// Running sums of the colour error split between the terms (see [`Attribution`]).
#[derive(Default)]
struct ShareSums {
    squared: f64,
    squared_specular: f64,
    linear: f64,
    linear_specular: f64,
}

/// Both frames' displayed 8-bit colours (RGB, row-major), as [`Frame::to_rgb8`] gives them.
pub struct DisplayedColours {
    /// The reference's.
    pub reference: Vec<u8>,
    /// The test's.
    pub test: Vec<u8>,
}

/// A diff being built from bands of rows, top to bottom.
pub struct BandedDiff {
    options: DiffOptions,
    weights: Option<TermWeights>,
    /// Rows filled so far.
    rows: u32,
    error: ErrorMap,
    coverage: Coverage,
    terms: Option<TermMaps>,
    shares: ShareSums,
    /// Both frames' displayed 8-bit colours (reference, test), kept for FLIP or when asked.
    rgb: Option<[Vec<u8>; 2]>,
    keep_rgb: bool,
    /// Both errors' statistics of each chunk of the map that a band's pass computed.
    chunks: Vec<Option<ChunkStatistics>>,
}

impl BandedDiff {
    /// A diff of two `width` × `height` frames, with lighting terms or without (images),
    /// keeping both frames' 8-bit colours when `keep_rgb` or FLIP needs them.
    pub fn new(
        width: u32,
        height: u32,
        options: &DiffOptions,
        weights: Option<TermWeights>,
        terms: bool,
        keep_rgb: bool,
    ) -> BandedDiff {
        let n = width as usize * height as usize;
        let terms = terms.then(|| TermMaps {
            diffuse_error: Vec::with_capacity(n),
            specular_error: Vec::with_capacity(n),
            specular: [Vec::with_capacity(n), Vec::with_capacity(n)],
            others: None,
            both_covered: Vec::with_capacity(n),
            lit: false,
        });
        let rgb = (keep_rgb || options.flip).then(|| [Vec::with_capacity(3 * n), Vec::with_capacity(3 * n)]);
        BandedDiff {
            options: *options,
            weights,
            rows: 0,
            error: ErrorMap { width, height, mask: vec![false; n], max_channel: vec![0.0; n], euclidean: vec![0.0; n] },
            coverage: Coverage { reference: 0, test: 0, mismatched: 0 },
            terms,
            shares: ShareSums::default(),
            rgb,
            keep_rgb,
            chunks: (0..n.div_ceil(CHUNK)).map(|_| None).collect(),
        }
    }

    /// Both frames' coverage over the bands added so far.
    pub fn coverage(&self) -> Coverage {
        self.coverage
    }

    /// Adds the next band of rows of both frames (the same rows of each, the frames'
    /// full width). Bands with terms must carry them in both frames when the diff was
    /// built for terms.
    pub fn add_band(&mut self, reference: &Frame, test: &Frame) -> Result<(), DiffError> {
        check_sizes(reference, test)?;
        let (width, height) = (self.error.width, self.error.height);
        let lacks_terms = self.terms.is_some() && (reference.terms.is_none() || test.terms.is_none());
        if reference.width != width || self.rows + reference.height > height || lacks_terms {
            return Err(DiffError::Band {
                width,
                height,
                at: self.rows,
                band_width: reference.width,
                band_height: reference.height,
                terms: if lacks_terms { " (it has no lighting terms)" } else { "" },
            });
        }
        let start = self.rows as usize * width as usize;
        let (whole_chunks, band) = self.error.fill_band(start, reference, test, self.options.compared);
        for (c, both) in whole_chunks {
            self.chunks[c] = Some(both);
        }
        self.rows += reference.height;
        self.coverage.add(band);
        if let Some(rgb) = &mut self.rgb {
            let (r, t) = rayon::join(|| reference.to_rgb8(), || test.to_rgb8());
            rgb[0].extend_from_slice(&r);
            rgb[1].extend_from_slice(&t);
        }
        let (Some(maps), Some(reference_terms), Some(test_terms)) = (&mut self.terms, &reference.terms, &test.terms)
        else {
            return Ok(());
        };
        let band_len = reference_terms.len();
        maps.diffuse_error.extend(reference_terms.iter().zip(test_terms).map(|(r, t)| (t[0] - r[0]).abs()));
        maps.specular_error.extend(reference_terms.iter().zip(test_terms).map(|(r, t)| (t[1] - r[1]).abs()));
        maps.specular[0].extend(reference_terms.iter().map(|t| t[1]));
        maps.specular[1].extend(test_terms.iter().map(|t| t[1]));
        let covered = reference.color.iter().zip(&test.color).map(|(r, t)| r[3] > 0.5 && t[3] > 0.5);
        maps.both_covered.extend(covered);
        let both = &maps.both_covered[start..];
        maps.lit |= reference_terms.iter().zip(both).any(|(t, &c)| c && t[3] > 0.0);
        let any_other = |terms: &[[f32; 4]]| terms.iter().any(|t| t[3] != 0.0 || t[3].is_nan());
        if maps.others.is_none() && (any_other(reference_terms) || any_other(test_terms)) {
            let n = width as usize * height as usize;
            let filled = |_| {
                let mut v = Vec::with_capacity(n);
                v.resize(start, 0.0);
                v
            };
            maps.others = Some([0, 1].map(filled));
        }
        if let Some([reference_others, test_others]) = &mut maps.others {
            reference_others.extend(reference_terms.iter().map(|t| t[3]));
            test_others.extend(test_terms.iter().map(|t| t[3]));
        }
        if let Some(w) = self.weights {
            let sums = &mut self.shares;
            for i in 0..band_len {
                let at = start + i;
                let e = f64::from(self.error.max_channel[at]);
                if !self.error.mask[at] || e == 0.0 {
                    continue;
                }
                let shown = |c: usize| (test.color[i][c].clamp(0.0, 1.0) - reference.color[i][c].clamp(0.0, 1.0)).abs();
                let channel = (0..3).max_by(|&a, &b| shown(a).total_cmp(&shown(b))).unwrap_or(0);
                let d = f64::from(maps.diffuse_error[at]) * w.diffuse[channel];
                let s = f64::from(maps.specular_error[at]) * w.specular[channel];
                if d + s == 0.0 {
                    continue;
                }
                let fraction = s / (d + s);
                sums.squared += e * e;
                sums.squared_specular += e * e * fraction;
                sums.linear += e;
                sums.linear_specular += e * fraction;
            }
        }
        Ok(())
    }

    /// The finished diff, and both frames' 8-bit colours (reference, test) when kept.
    /// Buffers are dropped as soon as what needs them is done, so the peak stays low.
    pub fn finish(self) -> Result<(Diff, Option<DisplayedColours>), DiffError> {
        let BandedDiff { options, weights, rows, error, coverage, terms, shares, rgb, keep_rgb, chunks } = self;
        let (width, height) = (error.width, error.height);
        if rows != height {
            return Err(DiffError::Incomplete { rows, height });
        }
        // The chunks whose statistics the bands' passes did not compute, from the map.
        let (max_parts, euclidean_parts): (Vec<Accumulator>, Vec<Accumulator>) = chunks
            .into_par_iter()
            .enumerate()
            .map(|(c, both)| {
                both.unwrap_or_else(|| {
                    let range = c * CHUNK..((c + 1) * CHUNK).min(error.mask.len());
                    let mask = &error.mask[range.clone()];
                    (chunk_of(&error.max_channel[range.clone()], mask), chunk_of(&error.euclidean[range], mask))
                })
            })
            .unzip();
        let max_channel = finish(&max_parts, &error.max_channel, &error.mask, width);
        let euclidean = finish(&euclidean_parts, &error.euclidean, &error.mask, width);
        let (attribution, maps) = match terms {
            Some(mut maps) => {
                let shares = (weights.is_some() && shares.squared > 0.0)
                    .then(|| (shares.squared_specular / shares.squared, shares.linear_specular / shares.linear));
                let (diffuse, specular) = rayon::join(
                    || statistics(&maps.diffuse_error, &error.mask, width),
                    || statistics(&maps.specular_error, &error.mask, width),
                );
                maps.diffuse_error = Vec::new();
                maps.specular_error = Vec::new();
                let attribution = Attribution {
                    diffuse,
                    specular,
                    diffuse_share: shares.map(|s| 1.0 - s.0),
                    specular_share: shares.map(|s| s.0),
                    specular_share_of_mean: shares.map(|s| s.1),
                };
                (Some(attribution), Some(maps))
            }
            None => (None, None),
        };
        let flip = match (&rgb, options.flip) {
            (Some([reference, test]), true) => {
                let map = flip_map(reference, test, width, height, options.pixels_per_degree, FLIP_BAND_ROWS);
                Some(flip_with_mean(map, &error.mask))
            }
            _ => None,
        };
        let rgb = rgb.filter(|_| keep_rgb).map(|[reference, test]| DisplayedColours { reference, test });
        let (highlights, light_pools) = match maps {
            Some(mut maps) => {
                let [reference, test] = std::mem::take(&mut maps.specular);
                let covered = &maps.both_covered;
                let analysis =
                    analyze(&reference, &test, covered, &error.max_channel, width, height, options.threshold);
                drop((reference, test));
                let pools = maps.others.as_ref().filter(|_| maps.lit).map(|[reference, test]| {
                    analyze(reference, test, covered, &error.max_channel, width, height, LIGHT_POOL_THRESHOLD)
                });
                (Some(analysis), pools)
            }
            None => (None, None),
        };
        Ok((Diff { error, max_channel, euclidean, coverage, flip, attribution, highlights, light_pools }, rgb))
    }
}
