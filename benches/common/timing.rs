//! Timing shared by the benches.

use std::time::{Duration, Instant};

/// Median and fastest of `runs` timings after a warm-up. This machine is shared, so other
/// load only ever adds time: the fastest run is the code's own speed, the median what a
/// user sees on a busy machine.
pub fn time<T>(runs: usize, mut f: impl FnMut() -> T) -> (Duration, Duration) {
    time_each(runs, || (), |()| f())
}

/// [`time`] of `f` on a fresh input from `setup` each run, `setup` itself untimed.
pub fn time_each<I, T>(runs: usize, mut setup: impl FnMut() -> I, mut f: impl FnMut(I) -> T) -> (Duration, Duration) {
    std::hint::black_box(f(setup()));
    let mut samples: Vec<Duration> = (0..runs)
        .map(|_| {
            let input = setup();
            let start = Instant::now();
            std::hint::black_box(f(input));
            start.elapsed()
        })
        .collect();
    samples.sort();
    (samples[samples.len() / 2], samples[0])
}
