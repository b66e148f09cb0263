//! Diff throughput on a 2048 × 2048 float frame pair: the statistics kernel (error map and
//! statistics of both colour errors) against a sort-based peer measured in the same run,
//! and each later stage of a diff. Run with `cargo bench --bench diff`.

use std::time::Duration;

#[path = "common/timing.rs"]
mod timing;
use timing::time;

use shading_study::{
    diff, diff::BandedDiff, diff::ErrorMap, diff::TermWeights, pictured::Shown, presentation::images, DiffOptions,
    Frame,
};

/// Whole frames and maps in huge pages: far fewer page faults.
#[global_allocator]
static ALLOCATOR: shading_study::HugePages = shading_study::HugePages;

const SIZE: u32 = 2048;
const RUNS: usize = 15;

/// A smooth synthetic frame pair with a highlight pattern and an uncovered border.
fn frames() -> (Frame, Frame) {
    let n = (SIZE * SIZE) as usize;
    let mut reference = Frame { width: SIZE, height: SIZE, color: vec![[0.0; 4]; n], terms: Some(vec![[0.0; 4]; n]) };
    let mut test = reference.clone();
    for y in 0..SIZE {
        for x in 0..SIZE {
            let i = (y * SIZE + x) as usize;
            let (u, v) = (x as f32 / SIZE as f32, y as f32 / SIZE as f32);
            if (u - 0.5).powi(2) + (v - 0.5).powi(2) > 0.2 {
                continue;
            }
            let spec_r = ((u * 40.0).sin() * (v * 40.0).cos()).max(0.0).powi(8);
            let spec_t = ((u * 40.0).sin() * (v * 40.0).cos()).max(0.0).powi(2) * 0.6;
            let diffuse = 0.5 + 0.5 * (u * 7.0).sin();
            for (frame, spec, d) in [(&mut reference, spec_r, diffuse), (&mut test, spec_t, diffuse * 0.98)] {
                let g = 0.12 + 0.7 * d + 0.7 * spec;
                frame.color[i] = [0.12 + 0.7 * spec, g, 0.12 + 0.7 * spec, 1.0];
                frame.terms.as_mut().unwrap()[i] = [d, spec, d, 1.0];
            }
        }
    }
    (reference, test)
}

/// The peer: the same error map, then percentiles by sorting a copy of the compared values.
fn sort_based(reference: &Frame, test: &Frame) -> [f32; 4] {
    let map = ErrorMap::new(reference, test).unwrap();
    let mut values: Vec<f32> = map.max_channel.iter().zip(&map.mask).filter(|(_, &m)| m).map(|(&v, _)| v).collect();
    values.sort_unstable_by(f32::total_cmp);
    let rank = |p: f64| values[((p * values.len() as f64).ceil() as usize).clamp(1, values.len()) - 1];
    [rank(0.5), rank(0.9), rank(0.99), rank(0.999)]
}

fn main() {
    let (reference, test) = frames();
    if std::env::args().any(|a| a == "--kernel-only") {
        // For profilers: the kernel alone, repeated.
        for _ in 0..std::env::var("KERNEL_RUNS").map_or(40, |v| v.parse().unwrap()) {
            std::hint::black_box(ErrorMap::with_statistics(&reference, &test).unwrap());
        }
        return;
    }
    let megapixels = f64::from(SIZE * SIZE) / 1e6;
    let kernel = time(RUNS, || ErrorMap::with_statistics(&reference, &test).unwrap());
    let mut reused = ErrorMap::with_statistics(&reference, &test).unwrap().0;
    let steady = time(RUNS, || reused.recompute(&reference, &test).unwrap());
    // What `diff` computes: the map filled as one band, then the statistics from it.
    let no_flip = DiffOptions { flip: false, ..DiffOptions::default() };
    let banded = time(RUNS, || {
        let mut banded = BandedDiff::new(SIZE, SIZE, &no_flip, None, false, false);
        banded.add_band(&reference, &test).unwrap();
        banded.finish().unwrap()
    });
    let peer = time(RUNS, || sort_based(&reference, &test));
    let line = |name: &str, (median, fastest): (Duration, Duration)| {
        let rate = |d: Duration| megapixels / d.as_secs_f64();
        println!(
            "  {name:<52} median {:>7.2} ms {:>6.1} Mpixel/s   fastest {:>7.2} ms {:>6.1} Mpixel/s",
            median.as_secs_f64() * 1e3,
            rate(median),
            fastest.as_secs_f64() * 1e3,
            rate(fastest)
        );
    };
    println!("statistics kernel, {SIZE}×{SIZE} frame pair, {RUNS} runs (target: ≥ 150 Mpixel/s):");
    line("error map + statistics of both colour errors", kernel);
    line("the same into reused maps (a sweep's steady state)", steady);
    line("the map as `diff` fills it, then its statistics", banded);
    line("peer: error map + sort of one error", peer);
    println!(
        "  ratio: the kernel has {:.2}× the peer's throughput (medians)",
        peer.0.as_secs_f64() / kernel.0.as_secs_f64()
    );

    let weights = Some(TermWeights { diffuse: [0.0, 0.7, 0.0], specular: [0.7; 3] });
    let without = time(3, || diff(&reference, &test, &no_flip, weights).unwrap()).0;
    let full = time(3, || diff(&reference, &test, &DiffOptions::default(), weights).unwrap()).0;
    let result = diff(&reference, &test, &no_flip, weights).unwrap();
    let (shown_reference, shown_test) = (Shown::of(&reference), Shown::of(&test));
    let pictures = time(3, || images(&result, &shown_reference, &shown_test, 0.25, ["gouraud", "phong"])).0;
    println!("whole diff (kernel, attribution, highlights): {:>8.1} ms", without.as_secs_f64() * 1e3);
    println!("the same with FLIP:                           {:>8.1} ms", full.as_secs_f64() * 1e3);
    println!("drawing the heatmap, overlay and composite:   {:>8.1} ms", pictures.as_secs_f64() * 1e3);
}
