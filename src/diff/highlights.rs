//! Specular highlights of the reference and what the test made of each: captured,
//! attenuated or missed, plus highlights only the test has (spurious).

use image::{GrayImage, Luma};
use imageproc::region_labelling::{connected_components, Connectivity};
use serde::{Deserialize, Serialize};

/// Captured energy below this is a missed highlight.
pub const MISSED_BELOW: f64 = 0.25;
/// Captured energy below this (and ≥ [`MISSED_BELOW`]) is an attenuated highlight.
pub const ATTENUATED_BELOW: f64 = 0.75;

/// What the test did with a reference highlight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Captured energy < 0.25.
    Missed,
    /// 0.25 ≤ captured energy < 0.75.
    Attenuated,
    /// Captured energy ≥ 0.75.
    Captured,
}

impl Verdict {
    /// The verdict for a captured-energy ratio.
    pub fn of(captured: f64) -> Verdict {
        if captured < MISSED_BELOW {
            Verdict::Missed
        } else if captured < ATTENUATED_BELOW {
            Verdict::Attenuated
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
    /// Σ test specular / Σ reference specular over the region; null where the reference
    /// has no specular at all there (possible only for spurious regions).
    pub captured: Option<f64>,
    /// missed (< 0.25), attenuated (< 0.75) or captured; null for spurious regions.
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
    /// reference highlight pixel: highlights Gouraud made up, e.g. a vertex highlight
    /// smeared across its triangles. Their `verdict` is null.
    pub spurious: Vec<Region>,
    /// Regions per verdict.
    pub totals: Totals,
}

/// Regions per verdict.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Totals {
    /// Reference highlights the test missed.
    pub missed: u32,
    /// Reference highlights the test attenuated.
    pub attenuated: u32,
    /// Reference highlights the test captured.
    pub captured: u32,
    /// Test highlights the reference does not have.
    pub spurious: u32,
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
fn label(mask: &[bool], width: u32, height: u32) -> Vec<u32> {
    let image = GrayImage::from_fn(width, height, |x, y| Luma([u8::from(mask[(y * width + x) as usize])]));
    connected_components(&image, Connectivity::Eight, Luma([0u8])).into_raw()
}

/// Builds one region per label from the per-pixel `primary` (whose peak locates the region)
/// and `other` specular factors; `captured` = Σ numerator / Σ denominator.
fn regions(labels: &[u32], width: u32, primary: &[f32], other: &[f32], primary_is_reference: bool) -> Vec<Region> {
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
            captured: None,
            verdict: None,
        })
        .collect();
    let mut sums = vec![(0f64, 0f64); count];
    for (i, &id) in labels.iter().enumerate() {
        if id == 0 {
            continue;
        }
        let (x, y) = ((i as u32) % width, (i as u32) / width);
        let region = &mut out[id as usize - 1];
        let (reference, test) = if primary_is_reference {
            (f64::from(primary[i]), f64::from(other[i]))
        } else {
            (f64::from(other[i]), f64::from(primary[i]))
        };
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
        sums[id as usize - 1].0 += test;
        sums[id as usize - 1].1 += reference;
    }
    for (region, (test, reference)) in out.iter_mut().zip(sums) {
        let area = region.area as f64;
        region.centroid = [region.centroid[0] / area, region.centroid[1] / area];
        region.captured = (reference > 0.0).then(|| test / reference);
        if primary_is_reference {
            region.verdict = region.captured.map(Verdict::of);
        }
    }
    out
}

/// Compares highlights. `reference` and `test` are per-pixel specular factors, `covered`
/// the pixels the object covers in both.
pub fn analyze(
    reference: &[f32],
    test: &[f32],
    covered: &[bool],
    width: u32,
    height: u32,
    threshold: f64,
) -> HighlightAnalysis {
    let tau = threshold as f32;
    let reference_mask: Vec<bool> = reference.iter().zip(covered).map(|(&s, &c)| c && s >= tau).collect();
    let reference_labels = label(&reference_mask, width, height);
    let regions_found = regions(&reference_labels, width, reference, test, true);

    let test_mask: Vec<bool> = test.iter().zip(covered).map(|(&s, &c)| c && s >= tau).collect();
    let test_labels = label(&test_mask, width, height);
    let test_regions = test_labels.iter().copied().max().unwrap_or(0) as usize;
    let mut touches_reference = vec![false; test_regions + 1];
    for (id, &in_reference) in test_labels.iter().zip(&reference_mask) {
        touches_reference[*id as usize] |= in_reference;
    }
    // Renumber the spurious ones 1.. so their ids are dense.
    let mut renumber = vec![0u32; test_regions + 1];
    let mut next = 0;
    for id in 1..=test_regions {
        if !touches_reference[id] {
            next += 1;
            renumber[id] = next;
        }
    }
    let spurious_labels: Vec<u32> = test_labels.iter().map(|&id| renumber[id as usize]).collect();
    let spurious = regions(&spurious_labels, width, test, reference, false);
    let count = |v: Verdict| regions_found.iter().filter(|r| r.verdict == Some(v)).count() as u32;
    let totals = Totals {
        missed: count(Verdict::Missed),
        attenuated: count(Verdict::Attenuated),
        captured: count(Verdict::Captured),
        spurious: spurious.len() as u32,
    };
    HighlightAnalysis {
        highlights: Highlights { threshold, regions: regions_found, spurious, totals },
        reference_labels,
        spurious_labels,
    }
}
