//! Every verdict threshold and every budget criterion on both sides of its limit, on
//! closed-form images: a threshold moved (0.75 → 0.55) or an inequality turned (`<` for
//! `≤`) fails here. The limits are the documented numbers (docs/report-format.md), written
//! out, not read from the code under test.

use shading_study::{
    diff, diff::Compared, diff::Region, diff::Verdict, diff::ATTENUATED_BELOW, diff::MISSED_BELOW,
    diff::OVERLAP_AT_LEAST, diff::OVERSHOOT_ABOVE, study::failures, Budget, DiffOptions, Frame, Measured, Metric,
};

const SIDE: u32 = 97;
const SIGMA: f64 = 6.0;
/// τ, the default highlight threshold.
const TAU: f32 = 0.1;

/// A covered frame whose specular factor is `specular(x, y)` and whose colour follows it.
fn frame(width: u32, height: u32, specular: impl Fn(u32, u32) -> f32) -> Frame {
    let n = (width * height) as usize;
    let mut f = Frame { width, height, color: vec![[0.1, 0.1, 0.1, 1.0]; n], terms: Some(vec![[0.0; 4]; n]) };
    for y in 0..height {
        for x in 0..width {
            let (i, s) = (f.index(x, y), specular(x, y));
            f.terms.as_mut().unwrap()[i] = [0.0, s, 0.0, 0.0];
            f.color[i] = [0.1 + 0.7 * s, 0.1 + 0.7 * s, 0.1 + 0.7 * s, 1.0];
        }
    }
    f
}

/// exp(−r² / 2σ²) · peak around the frame's centre pixel.
fn gaussian(peak: f64, sigma: f64) -> impl Fn(u32, u32) -> f32 {
    move |x, y| {
        let c = f64::from(SIDE / 2);
        let r2 = (f64::from(x) - c).powi(2) + (f64::from(y) - c).powi(2);
        (peak * (-r2 / (2.0 * sigma * sigma)).exp()) as f32
    }
}

/// The one reference highlight (a unit Gaussian of width σ) as the test makes it.
fn region(test: impl Fn(u32, u32) -> f32) -> Region {
    let reference = frame(SIDE, SIDE, gaussian(1.0, SIGMA));
    let test = frame(SIDE, SIDE, test);
    let d = diff(&reference, &test, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
    let h = d.highlights.unwrap().highlights;
    assert_eq!(h.regions.len(), 1, "one reference highlight");
    h.regions[0].clone()
}

#[test]
fn the_thresholds_are_the_documented_numbers() {
    assert_eq!((MISSED_BELOW, ATTENUATED_BELOW, OVERSHOOT_ABOVE, OVERLAP_AT_LEAST), (0.25, 0.75, 1.25, 0.5));
}

#[test]
fn each_peak_ratio_threshold_holds_on_both_sides() {
    // The test is the reference scaled by ρ: its extent, compared at ρ·τ, matches, so only
    // the peak ratio decides. Below, at and above each limit (0.25, 0.75 and 1.25 are exact
    // in f32, so "at" is exactly at).
    let cases = [
        (0.248, Verdict::Missed),
        (0.25, Verdict::Attenuated),
        (0.252, Verdict::Attenuated),
        (0.748, Verdict::Attenuated),
        (0.75, Verdict::Captured),
        (0.752, Verdict::Captured),
        (1.248, Verdict::Captured),
        (1.25, Verdict::Captured),
        (1.252, Verdict::Distorted),
    ];
    for (peak, expected) in cases {
        let r = region(gaussian(peak, SIGMA));
        let ratio = r.peak_ratio.unwrap();
        assert!((ratio - peak).abs() < 1e-6, "peak {peak}: ratio {ratio}");
        assert!(r.overlap.unwrap() > 0.95, "peak {peak}: a scaled copy keeps its extent, overlap {:?}", r.overlap);
        assert_eq!(r.verdict, Some(expected), "peak ratio {peak}");
    }
}

/// Pixels of the frame where `specular` is at or above `level` (as the analysis compares,
/// in f32).
fn area_at(specular: impl Fn(u32, u32) -> f32, level: f32) -> u64 {
    (0..SIDE * SIDE).filter(|i| specular(i % SIDE, i / SIDE) >= level).count() as u64
}

#[test]
fn the_extent_overlap_threshold_holds_on_both_sides() {
    // The peak kept, the width grown from σ: the test's highlight is a wider disc holding the
    // reference's, so the overlap is |reference region| / (|reference region| + the test's
    // pixels where the reference is below 0.75 τ), counted here on the pixel grid. In the
    // continuum the reference is ≥ 0.75 τ out to r²/r₀² = ln(1/0.075) / ln(1/0.1) = 1.125
    // of its region's, so the overlap 1 / (1 + s² − 1.125) crosses 1/2 at s² = 2.125:
    // σ' ≈ 1.458 σ = 8.75.
    let reference = gaussian(1.0, SIGMA);
    let reference_area = area_at(&reference, TAU);
    let (mut below, mut above) = (0.0f64, 1.0f64);
    for k in 0..=50 {
        let sigma = 8.0 + 0.02 * f64::from(k);
        let test = gaussian(1.0, sigma);
        let widening = (0..SIDE * SIDE)
            .filter(|i| test(i % SIDE, i / SIDE) >= TAU && reference(i % SIDE, i / SIDE) < 0.075)
            .count();
        let overlap = reference_area as f64 / (reference_area + widening as u64) as f64;
        let r = region(gaussian(1.0, sigma));
        assert_eq!(r.overlap, Some(overlap), "σ' = {sigma}: the grid's overlap");
        let expected = if overlap >= 0.5 { Verdict::Captured } else { Verdict::Distorted };
        assert_eq!(r.verdict, Some(expected), "σ' = {sigma}, overlap {overlap}");
        if overlap < 0.5 {
            below = below.max(overlap);
        } else {
            above = above.min(overlap);
        }
    }
    assert!(below > 0.49 && above < 0.51, "the sweep straddles 1/2 closely: {below} and {above}");
    // Exactly at the limit the extent counts as reproduced.
    assert_eq!(Verdict::of(1.0, 0.5), Verdict::Captured);
    assert_eq!(Verdict::of(1.0, 0.5 - 1e-12), Verdict::Distorted);
}

/// A budget that lets everything through but `criterion`, held to `limit`.
fn only(criterion: Metric, limit: f64) -> Budget {
    let mut b = Budget {
        p99: 1.0,
        highlight_max: 1.0,
        missed: 100,
        attenuated: 100,
        distorted: 100,
        spurious: 100,
        coverage_mismatch: 1.0,
        flip_mean: None,
        flip_p99: None,
    };
    match criterion {
        Metric::P99 => b.p99 = limit,
        Metric::HighlightMax => b.highlight_max = limit,
        Metric::Missed => b.missed = limit as u32,
        Metric::Attenuated => b.attenuated = limit as u32,
        Metric::Distorted => b.distorted = limit as u32,
        Metric::Spurious => b.spurious = limit as u32,
        Metric::CoverageMismatch => b.coverage_mismatch = limit,
        Metric::FlipMean => b.flip_mean = Some(limit),
        Metric::FlipP99 => b.flip_p99 = Some(limit),
        other => panic!("{other} is not a budget criterion"),
    }
    b
}

fn measured(reference: &Frame, test: &Frame) -> Measured {
    let options = DiffOptions { flip: false, compared: Compared::Both, ..Default::default() };
    Measured::of(&diff(reference, test, &options, None).unwrap())
}

/// Asserts that `at` meets `budget` and `over` breaks exactly `criterion`, by `excess`.
fn at_and_over(criterion: Metric, budget: &Budget, at: &Measured, over: &Measured, excess: f64) {
    assert!(failures(at, budget).is_empty(), "{criterion} at its limit: {:?}", failures(at, budget));
    let f = failures(over, budget);
    assert_eq!(f.len(), 1, "{criterion} over its limit: {f:?}");
    assert_eq!(f[0].criterion, criterion);
    assert_eq!((f[0].excess, f[0].value - f[0].limit), (excess, excess), "{criterion}");
}

/// A flat grey frame, `uncovered` pixels (row-major from the first) left uncovered.
fn flat(width: u32, height: u32, v: f32, uncovered: usize) -> Frame {
    let mut color = vec![[v, v, v, 1.0]; (width * height) as usize];
    color.iter_mut().take(uncovered).for_each(|c| *c = [0.0; 4]);
    Frame { width, height, color, terms: None }
}

#[test]
fn p99_and_coverage_mismatch_hold_at_their_limits_and_break_just_over() {
    // Every pixel off by 0.25, then by 0.25 + 2⁻¹⁰ (both exact in f32): p99 is that error.
    let reference = flat(16, 16, 0.25, 0);
    let step = 2f64.powi(-10);
    let (at, over) =
        (measured(&reference, &flat(16, 16, 0.5, 0)), measured(&reference, &flat(16, 16, 0.5 + step as f32, 0)));
    at_and_over(Metric::P99, &only(Metric::P99, 0.25), &at, &over, step);
    // 4 and 5 of the reference's 256 covered pixels uncovered in the test: 1/64 and 5/256.
    let reference = flat(16, 16, 0.5, 0);
    let (at, over) = (measured(&reference, &flat(16, 16, 0.5, 4)), measured(&reference, &flat(16, 16, 0.5, 5)));
    assert_eq!(at.coverage_mismatch, 1.0 / 64.0);
    at_and_over(Metric::CoverageMismatch, &only(Metric::CoverageMismatch, 1.0 / 64.0), &at, &over, 1.0 / 256.0);
}

/// 5×5 highlights of the given specular factors side by side, 10 pixels apart.
fn squares(specular: &[f32]) -> Frame {
    let specular = specular.to_vec();
    frame(10 * specular.len() as u32 + 4, 12, move |x, y| {
        let k = (x / 10) as usize;
        let inside = (2..7).contains(&(x % 10)) && (3..8).contains(&y);
        if inside && k < specular.len() {
            specular[k]
        } else {
            0.0
        }
    })
}

#[test]
fn highlight_error_holds_at_its_limit_and_breaks_just_over() {
    // The test's colour is off by e inside the highlight only, its specular factor equal:
    // the highlight error is e (0.25 and 0.25 + 2⁻¹⁰, exact in f32).
    let reference = squares(&[0.8]);
    let shifted = |e: f32| {
        let mut test = reference.clone();
        let terms = test.terms.clone().unwrap();
        for (c, t) in test.color.iter_mut().zip(&terms) {
            if t[1] > 0.0 {
                *c = [c[0] + e, c[1] + e, c[2] + e, 1.0];
            }
        }
        test
    };
    let step = 2f64.powi(-10);
    let (at, over) = (measured(&reference, &shifted(0.25)), measured(&reference, &shifted(0.25 + step as f32)));
    assert_eq!((at.highlight_max, at.highlights.captured), (0.25, 1));
    at_and_over(Metric::HighlightMax, &only(Metric::HighlightMax, 0.25), &at, &over, step);
}

#[test]
fn each_highlight_count_holds_at_its_limit_and_breaks_one_over() {
    // Against two reference highlights of 0.8: dropped (missed), halved (peak ratio 0.5,
    // attenuated), doubled (1.6 > 1.25: distorted); and extra highlights only the test has.
    // Four squares' width for every frame; the reference's last two are empty.
    let reference = squares(&[0.8, 0.8, 0.0, 0.0]);
    let cases = [
        (Metric::Missed, [0.0, 0.8, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]),
        (Metric::Attenuated, [0.4, 0.8, 0.0, 0.0], [0.4, 0.4, 0.0, 0.0]),
        (Metric::Distorted, [1.6, 0.8, 0.0, 0.0], [1.6, 1.6, 0.0, 0.0]),
        (Metric::Spurious, [0.8, 0.8, 0.8, 0.0], [0.8, 0.8, 0.8, 0.8]),
    ];
    for (criterion, one, two) in cases {
        let (at, over) = (measured(&reference, &squares(&one)), measured(&reference, &squares(&two)));
        let count = |m: &Measured| match criterion {
            Metric::Missed => m.highlights.missed,
            Metric::Attenuated => m.highlights.attenuated,
            Metric::Distorted => m.highlights.distorted,
            _ => m.highlights.spurious,
        };
        assert_eq!((count(&at), count(&over)), (1, 2), "{criterion}");
        at_and_over(criterion, &only(criterion, 1.0), &at, &over, 1.0);
    }
}

/// The overlap of a one-pixel reference highlight at `start` (in a 17 × 17 frame) whose
/// test keeps it and runs on for 3 pixels toward `(dx, dy)`.
fn ray_overlap(start: (i32, i32), (dx, dy): (i32, i32)) -> Option<f64> {
    let reference = frame(17, 17, |x, y| if (x as i32, y as i32) == start { 0.8 } else { 0.0 });
    let test = frame(17, 17, |x, y| {
        let on_ray = (0..=3).any(|k| (x as i32, y as i32) == (start.0 + k * dx, start.1 + k * dy));
        if on_ray {
            0.8
        } else {
            0.0
        }
    });
    let d = diff(&reference, &test, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
    let h = d.highlights.unwrap().highlights;
    assert_eq!((h.regions.len(), h.spurious.len()), (1, 0), "from {start:?} toward ({dx}, {dy})");
    assert_eq!(h.regions[0].verdict, Some(Verdict::Distorted), "from {start:?} toward ({dx}, {dy})");
    h.regions[0].overlap
}

#[test]
fn the_extent_follows_a_highlight_in_each_of_the_eight_directions_and_to_every_edge() {
    // Each ray is reachable only by steps in its own direction: the test's extent is 4
    // pixels, the overlap 1/4, whichever of the 8 neighbours it leaves by.
    for direction in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
        assert_eq!(ray_overlap((8, 8), direction), Some(0.25), "toward {direction:?}");
    }
    // Rays that end on the frame's first and last rows and columns.
    for (start, direction) in [((3, 8), (-1, 0)), ((8, 3), (0, -1)), ((13, 8), (1, 0)), ((8, 13), (0, 1))] {
        assert_eq!(ray_overlap(start, direction), Some(0.25), "from {start:?} to the edge");
    }
}

#[test]
fn the_extent_is_compared_at_the_level_of_the_test_peak_relative_to_the_reference_peak() {
    // A reference peaking at 0.5 and a test at 0.45 of the same shape: the peak ratio is
    // 0.9, so the test is thresholded at 0.9 τ and both regions are g ≥ 0.2 — overlap 1
    // (up to rounding on the grid). Thresholded at another level (0.45 · 0.5, say) the
    // test's region would be g ≥ 0.056 and the overlap ln 5 / ln 18 ≈ 0.56.
    let reference = frame(SIDE, SIDE, gaussian(0.5, SIGMA));
    let test = frame(SIDE, SIDE, gaussian(0.45, SIGMA));
    let d = diff(&reference, &test, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
    let r = &d.highlights.unwrap().highlights.regions[0];
    assert!((r.peak_ratio.unwrap() - 0.9).abs() < 1e-6, "{:?}", r.peak_ratio);
    assert!(r.overlap.unwrap() > 0.95, "overlap {:?}", r.overlap);
    assert_eq!(r.verdict, Some(Verdict::Captured));
}

#[test]
fn a_bridge_the_test_closes_at_the_references_own_level_is_not_a_change_of_shape() {
    // A one-pixel reference highlight at (4, 8) beside a 5 × 5 one at 10..=14, joined by a
    // dip at 5..=9 where the reference sits at 0.09 (under τ) and the test at 0.11 (over
    // it): the test's highlight floods from the small region through the dip into the big
    // one. Neither the dip (0.09 ≥ 0.75 τ) nor the other region's pixels widen the small
    // region's extent, so its overlap is 1/1; with the dip at 0.05 the five dip pixels do,
    // and it is 1/6 — distorted.
    let scene = |dip: f32| {
        let big = |x: u32, y: u32| (10..=14).contains(&x) && (6..=10).contains(&y);
        let reference = frame(17, 17, move |x, y| {
            if (x, y) == (4, 8) || big(x, y) {
                0.5
            } else if (5..=9).contains(&x) && y == 8 {
                dip
            } else {
                0.0
            }
        });
        let test = frame(17, 17, move |x, y| {
            if (x, y) == (4, 8) || big(x, y) {
                0.5
            } else if (5..=9).contains(&x) && y == 8 {
                0.11
            } else {
                0.0
            }
        });
        let d = diff(&reference, &test, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
        d.highlights.unwrap().highlights
    };
    let small = |h: &shading_study::diff::Highlights| {
        assert_eq!(h.regions.len(), 2);
        h.regions.iter().find(|r| r.area == 1).map(|r| (r.overlap, r.verdict)).expect("the one-pixel region")
    };
    assert_eq!(small(&scene(0.09)), (Some(1.0), Some(Verdict::Captured)));
    assert_eq!(small(&scene(0.05)), (Some(1.0 / 6.0), Some(Verdict::Distorted)));
}

#[test]
fn a_test_highlight_the_reference_lacks_by_a_hair_is_not_spurious() {
    // A 3 × 3 test highlight at 0.11 over a reference at `under`, nothing else: at 0.08
    // (≥ 0.75 τ) the two agree within noise at the threshold; at 0.07 it is made up.
    let spurious = |under: f32| {
        let patch = |x: u32, y: u32| (7..=9).contains(&x) && (7..=9).contains(&y);
        let reference = frame(17, 17, move |x, y| if patch(x, y) { under } else { 0.0 });
        let test = frame(17, 17, move |x, y| if patch(x, y) { 0.11 } else { 0.0 });
        let d = diff(&reference, &test, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
        d.highlights.unwrap().highlights.totals.spurious
    };
    assert_eq!(spurious(0.08), 0);
    assert_eq!(spurious(0.07), 1);
}
