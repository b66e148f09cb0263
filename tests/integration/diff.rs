//! The diff on synthetic frames with hand-computed answers (CPU only).

use std::path::Path;

use shading_study::{
    diff, diff::analyze, diff::statistics, diff::ErrorMap, diff::TermWeights, diff::Verdict, heatmap_image,
    presentation::error_color, presentation::BACKGROUND_CHECKER, to_json, DiffOptions, DiffReport, Frame,
};

/// A fully covered grey frame of value `v`, without terms.
fn flat(width: u32, height: u32, v: f32) -> Frame {
    Frame { width, height, color: vec![[v, v, v, 1.0]; (width * height) as usize], terms: None }
}

/// A `width` × `height` error map, every pixel compared, none with an error.
fn compared_without_error(width: u32, height: u32) -> ErrorMap {
    let n = (width * height) as usize;
    ErrorMap { width, height, mask: vec![true; n], max_channel: vec![0.0; n], euclidean: vec![0.0; n] }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn constant_offset_gives_exact_rmse_and_psnr() {
    // 0.25 and 0.375 are exact in f32, so every pixel's error is exactly 1/8.
    let (reference, test) = (flat(10, 6, 0.25), flat(10, 6, 0.375));
    let d = diff(&reference, &test, &DiffOptions::default(), None).unwrap();
    let s = &d.max_channel;
    assert_eq!(s.count, 60);
    assert_eq!((s.mean, s.rmse, s.max), (0.125, 0.125, 0.125));
    // By hand: 20·log10(1 / (1/8)) = 20·log10(8).
    assert!(close(s.psnr_db.unwrap(), 20.0 * 8f64.log10()));
    assert_eq!([s.p50, s.p90, s.p99, s.p999], [0.125; 4]);
    // 1/8 = 31.875 levels: above 1, 2 and 8 levels, not above 32.
    let f = &s.fraction_above;
    assert_eq!([f.level_1, f.level_2, f.level_8, f.level_32], [1.0, 1.0, 1.0, 0.0]);
    assert!(close(s.levels.rmse, 31.875));
    let l = &s.levels;
    assert_eq!([l.mean, l.rmse, l.max, l.p50, l.p90, l.p99, l.p999], [31.875; 7]);
    // The same offset on all three channels: Euclidean distance √3 / 8 (an f32 square root,
    // so within f32 rounding).
    assert!((d.euclidean.mean - 3f64.sqrt() / 8.0).abs() < 1e-7);
    assert_eq!(d.attribution, None, "plain images have no terms");
    assert!(d.highlights.is_none());
}

#[test]
fn an_error_of_exactly_k_levels_is_not_above_k_levels() {
    // An exact k/255 difference, rounded to f32, is at k levels, not above them; 1e-5 more
    // (ten times the slack that absorbs that rounding) is above.
    for k in shading_study::diff::LEVEL_THRESHOLDS {
        let at = (f64::from(k) / 255.0) as f32;
        let fractions = |v: f32| {
            let f = shading_study::diff::statistics(&[v; 8], &[true; 8], 8).fraction_above;
            [f.level_1, f.level_2, f.level_8, f.level_32]
        };
        let above = |v: f32| {
            shading_study::diff::LEVEL_THRESHOLDS.map(|t| {
                if f64::from(v) * 255.0 > f64::from(t) + 1e-3 {
                    1.0
                } else {
                    0.0
                }
            })
        };
        assert_eq!(fractions(at), above(at), "{k} levels");
        assert_eq!(fractions(at + 1e-5), above(at + 1e-5), "just above {k} levels");
        assert!(fractions(at + 1e-5).iter().sum::<f64>() > fractions(at).iter().sum::<f64>(), "{k}");
    }
}

#[test]
fn the_maximum_is_found_in_whichever_chunk_first_holds_it() {
    // 512 × 384 values: three chunks of 2^16, the first not compared at all.
    let (width, n) = (512u32, 512 * 384);
    let mask: Vec<bool> = (0..n).map(|i| i >= 1 << 16).collect();
    let at = |i: usize| Some([(i % 512) as u32, (i / 512) as u32]);
    let stats = |set: &[(usize, f32)]| {
        let mut values = vec![0.25f32; n];
        values[..1 << 16].fill(0.9); // uncompared: never the maximum
        for &(i, v) in set {
            values[i] = v;
        }
        shading_study::diff::statistics(&values, &mask, width)
    };
    // The same largest value in the second and third chunks: the first in row-major order.
    let s = stats(&[(70_000, 0.5), (100_000, 0.5), (140_000, 0.5)]);
    assert_eq!((s.max, s.max_at), (0.5, at(70_000)));
    // A larger one in the third chunk wins over the second's.
    let s = stats(&[(70_000, 0.5), (150_000, 0.75)]);
    assert_eq!((s.max, s.max_at), (0.75, at(150_000)));
    // Nothing compared: every value 0, no place for the maximum, no PSNR.
    let none = shading_study::diff::statistics(&[0.5; 4], &[false; 4], 2);
    assert_eq!((none.count, none.max, none.max_at, none.psnr_db, none.p999), (0, 0.0, None, None, 0.0));
    // Every compared value 0: the maximum is 0, at the first compared value.
    let zeros = shading_study::diff::statistics(&vec![0.0; n], &mask, width);
    assert_eq!((zeros.max, zeros.max_at, zeros.count), (0.0, at(1 << 16), n as u64 - (1 << 16)));
}

#[test]
fn identical_images_have_zero_error_and_no_psnr() {
    let d = diff(&flat(4, 4, 0.5), &flat(4, 4, 0.5), &DiffOptions::default(), None).unwrap();
    assert_eq!((d.max_channel.max, d.max_channel.psnr_db), (0.0, None));
}

#[test]
fn single_bad_pixel_sets_max_location_and_the_tail_percentiles() {
    let reference = flat(10, 10, 0.25);
    let mut test = reference.clone();
    let i = test.index(3, 7);
    test.color[i] = [0.75, 0.25, 0.25, 1.0];
    let s = diff(&reference, &test, &DiffOptions::default(), None).unwrap().max_channel;
    assert_eq!((s.max, s.max_at), (0.5, Some([3, 7])));
    // Nearest rank over 100 pixels: p50, p90, p99 are ranks 50, 90, 99 (all zero);
    // p99.9 is rank ⌈99.9⌉ = 100, the bad pixel.
    assert_eq!([s.p50, s.p90, s.p99, s.p999], [0.0, 0.0, 0.0, 0.5]);
    assert!(close(s.mean, 0.005));
    assert!(close(s.rmse, 0.05));
    assert!(close(s.psnr_db.unwrap(), 20.0 * 20f64.log10()));
    assert_eq!(s.fraction_above.level_32, 0.01);
}

#[test]
fn uncovered_pixels_are_excluded() {
    // Left half uncovered in both frames with wildly different colours; right half 1/4 off.
    let (mut reference, mut test) = (flat(8, 2, 0.5), flat(8, 2, 0.75));
    for y in 0..2 {
        for x in 0..4 {
            let i = reference.index(x, y);
            reference.color[i] = [0.0, 0.0, 0.0, 0.0];
            test.color[i] = [1.0, 1.0, 1.0, 0.0];
        }
    }
    let d = diff(&reference, &test, &DiffOptions::default(), None).unwrap();
    assert_eq!(d.max_channel.count, 8);
    assert_eq!(d.max_channel.max, 0.25);
    // A pixel covered in one frame only is compared: coverage loss is error.
    test.color[0][3] = 1.0;
    let d = diff(&reference, &test, &DiffOptions::default(), None).unwrap();
    assert_eq!((d.max_channel.count, d.max_channel.max, d.max_channel.max_at), (9, 1.0, Some([0, 0])));
}

#[test]
fn displayed_values_are_clamped_before_comparing() {
    // Both over-exposed: 1.7 and 3.0 both show as 1.
    let d = diff(&flat(2, 2, 1.7), &flat(2, 2, 3.0), &DiffOptions::default(), None).unwrap();
    assert_eq!(d.max_channel.max, 0.0);
}

/// A xorshift64 pseudo-random sequence.
fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    }
}

#[test]
fn percentiles_equal_the_nearest_rank_of_a_sorted_copy() {
    // Pseudo-random values with many repeats and a random mask, against a sort: errors up
    // to 1.5, values up to 12 (the histogram's top bucket holds everything from 2) and
    // values under 2^-50 (its first bucket).
    let mut next = xorshift(0x2545_f491_u64);
    for (n, scale) in
        [1usize, 2, 7, 100, 1000, 70_001].into_iter().flat_map(|n| [(n, 65_536.0), (n, 8_192.0), (n, 1e22)])
    {
        let values: Vec<f32> =
            (0..n).map(|_| if next().is_multiple_of(5) { 0.0 } else { (next() % 100_000) as f32 / scale }).collect();
        let mask: Vec<bool> = (0..n).map(|i| i == 0 || !next().is_multiple_of(4)).collect();
        let s = statistics(&values, &mask, 100);
        let mut sorted: Vec<f64> = values.iter().zip(&mask).filter(|(_, &m)| m).map(|(&v, _)| f64::from(v)).collect();
        sorted.sort_by(f64::total_cmp);
        let rank = |p: f64| sorted[((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1];
        assert_eq!([s.p50, s.p90, s.p99, s.p999], [rank(0.5), rank(0.9), rank(0.99), rank(0.999)], "n = {n}");
        assert_eq!(s.count as usize, sorted.len());
        assert_eq!(s.max, *sorted.last().unwrap());
    }
}

#[test]
fn error_map_matches_a_per_pixel_computation_in_f64() {
    // 301 × 223 pixels: more than one work chunk and a last block of 3 pixels; channels
    // include NaN, infinities, negatives, over-exposure and near-equal pairs.
    let (width, height) = (301u32, 223u32);
    let n = (width * height) as usize;
    let mut next = xorshift(0x9e37_79b9_u64);
    let special = [f32::NAN, f32::INFINITY, -f32::INFINITY, -0.5, 1.5, 0.0, 1.0, 1e-20];
    let channel = |next: &mut dyn FnMut() -> u64| match next() % 10 {
        0 => special[(next() % 8) as usize],
        _ => (next() % 1_000_000) as f32 / 1_000_000.0,
    };
    let mut reference = Frame { width, height, color: vec![[0.0; 4]; n], terms: None };
    let mut test = reference.clone();
    for i in 0..n {
        for c in 0..3 {
            reference.color[i][c] = channel(&mut next);
            // Mostly near the reference, as a render pair is.
            test.color[i][c] = if next().is_multiple_of(3) { channel(&mut next) } else { reference.color[i][c] + 1e-4 };
        }
        reference.color[i][3] = !next().is_multiple_of(4) as u32 as f32;
        test.color[i][3] = !next().is_multiple_of(4) as u32 as f32;
    }
    let (map, max_stats, euclidean_stats) = ErrorMap::with_statistics(&reference, &test).unwrap();
    let shown = |v: f32| if v.is_nan() { 0.0 } else { f64::from(v).clamp(0.0, 1.0) };
    let (mut sum, mut sum_sq, mut count) = (0f64, 0f64, 0u64);
    for i in 0..n {
        let on = reference.color[i][3] > 0.5 || test.color[i][3] > 0.5;
        assert_eq!(map.mask[i], on, "pixel {i}");
        let d: Vec<f64> = (0..3)
            .map(|c| (shown(test.color[i][c]) - shown(reference.color[i][c])).abs())
            .map(|d| if on && d >= 1e-15 { d } else { 0.0 })
            .collect();
        let largest = d.iter().copied().fold(0.0, f64::max);
        let distance = d.iter().map(|d| d * d).sum::<f64>().sqrt();
        assert!((f64::from(map.max_channel[i]) - largest).abs() <= 1e-7 * largest.max(1e-30), "pixel {i}");
        assert!((f64::from(map.euclidean[i]) - distance).abs() <= 1e-6 * distance.max(1e-30), "pixel {i}");
        if on {
            count += 1;
            sum += largest;
            sum_sq += largest * largest;
        }
    }
    assert_eq!(max_stats.count, count);
    assert!((max_stats.mean - sum / count as f64).abs() < 1e-9);
    assert!((max_stats.rmse - (sum_sq / count as f64).sqrt()).abs() < 1e-9);
    // The fused kernel's statistics are those of its own map, percentiles exactly.
    assert_eq!(max_stats, statistics(&map.max_channel, &map.mask, width));
    assert_eq!(euclidean_stats, statistics(&map.euclidean, &map.mask, width));
    let mut sorted: Vec<f32> = map.max_channel.iter().zip(&map.mask).filter(|(_, &m)| m).map(|(&v, _)| v).collect();
    sorted.sort_by(f32::total_cmp);
    let rank = |p: f64| f64::from(sorted[((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1]);
    assert_eq!(
        [max_stats.p50, max_stats.p90, max_stats.p99, max_stats.p999],
        [rank(0.5), rank(0.9), rank(0.99), rank(0.999)]
    );
    // Recomputing into the same buffers gives the same map and statistics.
    let mut reused = map.clone();
    reused.max_channel.iter_mut().for_each(|v| *v = 9.0);
    assert_eq!(reused.recompute(&reference, &test).unwrap(), (max_stats, euclidean_stats));
    assert_eq!(reused, map);
}

#[test]
fn mismatched_sizes_are_an_error() {
    let message = diff(&flat(4, 4, 0.0), &flat(4, 5, 0.0), &DiffOptions::default(), None).err().unwrap().to_string();
    assert!(message.contains("4×4") && message.contains("4×5"), "{message}");
}

/// A frame with specular terms: `specular(x, y)` per pixel, every pixel covered.
fn with_specular(width: u32, height: u32, specular: impl Fn(u32, u32) -> f32) -> Frame {
    let mut frame = flat(width, height, 0.1);
    let mut terms = vec![[0.0; 4]; (width * height) as usize];
    for y in 0..height {
        for x in 0..width {
            let s = specular(x, y);
            let i = frame.index(x, y);
            terms[i] = [0.0, s, 0.0, 0.0];
            frame.color[i] = [0.1 + 0.7 * s, 0.1 + 0.7 * s, 0.1 + 0.7 * s, 1.0];
        }
    }
    frame.terms = Some(terms);
    frame
}

/// A frame lit by other lights only: `pool(x, y)` is what they add (terms' fourth value and
/// the colour over a 0.1 base), no specular, every pixel covered.
fn with_pool(width: u32, height: u32, pool: impl Fn(u32, u32) -> f32) -> Frame {
    let mut frame = flat(width, height, 0.1);
    let mut terms = vec![[0.0; 4]; (width * height) as usize];
    for y in 0..height {
        for x in 0..width {
            let (p, i) = (pool(x, y), frame.index(x, y));
            terms[i] = [0.0, 0.0, 0.0, p];
            frame.color[i] = [0.1 + p, 0.1 + p, 0.1 + p, 1.0];
        }
    }
    frame.terms = Some(terms);
    frame
}

#[test]
fn a_small_lit_pool_that_p99_cannot_see_fails_the_budget_when_missed() {
    // A pool of peak 0.8 and σ = 1.5 px: it is ≥ 0.1 (the pool threshold) out to r =
    // 1.5·√(2 ln 8) = 3.06 px, about 29 of the 9409 pixels (0.3 %); p99 reads the error
    // where the top 1 % (94 pixels, r ≈ 5.5) ends: 0.8·e^(−5.5²/4.5) ≈ 1e-3, under 2/255.
    let reference = with_pool(97, 97, gaussian(0.8, 1.5));
    let missed = with_pool(97, 97, |_, _| 0.0);
    let options = DiffOptions { flip: false, ..Default::default() };
    let d = diff(&reference, &missed, &options, None).unwrap();
    let pools = &d.light_pools.as_ref().expect("the reference has a lit pool").highlights;
    assert_eq!(pools.regions.len(), 1);
    let area = pools.regions[0].area;
    assert!((21..=37).contains(&area), "{area} pixels ≥ 0.1");
    assert_eq!(pools.regions[0].verdict, Some(Verdict::Missed));
    assert!((pools.max_error - 0.8).abs() < 1e-6, "the whole peak is lost: {}", pools.max_error);
    let budget = shading_study::Budget::default();
    let measured = shading_study::Measured::of(&d);
    assert!(measured.p99 <= budget.p99, "p99 {} sees the pool", measured.p99);
    let failed: Vec<&str> =
        shading_study::study::failures(&measured, &budget).iter().map(|f| f.criterion.name()).collect();
    assert_eq!(failed, ["highlight_max", "missed"]);
    // No specular highlight is involved: the specular analysis found nothing.
    assert!(d.highlights.as_ref().unwrap().highlights.regions.is_empty());

    // Reproduced exactly: captured, and the budget is met.
    let exact = diff(&reference, &reference, &options, None).unwrap();
    let pools = &exact.light_pools.as_ref().unwrap().highlights;
    assert_eq!((pools.regions[0].verdict, pools.max_error), (Some(Verdict::Captured), 0.0));
    assert!(shading_study::study::failures(&shading_study::Measured::of(&exact), &budget).is_empty());

    // Half the peak: attenuated; smeared (a quarter of the peak at twice the width, the
    // same energy): attenuated too, never captured.
    let half = diff(&reference, &with_pool(97, 97, gaussian(0.4, 1.5)), &options, None).unwrap();
    assert_eq!(half.light_pools.unwrap().highlights.regions[0].verdict, Some(Verdict::Attenuated));
    let smeared = diff(&reference, &with_pool(97, 97, gaussian(0.2, 3.0)), &options, None).unwrap();
    assert_ne!(smeared.light_pools.unwrap().highlights.regions[0].verdict, Some(Verdict::Captured));
    // A scene without other lights has no pool analysis at all.
    let plain = with_specular(97, 97, gaussian(1.0, 6.0));
    assert!(diff(&plain, &plain, &options, None).unwrap().light_pools.is_none());
}

fn in_square(x: u32, y: u32, x0: u32, y0: u32, side: u32) -> bool {
    (x0..x0 + side).contains(&x) && (y0..y0 + side).contains(&y)
}

#[test]
fn synthetic_highlights_are_missed_attenuated_captured_and_spurious() {
    // Four 5×5 blobs of specular 0.8 in the reference at x = 2, 12, 22 (and one only in the
    // test at x = 32): the test drops the first, halves the second (peak ratio 0.5), keeps
    // the third.
    let reference =
        with_specular(48, 12, |x, y| if [2, 12, 22].iter().any(|&x0| in_square(x, y, x0, 3, 5)) { 0.8 } else { 0.0 });
    let test = with_specular(48, 12, |x, y| {
        if in_square(x, y, 12, 3, 5) {
            0.4
        } else if in_square(x, y, 22, 3, 5) || in_square(x, y, 32, 3, 5) {
            0.8
        } else {
            0.0
        }
    });
    let d = diff(&reference, &test, &DiffOptions::default(), None).unwrap();
    let h = &d.highlights.as_ref().unwrap().highlights;
    assert_eq!(h.regions.len(), 3);
    let verdicts: Vec<Option<Verdict>> = h.regions.iter().map(|r| r.verdict).collect();
    assert_eq!(verdicts, [Some(Verdict::Missed), Some(Verdict::Attenuated), Some(Verdict::Captured)]);
    let energy: Vec<f64> = h.regions.iter().map(|r| r.energy_ratio.unwrap()).collect();
    assert_eq!(energy[0], 0.0);
    assert!(close(energy[1], 0.5) && close(energy[2], 1.0), "{energy:?}");
    let ratios: Vec<f64> = h.regions.iter().map(|r| r.peak_ratio.unwrap()).collect();
    assert!(ratios[0] == 0.0 && close(ratios[1], 0.5) && ratios[2] == 1.0, "{ratios:?}");
    // Errors: 0.7 × the specular difference, in every channel (f32 arithmetic, so 1e-6).
    let region_errors: Vec<f64> = h.regions.iter().map(|r| r.max_error).collect();
    let near = |a: f64, b: f64| (a - b).abs() < 1e-6;
    assert!(
        near(region_errors[0], 0.56) && near(region_errors[1], 0.28) && region_errors[2] == 0.0,
        "{region_errors:?}"
    );
    assert!(near(h.max_error, 0.56), "{}", h.max_error);
    let second = &h.regions[1];
    assert_eq!((second.id, second.area, second.bbox), (2, 25, [12, 3, 16, 7]));
    // Centroid of pixel centres 12.5..16.5 and 3.5..7.5.
    assert_eq!(second.centroid, [14.5, 5.5]);
    assert!(close(second.reference_peak, f64::from(0.8f32)) && close(second.test_peak, f64::from(0.4f32)));
    assert_eq!(second.reference_peak_at, [12, 3]);
    assert_eq!(h.spurious.len(), 1);
    assert_eq!((h.spurious[0].bbox, h.spurious[0].verdict, h.spurious[0].energy_ratio), ([32, 3, 36, 7], None, None));
    let t = &h.totals;
    assert_eq!((t.missed, t.attenuated, t.distorted, t.captured, t.spurious), (1, 1, 0, 1, 1));
    let a = d.attribution.as_ref().unwrap();
    assert_eq!(a.specular_share, None, "no weights were given");
    assert_eq!(a.diffuse.max, 0.0);
}

#[test]
fn diagonal_neighbours_join_one_region_and_threshold_is_inclusive() {
    // Two 2×2 squares touching at a corner, at exactly τ = 0.25.
    let reference =
        with_specular(8, 8, |x, y| if in_square(x, y, 1, 1, 2) || in_square(x, y, 3, 3, 2) { 0.25 } else { 0.0 });
    let covered = vec![true; 64];
    let spec: Vec<f32> = reference.terms.as_ref().unwrap().iter().map(|t| t[1]).collect();
    let analysis = analyze(&spec, &spec, &covered, &[0.0; 64], 8, 8, 0.25);
    assert_eq!(analysis.highlights.regions.len(), 1);
    assert_eq!(analysis.highlights.regions[0].area, 8);
    assert_eq!(analysis.reference_labels.iter().filter(|&&l| l == 1).count(), 8);
}

#[test]
fn specular_share_splits_the_squared_error_by_channel() {
    // Weights of a green material under white light: diffuse moves only green, specular
    // all channels. Pixel 0: specular off by 0.2 → R error 0.14, all specular. Pixel 1:
    // diffuse off by 0.1 → G error 0.07, all diffuse. Σe² = 0.14² + 0.07²; by hand the
    // specular share is 0.14² / (0.14² + 0.07²) = 0.8, of Σe it is 2/3.
    let weights = TermWeights { diffuse: [0.0, 0.7, 0.0], specular: [0.7; 3] };
    let reference =
        Frame { width: 2, height: 1, color: vec![[0.1, 0.1, 0.1, 1.0]; 2], terms: Some(vec![[0.0, 0.0, 0.0, 1.0]; 2]) };
    let mut test = reference.clone();
    test.color[0] = [0.24, 0.24, 0.24, 1.0];
    test.terms.as_mut().unwrap()[0] = [0.0, 0.2, 0.0, 1.0];
    test.color[1] = [0.1, 0.17, 0.1, 1.0];
    test.terms.as_mut().unwrap()[1] = [0.1, 0.0, 0.0, 1.0];
    let a = diff(&reference, &test, &DiffOptions::default(), Some(weights)).unwrap().attribution.unwrap();
    assert!((a.specular_share.unwrap() - 0.8).abs() < 1e-6, "{a:?}");
    assert!((a.diffuse_share.unwrap() - 0.2).abs() < 1e-6);
    assert!((a.specular_share_of_mean.unwrap() - 2.0 / 3.0).abs() < 1e-6);
}

#[test]
fn heatmap_maps_zero_and_the_scale_to_the_colormap_ends() {
    // matplotlib's magma table: first entry (0.001462, 0.000466, 0.013866) → (0, 0, 4),
    // last (0.987053, 0.991438, 0.749504) → (252, 253, 191).
    assert_eq!(error_color(0.0, 0.25), [0, 0, 4]);
    assert_eq!(error_color(0.25, 0.25), [252, 253, 191]);
    assert_eq!(error_color(0.9, 0.25), [252, 253, 191], "values above the scale clamp");
    let map = ErrorMap {
        width: 2,
        height: 1,
        mask: vec![true, false],
        max_channel: vec![0.25, 0.0],
        euclidean: vec![0.0; 2],
    };
    let image = heatmap_image(&map, 0.25);
    assert_eq!(image.get_pixel(0, 0).0, [252, 253, 191]);
    assert_eq!(image.get_pixel(1, 0).0, BACKGROUND_CHECKER[0], "background is the checkerboard, not a colormap colour");
    // A scale of 0: every error, none included, is at or above it.
    let none = ErrorMap { max_channel: vec![0.0; 2], ..map };
    assert_eq!(error_color(0.0, 0.0), [252, 253, 191]);
    assert_eq!(heatmap_image(&none, 0.0).get_pixel(0, 0).0, [252, 253, 191], "no error on a scale of 0");
}

#[test]
fn the_background_checkerboard_alternates_every_8_pixels_down_and_across() {
    // 20 × 20, nothing compared: square (i, j) of 8 pixels is grey (i + j) mod 2.
    let map = ErrorMap {
        width: 20,
        height: 20,
        mask: vec![false; 400],
        max_channel: vec![0.0; 400],
        euclidean: vec![0.0; 400],
    };
    let image = heatmap_image(&map, 0.25);
    for (x, y, square) in [(0, 0, 0), (7, 7, 0), (8, 0, 1), (0, 8, 1), (3, 19, 0), (19, 19, 0), (19, 9, 1), (8, 8, 0)] {
        assert_eq!(image.get_pixel(x, y).0, BACKGROUND_CHECKER[square], "({x}, {y})");
    }
}

#[test]
fn golden_heatmap_of_a_small_case() {
    // A 40×24 ramp 0..0.3 left to right with an uncovered disc: the colour bar, its ticks,
    // the clamped top and the background checker in one picture.
    let (w, h) = (40u32, 24u32);
    let mut map = compared_without_error(w, h);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            map.max_channel[i] = 0.3 * x as f32 / (w - 1) as f32;
            let (dx, dy) = (x as f32 - 28.0, y as f32 - 12.0);
            map.mask[i] = dx * dx + dy * dy > 36.0;
        }
    }
    let actual = heatmap_image(&map, 0.25);
    // Pixels the colormap's definition fixes, whatever the golden says: magma's dark end
    // at no error (x = 0), its light end from the scale on (0.3 · x/39 ≥ 0.25 from x = 33),
    // and the uncovered disc as the 8-pixel checkerboard of greys 72 and 104.
    let magma = |t: f64| {
        let c = colorous::MAGMA.eval_continuous(t);
        [c.r, c.g, c.b]
    };
    assert_eq!((magma(0.0), magma(1.0)), ([0, 0, 4], [252, 253, 191]), "magma's ends, as published");
    for y in [0, 11, 23] {
        assert_eq!(actual.get_pixel(0, y).0, magma(0.0), "row {y}, no error");
        assert_eq!(actual.get_pixel(39, y).0, magma(1.0), "row {y}, above the scale");
    }
    assert_eq!(actual.get_pixel(33, 0).0, magma(1.0), "0.3 · 33/39 = 0.254 ≥ 0.25");
    assert_eq!(actual.get_pixel(26, 11).0, [72, 72, 72], "inside the disc, check (26/8 + 11/8) % 2 = 0");
    assert_eq!(actual.get_pixel(33, 12).0, [104, 104, 104], "inside the disc, check (33/8 + 12/8) % 2 = 1");
    let golden = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/heatmap-small.png"));
    if std::env::var_os("SHADING_STUDY_BLESS").is_some() {
        actual.save(golden).unwrap();
        // A bless run never passes: it would compare the new picture with itself.
        panic!("blessed {}; look at it, then run the tests again without SHADING_STUDY_BLESS", golden.display());
    }
    let expected = image::open(golden)
        .unwrap_or_else(|e| {
            panic!(
                "{}: {e}; create it with SHADING_STUDY_BLESS=1 cargo test --test integration golden",
                golden.display()
            )
        })
        .to_rgb8();
    if actual != expected {
        let actual_path = golden.with_file_name("heatmap-small-actual.png");
        actual.save(&actual_path).unwrap();
        if actual.dimensions() == expected.dimensions() {
            let difference = image::RgbImage::from_fn(actual.width(), actual.height(), |x, y| {
                let (a, e) = (actual.get_pixel(x, y).0, expected.get_pixel(x, y).0);
                image::Rgb([0, 1, 2].map(|c| a[c].abs_diff(e[c]).saturating_mul(8)))
            });
            difference.save(golden.with_file_name("heatmap-small-difference.png")).unwrap();
        }
        panic!(
            "heatmap differs from {}; see {} (bless with SHADING_STUDY_BLESS=1 if intended)",
            golden.display(),
            actual_path.display()
        );
    }
}

#[test]
fn report_json_is_deterministic_and_its_schema_is_locked() {
    let reference = with_specular(16, 8, |x, _| if x < 4 { 0.9 } else { 0.0 });
    let test = with_specular(16, 8, |x, _| if x < 4 { 0.3 } else { 0.0 });
    let weights = TermWeights { diffuse: [0.0, 0.7, 0.0], specular: [0.7; 3] };
    let report = |_: ()| {
        let d = diff(&reference, &test, &DiffOptions::default(), Some(weights)).unwrap();
        to_json(&DiffReport::new(&d, "phong", "gouraud", &DiffOptions::default(), 0.25))
    };
    let (first, second) = (report(()), report(()));
    assert_eq!(first, second);
    // Every struct denies unknown fields, so this fails on any field the docs do not know.
    let parsed: DiffReport = serde_json::from_str(&first).unwrap();
    assert_eq!(parsed.schema, "shading-study/diff/2");
    assert_eq!(to_json(&parsed), first);
    let value: serde_json::Value = serde_json::from_str(&first).unwrap();
    let docs = include_str!("../../docs/report-format.md");
    let mut missing = Vec::new();
    crate::common::collect_keys(&value, &mut |key| {
        // Documented as `key` or as the last part of a dotted path, `parent.key`.
        if !docs.contains(&format!("`{key}`")) && !docs.contains(&format!(".{key}`")) {
            missing.push(key.to_owned());
        }
    });
    assert!(missing.is_empty(), "docs/report-format.md does not describe {missing:?}");
}

#[test]
fn eight_bit_levels_round_like_clamp_then_round() {
    // Independent oracle: f64 clamp and round half away from zero, on a dense sweep of
    // 0..1 plus every value next to a half level, and out-of-range and NaN inputs.
    let oracle = |v: f32| if v.is_nan() { 0 } else { (f64::from(v).clamp(0.0, 1.0) * 255.0).round() as u8 };
    let mut values: Vec<f32> = (0..=2_000_000).map(|k| k as f32 / 2_000_000.0).collect();
    for k in 0..255 {
        let half = (k as f32 + 0.5) / 255.0;
        let mut v = half;
        for _ in 0..8 {
            values.extend([v, f32::from_bits(v.to_bits() + 1)]);
            v = f32::from_bits(v.to_bits() - 1);
        }
    }
    values.extend([-1.0, -0.0, 1.5, f32::INFINITY, f32::NEG_INFINITY, f32::NAN]);
    for v in values {
        assert_eq!(shading_study::frame::to_level(v), oracle(v), "value {v:e}");
    }
}

#[test]
fn tall_composites_are_reduced_to_fit() {
    let (reference, test) = (
        flat(6, 2 * shading_study::pictured::COMPOSITE_MAX_HEIGHT + 2, 0.25),
        flat(6, 2 * shading_study::pictured::COMPOSITE_MAX_HEIGHT + 2, 0.5),
    );
    let d = diff(&reference, &test, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
    let shown = |f| shading_study::pictured::Shown::of(f);
    let image = shading_study::presentation::images(&d, &shown(&reference), &shown(&test), 0.25, ["t", "r"]);
    // ⌈2050 / 1024⌉ = 3: panels of ⌈2050 / 3⌉ = 684 rows under a 20-row caption.
    assert_eq!(image.composite.height(), 20 + 684);
    // The full-resolution heatmap keeps every row.
    assert_eq!(image.heatmap.height(), 2050);
    assert!(d.flip.is_none());
}

/// A Gaussian highlight exp(−r² / 2σ²) · peak centred on pixel (48, 48) of a 97 × 97 frame.
fn gaussian(peak: f64, sigma: f64) -> impl Fn(u32, u32) -> f32 {
    move |x, y| {
        let r2 = (f64::from(x) - 48.0).powi(2) + (f64::from(y) - 48.0).powi(2);
        (peak * (-r2 / (2.0 * sigma * sigma)).exp()) as f32
    }
}

fn only_region(test: impl Fn(u32, u32) -> f32) -> shading_study::diff::Region {
    let reference = with_specular(97, 97, gaussian(1.0, 6.0));
    let test = with_specular(97, 97, test);
    let d = diff(&reference, &test, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
    let h = d.highlights.unwrap().highlights;
    assert_eq!(h.regions.len(), 1, "one reference highlight");
    h.regions[0].clone()
}

#[test]
fn a_highlight_is_captured_only_when_its_peak_and_its_extent_are_reproduced() {
    // Reproduced exactly: peak ratio 1, overlap 1.
    let exact = only_region(gaussian(1.0, 6.0));
    assert_eq!((exact.verdict, exact.peak_ratio, exact.overlap), (Some(Verdict::Captured), Some(1.0), Some(1.0)));

    // The same energy spread over twice the width: 2D Gaussian energy is 2π·peak·σ², so a
    // quarter of the peak at 2σ has all of it. Energy alone would call it captured.
    let spread = gaussian(0.25, 12.0);
    let energy = |f: &dyn Fn(u32, u32) -> f32| (0..97 * 97).map(|i| f64::from(f(i % 97, i / 97))).sum::<f64>();
    let ratio = energy(&spread) / energy(&gaussian(1.0, 6.0));
    assert!((ratio - 1.0).abs() < 0.02, "same energy: {ratio}");
    let smeared = only_region(spread);
    assert_ne!(smeared.verdict, Some(Verdict::Captured));
    assert_eq!(smeared.peak_ratio, Some(0.25));
    assert_eq!(smeared.verdict, Some(Verdict::Attenuated), "a quarter of the peak is attenuated, not missed");

    // A peak at 40 % is attenuated; no highlight at all is missed.
    let dim = only_region(gaussian(0.4, 6.0));
    assert_eq!(dim.verdict, Some(Verdict::Attenuated));
    assert!((dim.peak_ratio.unwrap() - 0.4).abs() < 1e-7, "{:?}", dim.peak_ratio);
    let none = only_region(|_, _| 0.0);
    assert_eq!((none.verdict, none.peak_ratio, none.overlap), (Some(Verdict::Missed), Some(0.0), Some(0.0)));

    // The peak kept but twice the width: the extent fails. At τ = 0.1 the reference's
    // region has radius σ·√(2 ln 10) and the test's 2σ·√(2 ln 10), so the overlap is
    // (1/2)² = 1/4 (up to the pixel grid).
    let wide = only_region(gaussian(1.0, 12.0));
    assert_eq!(wide.verdict, Some(Verdict::Distorted));
    assert!((wide.overlap.unwrap() - 0.25).abs() < 0.02, "overlap {:?}", wide.overlap);

    // Scaled to 80 %: the extent is compared at 80 % of τ, so the shape matches exactly and
    // the highlight is captured.
    let scaled = only_region(gaussian(0.8, 6.0));
    assert_eq!(scaled.verdict, Some(Verdict::Captured));
    assert!(scaled.overlap.unwrap() > 0.97, "overlap {:?}", scaled.overlap);

    // Overshooting the peak by half distorts it.
    let bright = only_region(gaussian(1.5, 6.0));
    assert_eq!(bright.verdict, Some(Verdict::Distorted));
}

#[test]
fn a_test_highlight_widens_only_over_a_reference_clearly_below_the_threshold() {
    // τ = 0.1: a reference highlight (a 16-pixel square at 1) in a ring where the reference
    // is exactly (1 − 0.25)·τ, not clearly below τ; the test lights the ring too. Over the
    // ring the test's highlight is no widening, so the extent is the reference's: captured.
    // One f32 step lower the ring is clearly below, and the test's region is 24² against 16².
    let band = (0.75 * 0.1) as f32;
    let inside = |lo: u32, hi: u32, x: u32, y: u32| (lo..hi).contains(&x) && (lo..hi).contains(&y);
    let region = |ring: f32| {
        let reference = with_specular(96, 96, |x, y| {
            if inside(40, 56, x, y) {
                1.0
            } else if inside(36, 60, x, y) {
                ring
            } else {
                0.0
            }
        });
        let test = with_specular(96, 96, |x, y| if inside(36, 60, x, y) { 1.0 } else { 0.0 });
        let d = diff(&reference, &test, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
        let h = d.highlights.unwrap().highlights;
        assert_eq!((h.threshold, h.regions.len()), (0.1, 1));
        h.regions[0].clone()
    };
    let at_band = region(band);
    assert_eq!((at_band.verdict, at_band.overlap), (Some(Verdict::Captured), Some(1.0)));
    let below = region(f32::from_bits(band.to_bits() - 1));
    assert_eq!(below.verdict, Some(Verdict::Distorted));
    assert!(below.overlap.unwrap() < 0.5, "{:?}", below.overlap);
    // Likewise a test highlight away from any reference one is made up (spurious) only
    // where the reference is clearly below τ.
    let spurious = |floor: f32| {
        let reference = with_specular(96, 96, |x, y| if inside(10, 20, x, y) { 1.0 } else { floor });
        let test = with_specular(96, 96, |x, y| if inside(10, 20, x, y) || inside(60, 70, x, y) { 1.0 } else { 0.0 });
        let d = diff(&reference, &test, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
        d.highlights.unwrap().highlights.spurious.len()
    };
    assert_eq!(spurious(band), 0);
    assert_eq!(spurious(f32::from_bits(band.to_bits() - 1)), 1);
}

#[test]
fn the_region_error_is_the_largest_colour_error_inside_the_reference_highlight() {
    // Test at 40 % of the peak: the colour is 0.1 + 0.7·s in each channel, so the error at
    // the peak (r = 0) is 0.7 × 0.6 = 0.42, and nowhere in the region larger.
    let region = only_region(gaussian(0.4, 6.0));
    assert!((region.max_error - 0.42).abs() < 1e-6, "{}", region.max_error);
}

#[test]
fn crowded_labels_are_placed_apart_or_left_out() {
    // Forty regions stacked on one spot of a 64 × 64 image: every label that fits goes to
    // its own spot, and the rest are left out rather than drawn over another.
    let boxes = vec![[30, 30, 33, 33]; 40];
    let sizes = vec![(12, 10); 40];
    let placed = shading_study::presentation::place_labels(&boxes, &sizes, 64, 64);
    let rects: Vec<_> = placed.iter().flatten().collect();
    assert!(rects.len() >= 10, "only {} placed", rects.len());
    for (i, a) in rects.iter().enumerate() {
        assert!(a.left() >= 0 && a.top() >= 0 && a.right() < 64 && a.bottom() < 64, "{a:?} leaves the image");
        for b in &rects[i + 1..] {
            let overlap =
                a.left() <= b.right() && b.left() <= a.right() && a.top() <= b.bottom() && b.top() <= a.bottom();
            assert!(!overlap, "{a:?} and {b:?} overlap");
        }
    }
    // Disjoint 12 × 10 labels in 64² number at most 5 × 6 = 30: ten or more are left out.
    assert!(placed.iter().filter(|p| p.is_none()).count() >= 10);
    // A label larger than the image is never placed.
    assert_eq!(shading_study::presentation::place_labels(&[[0, 0, 1, 1]], &[(100, 10)], 64, 64), [None]);
}

#[test]
fn fuzzy_gates_hold_the_largest_difference_and_the_differing_pixels_to_their_ranges() {
    // 20 × 10 grey; the test image has 7 pixels 2 levels brighter and one 5 levels: the
    // largest difference is 5 and 8 pixels differ.
    let dir = tempfile::tempdir().unwrap();
    let reference = image::RgbImage::from_pixel(20, 10, image::Rgb([100, 100, 100]));
    let mut test = reference.clone();
    for x in 0..7 {
        test.put_pixel(x, 3, image::Rgb([100, 102, 100]));
    }
    test.put_pixel(12, 8, image::Rgb([95, 100, 100]));
    let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
    reference.save(&a).unwrap();
    test.save(&b).unwrap();
    let run = |annotation: &str| {
        let out = dir.path().join(format!("out-{annotation}"));
        let output = crate::common::study()
            .args(["diff", "--reference"])
            .arg(&a)
            .arg("--test")
            .arg(&b)
            .arg("--out")
            .arg(&out)
            .args(["--fuzzy", annotation])
            .output()
            .unwrap();
        (output.status.code(), String::from_utf8_lossy(&output.stderr).into_owned(), out)
    };
    let (code, stderr, out) = run("0-5,0-8");
    assert_eq!(code, Some(0), "{stderr}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("diff.json")).unwrap()).unwrap();
    assert_eq!(report["fuzzy"]["max_difference"], 5);
    assert_eq!(report["fuzzy"]["total_pixels"], 8);
    assert_eq!(report["fuzzy"]["passed"], true);
    let (code, stderr, _) = run("0-4,0-100");
    assert_eq!(code, Some(1));
    assert!(stderr.contains("maxDifference 5 is above 4"), "{stderr}");
    let (code, stderr, _) = run("maxDifference=0-5;totalPixels=0-7");
    assert_eq!(code, Some(1));
    assert!(stderr.contains("totalPixels 8 is above 7"), "{stderr}");
    // Below both lower bounds: it passes, and says the annotation can be tightened.
    let (code, stderr, _) = run("6-9,10-20");
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stderr.contains("can be tightened, e.g. to 0-5,0-8"), "{stderr}");
    let (code, stderr, _) = run("2-1,0");
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("smaller bound first"), "{stderr}");
}

#[test]
fn flips_mean_and_p99_on_real_renders_equal_the_official_flips_pool() {
    // The exercise rendered both ways; FLIP's own pool (nv-flip's FLIPPooling, the official
    // C++) over the compared pixels gives the mean and the 99th percentile the report reads.
    let (_, renderer) = crate::common::gpu();
    let mut scene = shading_study::Scene::default();
    scene.image.width = 128;
    scene.image.height = 128;
    let mesh = shading_study::load_mesh(&scene).unwrap();
    let phong = renderer.render_scene(&scene, &mesh, shading_study::ShadingModel::Phong).unwrap();
    let gouraud = renderer.render_scene(&scene, &mesh, shading_study::ShadingModel::Gouraud).unwrap();
    let d = diff(&phong, &gouraud, &DiffOptions { flip: true, ..Default::default() }, None).unwrap();
    let flip = d.flip.as_ref().expect("FLIP was asked for");
    let compared: Vec<f32> = flip.map.iter().zip(&d.error.mask).filter(|(_, &m)| m).map(|(&f, _)| f).collect();
    assert!(compared.len() > 3000, "{} compared pixels", compared.len());
    let mut pool =
        nv_flip::FlipPool::from_image(&nv_flip::FlipImageFloat::with_data(compared.len() as u32, 1, &compared));
    let (official_mean, official_p99) = (f64::from(pool.mean()), f64::from(pool.get_percentile(0.99, false)));
    assert!((flip.mean - official_mean).abs() < 1e-6, "mean {} against the pool's {official_mean}", flip.mean);
    let p99 = shading_study::diff::flip_percentile(flip, &d.error.mask, 0.99);
    assert!(p99 > 0.1, "Suzanne's missed highlights are visible to FLIP: p99 {p99}");
    // Both take a rank of the sorted values: the crate the nearest rank ⌈0.99·n⌉ (1-based),
    // as for every percentile it reports; FLIP's pool, whose comment also says nearest
    // rank, indexes its sorted vector at ⌈0.99·n⌉ from 0 (pooling.h), one rank higher.
    let mut sorted = compared.clone();
    sorted.sort_by(f32::total_cmp);
    let n = sorted.len();
    let rank = (0.99 * n as f64).ceil() as usize;
    assert_eq!(p99, f64::from(sorted[rank - 1]), "the crate's p99 is the nearest rank");
    let official_index = (n as f32 * 0.99f32).ceil() as usize;
    assert_eq!(official_p99, f64::from(sorted[official_index]), "the pool's p99 is the value at index ⌈0.99·n⌉");
    assert_eq!(official_index, rank, "the pool takes the next rank up");
    assert!(p99 <= official_p99 && official_p99 - p99 < 0.01, "p99 {p99}, the pool's {official_p99}");
    // And the budget's criterion reads that value.
    let measured = shading_study::Measured::of(&d);
    assert_eq!(measured.flip_p99, Some(p99));
}

#[test]
fn a_reduced_composite_shows_the_heatmap_of_the_max_reduced_map() {
    // 40 × 2051 is reduced by ⌈2051 / 1024⌉ = 3: blocks clipped to 1 column at the right
    // and 2 rows at the bottom. The composite draws its heatmap panel from the full map;
    // it must be the heatmap of max_reduce's map, colour bar included.
    let (w, h) = (40u32, 2051u32);
    let mut map = compared_without_error(w, h);
    for (i, (on, e)) in map.mask.iter_mut().zip(&mut map.max_channel).enumerate() {
        let (x, y) = (i as u32 % w, i as u32 / w);
        // Blocks (1, 0..10) and (9, 0) uncompared, blocks (10..12, 10..13) without error.
        *on = !((3..6).contains(&x) && y < 30 || (27..30).contains(&x) && y < 3);
        let no_error = (30..36).contains(&x) && (30..39).contains(&y);
        *e = if *on && !no_error { ((x * 7 + y * 13) % 50) as f32 / 200.0 } else { 0.0 };
    }
    map.max_channel[(4 * w + 9) as usize] = 0.25; // block (3, 1) reaches the scale's top
    map.mask[(2049 * w + 39) as usize] = false; // the last 1 × 2 block keeps one compared pixel
    let frame = flat(w, h, 0.5);
    let shown = shading_study::pictured::Shown::of(&frame);
    let composite = shading_study::presentation::composite(&shown, &shown, &map, 0.25, ["t", "r", "e"]);
    let expected = heatmap_image(&shading_study::diff::max_reduce(&map, 3), 0.25);
    // Panels of ⌈40 / 3⌉ = 14 columns, 6-pixel gaps, a 20-row caption.
    let (x0, y0) = (2 * 14 + 2 * 6, 20);
    assert_eq!(composite.width(), x0 + expected.width());
    for (x, y, pixel) in expected.enumerate_pixels() {
        assert_eq!(composite.get_pixel(x0 + x, y0 + y), pixel, "heatmap panel at ({x}, {y})");
    }
    assert_eq!(composite.get_pixel(x0 + 3, y0 + 1).0, [252, 253, 191], "the block holding 0.25");
    assert_eq!(composite.get_pixel(x0 + 1, y0 + 2).0, BACKGROUND_CHECKER[0], "an uncompared block");
    assert_eq!(composite.get_pixel(x0 + 11, y0 + 12).0, [0, 0, 4], "a block without error: magma's dark end");
    assert_eq!(composite.get_pixel(x0 + 1, y0 + 8).0, BACKGROUND_CHECKER[1], "the next square down: (1/8 + 8/8) % 2");
    assert_eq!(composite.get_pixel(x0 + 9, y0).0, BACKGROUND_CHECKER[1], "the next square across: (9/8 + 0/8) % 2");
    // The last block's one compared pixel, (39, 2050), holds (39·7 + 2050·13) mod 50 / 200
    // = 23/200: the block shows that error as a heatmap of it alone shows it.
    let alone = ErrorMap { max_channel: vec![23.0 / 200.0], ..compared_without_error(1, 1) };
    assert_eq!(
        composite.get_pixel(x0 + 13, y0 + 683),
        heatmap_image(&alone, 0.25).get_pixel(0, 0),
        "one compared pixel"
    );
}

#[test]
fn runs_without_error_are_drawn_as_such_and_only_they() {
    // 130 × 2: runs of 64 pixels at 0, 64 and 128. Row 0 has no error but 0.25 at x = 70
    // and 75 (two equal errors: their bits cancel in an exclusive or); row 1 none (−0 at
    // x = 100 counts as none), but x = 5, 6 (two in one run) and 71 are not compared.
    let (w, h) = (130u32, 2u32);
    let mut map = compared_without_error(w, h);
    let (errors, uncompared) = ([70, 75], [5, 6, 71]);
    for x in errors {
        map.max_channel[x as usize] = 0.25;
    }
    map.max_channel[(w + 100) as usize] = -0.0;
    for x in uncompared {
        map.mask[(w + x) as usize] = false;
    }
    let image = heatmap_image(&map, 0.25);
    let (no_error, top) = ([0, 0, 4], [252, 253, 191]);
    for x in 0..w {
        let expected = if errors.contains(&x) { top } else { no_error };
        assert_eq!(image.get_pixel(x, 0).0, expected, "({x}, 0)");
        // Checker squares of 8: (x / 8 + 1 / 8) is 0 at x = 5, 6 and 8 at x = 71.
        let expected = if uncompared.contains(&x) { BACKGROUND_CHECKER[0] } else { no_error };
        assert_eq!(image.get_pixel(x, 1).0, expected, "({x}, 1)");
    }
}
