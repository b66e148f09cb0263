//! Specular highlights of the reference and what the test made of each: captured,
//! distorted, attenuated or missed, plus highlights only the test has (spurious).
//!
//! A highlight is captured only when the test reproduces both its peak and its extent:
//! energy alone would call a highlight captured when the test smears the same energy over
//! a wider, dimmer blob.

use image::{GrayImage, Luma};
use imageproc::region_labelling::{connected_components, Connectivity};
use serde::{Deserialize, Serialize};

/// A peak ratio (test at the reference peak ÷ the peak) below this is a missed highlight.
pub const MISSED_BELOW: f64 = 0.25;
/// A peak ratio below this (and ≥ [`MISSED_BELOW`]) is an attenuated highlight.
pub const ATTENUATED_BELOW: f64 = 0.75;
/// A peak ratio above this overshoots: the highlight is distorted.
pub const OVERSHOOT_ABOVE: f64 = 1.25;
/// An extent overlap below this (with the peak reproduced) is a distorted highlight.
pub const OVERLAP_AT_LEAST: f64 = 0.5;
/// A test pixel outside a region widens its extent only where the reference there is
/// below τ by more than this fraction of τ: where the reference is just under τ, the two
/// agree within noise (a dip between two highlights the test bridges, another region's
/// own pixels) and the shape has not changed.
pub const EXTENT_BAND: f64 = 0.25;

/// What the test did with a reference highlight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// The peak ratio is below 0.25: the test shows almost nothing at the peak.
    Missed,
    /// The peak ratio is in 0.25..0.75: the peak is visibly dimmer.
    Attenuated,
    /// The peak is reproduced (ratio 0.75..1.25) but the extent is not (overlap < 0.5),
    /// or the peak overshoots (ratio > 1.25).
    Distorted,
    /// Peak ratio in 0.75..=1.25 and overlap ≥ 0.5: peak and extent reproduced.
    Captured,
}

impl Verdict {
    /// The verdict for a peak ratio and an extent overlap (see [`Region`]).
    pub fn of(peak_ratio: f64, overlap: f64) -> Verdict {
        if peak_ratio < MISSED_BELOW {
            Verdict::Missed
        } else if peak_ratio < ATTENUATED_BELOW {
            Verdict::Attenuated
        } else if peak_ratio > OVERSHOOT_ABOVE || overlap < OVERLAP_AT_LEAST {
            Verdict::Distorted
        } else {
            Verdict::Captured
        }
    }
}

/// One connected highlight region.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// 1-based id, in row-major order of each region's first pixel.
    pub id: u32,
    /// Bounding box [x_min, y_min, x_max, y_max], inclusive pixel coordinates.
    pub bbox: [u32; 4],
    /// Mean of the region's pixel centres, [x, y] in pixels.
    pub centroid: [f64; 2],
    /// Number of pixels.
    pub area: u64,
    /// Largest reference specular factor in the region.
    pub reference_peak: f64,
    /// Pixel [x, y] of `reference_peak`.
    pub reference_peak_at: [u32; 2],
    /// The test's specular factor at `reference_peak_at`.
    pub test_at_reference_peak: f64,
    /// Largest test specular factor in the region.
    pub test_peak: f64,
    /// `test_at_reference_peak / reference_peak`: how much of the peak the test shows where
    /// the reference has it. Null for spurious regions.
    pub peak_ratio: Option<f64>,
    /// Extent overlap: the intersection over union of the region and the test's highlight
    /// there, the test thresholded at τ · clamp(peak_ratio, 0.25, 4) (its pixels
    /// 8-connected to the region), so a test that is the reference scaled by any factor
    /// overlaps fully and only a change of shape lowers it. The test's pixels outside the
    /// region count only where the reference is below (1 − [`EXTENT_BAND`]) · τ. Null for
    /// spurious regions.
    pub overlap: Option<f64>,
    /// Σ test specular / Σ reference specular over the region (the energy ratio, reported
    /// but not part of the verdict); null where the reference has no specular there
    /// (possible only for spurious regions).
    pub energy_ratio: Option<f64>,
    /// Largest max-channel colour error inside the region.
    pub max_error: f64,
    /// missed, attenuated, distorted or captured; null for spurious regions.
    pub verdict: Option<Verdict>,
}

/// Highlights of the reference and of the test, compared.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Highlights {
    /// τ: a pixel is highlighted where its specular factor is ≥ τ.
    pub threshold: f64,
    /// The reference's highlight regions: 8-connected components of covered pixels with
    /// reference specular ≥ τ.
    pub regions: Vec<Region>,
    /// The test's highlight regions (test specular ≥ τ, 8-connected) that touch no
    /// reference highlight pixel and have a pixel where the reference is below
    /// (1 − [`EXTENT_BAND`]) · τ: highlights Gouraud made up, e.g. a vertex highlight
    /// smeared across its triangles. Their `verdict` is null.
    pub spurious: Vec<Region>,
    /// The largest max-channel colour error inside any reference highlight region (0 when
    /// there is none): what the budget's `highlight_max` bounds.
    pub max_error: f64,
    /// Regions per verdict.
    pub totals: Totals,
}

/// Regions per verdict.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Totals {
    /// Reference highlights the test missed.
    pub missed: u32,
    /// Reference highlights the test attenuated.
    pub attenuated: u32,
    /// Reference highlights whose peak the test reproduced but not their extent.
    pub distorted: u32,
    /// Reference highlights the test captured.
    pub captured: u32,
    /// Test highlights the reference does not have.
    pub spurious: u32,
}

impl Highlights {
    /// The largest error and the verdict totals over these highlights and, where the scene
    /// has other lights, their lit pools: what the budget judges.
    pub fn with_pools(&self, pools: Option<&Highlights>) -> (f64, Totals) {
        let Some(p) = pools else { return (self.max_error, self.totals.clone()) };
        let (a, b) = (&self.totals, &p.totals);
        let totals = Totals {
            missed: a.missed + b.missed,
            attenuated: a.attenuated + b.attenuated,
            distorted: a.distorted + b.distorted,
            captured: a.captured + b.captured,
            spurious: a.spurious + b.spurious,
        };
        (self.max_error.max(p.max_error), totals)
    }
}

/// Highlight regions and the label image they came from (0 = none, else region id).
pub struct HighlightAnalysis {
    /// The comparison.
    pub highlights: Highlights,
    /// Reference region id per pixel, 0 outside every region.
    pub reference_labels: Vec<u32>,
    /// Spurious region id per pixel, 0 outside every spurious region.
    pub spurious_labels: Vec<u32>,
}

/// Labels the 8-connected components of `mask`, 1-based in row-major order of first pixel.
/// Only the box around the set pixels is labelled (the labeller takes about 21 bytes a
/// pixel): outside it every pixel is unset, so the components and their order are those of
/// the whole image.
fn label(mask: &[bool], width: u32) -> Vec<u32> {
    let mut labels = vec![0u32; mask.len()];
    let rows: Vec<bool> = mask.chunks(width.max(1) as usize).map(|row| row.contains(&true)).collect();
    let (Some(top), Some(bottom)) = (rows.iter().position(|&r| r), rows.iter().rposition(|&r| r)) else {
        return labels;
    };
    let (mut left, mut right) = (width as usize, 0);
    for row in mask.chunks(width as usize).take(bottom + 1).skip(top) {
        if let (Some(a), Some(b)) = (row.iter().position(|&m| m), row.iter().rposition(|&m| m)) {
            (left, right) = (left.min(a), right.max(b));
        }
    }
    let (box_width, box_height) = ((right - left + 1) as u32, (bottom - top + 1) as u32);
    let at = |x: u32, y: u32| (top + y as usize) * width as usize + left + x as usize;
    // One unset row below: the labeller sizes its forest by pixel count and a label may not
    // reach it (a box of set pixels alone would).
    let image =
        GrayImage::from_fn(box_width, box_height + 1, |x, y| Luma([u8::from(y < box_height && mask[at(x, y)])]));
    let boxed = connected_components(&image, Connectivity::Eight, Luma([0u8]));
    for (y, row) in boxed.rows().take(box_height as usize).enumerate() {
        let start = at(0, y as u32);
        labels[start..start + box_width as usize].iter_mut().zip(row).for_each(|(l, p)| *l = p[0]);
    }
    labels
}

/// The per-pixel inputs of an analysis.
struct Inputs<'a> {
    reference: &'a [f32],
    test: &'a [f32],
    covered: &'a [bool],
    error: &'a [f32],
    width: u32,
    height: u32,
    threshold: f64,
}

/// Builds one region per label: of the reference's highlights (with verdicts) or of the
/// spurious ones.
fn regions(labels: &[u32], inputs: &Inputs, of_reference: bool) -> Vec<Region> {
    let count = labels.iter().copied().max().unwrap_or(0) as usize;
    let mut out: Vec<Region> = (1..=count as u32)
        .map(|id| Region {
            id,
            bbox: [u32::MAX, u32::MAX, 0, 0],
            centroid: [0.0, 0.0],
            area: 0,
            reference_peak: f64::NEG_INFINITY,
            reference_peak_at: [0, 0],
            test_at_reference_peak: 0.0,
            test_peak: f64::NEG_INFINITY,
            peak_ratio: None,
            overlap: None,
            energy_ratio: None,
            max_error: 0.0,
            verdict: None,
        })
        .collect();
    let mut sums = vec![(0f64, 0f64); count];
    let width = inputs.width;
    for (i, &id) in labels.iter().enumerate() {
        if id == 0 {
            continue;
        }
        let (x, y) = ((i as u32) % width, (i as u32) / width);
        let region = &mut out[id as usize - 1];
        let (reference, test) = (f64::from(inputs.reference[i]), f64::from(inputs.test[i]));
        region.bbox = [region.bbox[0].min(x), region.bbox[1].min(y), region.bbox[2].max(x), region.bbox[3].max(y)];
        region.centroid[0] += f64::from(x) + 0.5;
        region.centroid[1] += f64::from(y) + 0.5;
        region.area += 1;
        if reference > region.reference_peak {
            region.reference_peak = reference;
            region.reference_peak_at = [x, y];
            region.test_at_reference_peak = test;
        }
        region.test_peak = region.test_peak.max(test);
        region.max_error = region.max_error.max(f64::from(inputs.error[i]));
        sums[id as usize - 1].0 += test;
        sums[id as usize - 1].1 += reference;
    }
    for (region, (test, reference)) in out.iter_mut().zip(sums) {
        let area = region.area as f64;
        region.centroid = [region.centroid[0] / area, region.centroid[1] / area];
        region.energy_ratio = (reference > 0.0).then(|| test / reference);
    }
    if of_reference {
        let overlaps = overlaps(labels, &out, inputs);
        for (region, overlap) in out.iter_mut().zip(overlaps) {
            let ratio = region.test_at_reference_peak / region.reference_peak;
            region.peak_ratio = Some(ratio);
            region.overlap = Some(overlap);
            region.verdict = Some(Verdict::of(ratio, overlap));
        }
    }
    out
}

/// Each reference region's extent overlap (see [`Region::overlap`]): the test's pixels at
/// or above the region's level, flood-filled (8-connected, covered pixels) from those
/// inside the region, against the region's own pixels; of the filled pixels outside it,
/// only those where the reference is clearly below τ count.
fn overlaps(labels: &[u32], regions: &[Region], inputs: &Inputs) -> Vec<f64> {
    let (w, h) = (inputs.width as i64, inputs.height as i64);
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); regions.len()];
    for (i, &id) in labels.iter().enumerate() {
        if id != 0 {
            members[id as usize - 1].push(i as u32);
        }
    }
    // Which region's fill last visited a pixel: one array serves every fill.
    let mut visited = vec![0u32; labels.len()];
    let mut stack = Vec::new();
    regions
        .iter()
        .zip(&members)
        .map(|(region, pixels)| {
            let threshold = inputs.threshold_for(region);
            let widens = inputs.clearly_below();
            let id = region.id;
            let (mut test_area, mut both) = (0u64, 0u64);
            for &i in pixels {
                if inputs.test[i as usize] >= threshold && visited[i as usize] != id {
                    visited[i as usize] = id;
                    stack.push(i);
                }
            }
            while let Some(i) = stack.pop() {
                let inside = labels[i as usize] == id;
                test_area += u64::from(inside || inputs.reference[i as usize] < widens);
                both += u64::from(inside);
                let (x, y) = (i64::from(i) % w, i64::from(i) / w);
                for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx >= w || ny >= h {
                        continue;
                    }
                    let j = (ny * w + nx) as usize;
                    if visited[j] != id && inputs.covered[j] && inputs.test[j] >= threshold {
                        visited[j] = id;
                        stack.push(j as u32);
                    }
                }
            }
            both as f64 / (region.area + test_area - both) as f64
        })
        .collect()
}

impl Inputs<'_> {
    /// (1 − [`EXTENT_BAND`]) · τ: a reference below it is clearly not highlighted.
    fn clearly_below(&self) -> f32 {
        ((1.0 - EXTENT_BAND) * self.threshold) as f32
    }

    /// τ · clamp(peak ratio, 0.25, 4), as f32 like the factors it is compared with.
    fn threshold_for(&self, region: &Region) -> f32 {
        (self.threshold * (region.test_at_reference_peak / region.reference_peak).clamp(0.25, 4.0)) as f32
    }
}

/// Compares highlights. `reference` and `test` are per-pixel specular factors, `covered`
/// the pixels the object covers in both, `error` the per-pixel max-channel colour error.
pub fn analyze(
    reference: &[f32],
    test: &[f32],
    covered: &[bool],
    error: &[f32],
    width: u32,
    height: u32,
    threshold: f64,
) -> HighlightAnalysis {
    let tau = threshold as f32;
    let inputs = Inputs { reference, test, covered, error, width, height, threshold };
    let reference_mask: Vec<bool> = reference.iter().zip(covered).map(|(&s, &c)| c && s >= tau).collect();
    let reference_labels = label(&reference_mask, width);
    let regions_found = regions(&reference_labels, &inputs, true);

    let test_mask: Vec<bool> = test.iter().zip(covered).map(|(&s, &c)| c && s >= tau).collect();
    let test_labels = label(&test_mask, width);
    let test_regions = test_labels.iter().copied().max().unwrap_or(0) as usize;
    let mut touches_reference = vec![false; test_regions + 1];
    // A region the reference lacks only where it is just under τ is noise at the
    // threshold, not a highlight made up (as for the extent, [`EXTENT_BAND`]).
    let mut clearly_lacking = vec![false; test_regions + 1];
    let widens = inputs.clearly_below();
    for ((id, &in_reference), &r) in test_labels.iter().zip(&reference_mask).zip(reference) {
        touches_reference[*id as usize] |= in_reference;
        clearly_lacking[*id as usize] |= r < widens;
    }
    // Renumber the spurious ones 1.. so their ids are dense.
    let mut renumber = vec![0u32; test_regions + 1];
    let mut next = 0;
    for id in 1..=test_regions {
        if !touches_reference[id] && clearly_lacking[id] {
            next += 1;
            renumber[id] = next;
        }
    }
    let spurious_labels: Vec<u32> = test_labels.iter().map(|&id| renumber[id as usize]).collect();
    let spurious = regions(&spurious_labels, &inputs, false);
    let count = |v: Verdict| regions_found.iter().filter(|r| r.verdict == Some(v)).count() as u32;
    let totals = Totals {
        missed: count(Verdict::Missed),
        attenuated: count(Verdict::Attenuated),
        distorted: count(Verdict::Distorted),
        captured: count(Verdict::Captured),
        spurious: spurious.len() as u32,
    };
    let max_error = regions_found.iter().map(|r| r.max_error).fold(0.0, f64::max);
    HighlightAnalysis {
        highlights: Highlights { threshold, regions: regions_found, spurious, max_error, totals },
        reference_labels,
        spurious_labels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_highlights_and_the_pools_add_verdict_by_verdict_and_keep_the_larger_error() {
        let of = |max_error: f64, t: [u32; 5]| Highlights {
            threshold: 0.5,
            regions: Vec::new(),
            spurious: Vec::new(),
            max_error,
            totals: Totals { missed: t[0], attenuated: t[1], distorted: t[2], captured: t[3], spurious: t[4] },
        };
        let (highlights, pools) = (of(0.25, [1, 2, 3, 4, 5]), of(0.5, [10, 20, 30, 40, 50]));
        let both = Totals { missed: 11, attenuated: 22, distorted: 33, captured: 44, spurious: 55 };
        assert_eq!(highlights.with_pools(Some(&pools)), (0.5, both.clone()));
        assert_eq!(pools.with_pools(Some(&highlights)), (0.5, both));
        assert_eq!(highlights.with_pools(None), (0.25, highlights.totals.clone()));
    }

    /// The labeller on the whole image (and one unset row below it: imageproc 0.27 panics
    /// on an image whose every pixel is set), rows of the image alone.
    fn whole_image_labels(mask: &[bool], width: u32, height: u32) -> Vec<u32> {
        let set = |x: u32, y: u32| y < height && mask[(y * width + x) as usize];
        let image = GrayImage::from_fn(width, height + 1, |x, y| Luma([u8::from(set(x, y))]));
        let mut labels = connected_components(&image, Connectivity::Eight, Luma([0u8])).into_raw();
        labels.truncate((width * height) as usize);
        labels
    }

    #[test]
    fn labelling_the_box_around_the_set_pixels_gives_the_whole_images_labels() {
        let mut state = 0x9e37_79b9_u32;
        let mut random = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state
        };
        for (width, height) in [(1, 1), (1, 7), (9, 1), (5, 4), (23, 17)] {
            let n = (width * height) as usize;
            // Nothing set, everything set (the box is the image), one pixel in each corner,
            // and random masks of several densities, some touching the edges.
            let mut masks = vec![vec![false; n], vec![true; n]];
            for corner in [0, width as usize - 1, n - width as usize, n - 1] {
                let mut mask = vec![false; n];
                mask[corner] = true;
                masks.push(mask);
            }
            for density in [2, 4, 8] {
                masks.push((0..n).map(|_| random() % density == 0).collect());
            }
            assert_eq!(label(&vec![true; n], width), vec![1; n], "{width}×{height}: one region");
            for mask in masks {
                assert_eq!(label(&mask, width), whole_image_labels(&mask, width, height), "{width}×{height}: {mask:?}");
            }
        }
    }
}
