//! Where `diff`'s time goes on two PNG files: reading them, decoding them (the floor any
//! comparison pays), the kernel, drawing the pictures, encoding each, writing, and the
//! whole command in this process, with its pictures and without (`--pictures never`).
//! Run by bench/diff-vs-imagemagick.sh, which times the command itself beside ImageMagick
//! and the official FLIP:
//!   cargo bench --bench diff_stages -- REFERENCE.png TEST.png [RUNS]

use std::path::{Path, PathBuf};
use std::time::Duration;

#[path = "common/timing.rs"]
mod timing;
use timing::{time, time_each};

use shading_study::diff::diff_pixels;
use shading_study::io::{encode_png, load_png};
use shading_study::jobs::{diff_files, DiffCommand, Pictures};
use shading_study::pictured::diff_and_show_pixels;
use shading_study::presentation::images;
use shading_study::DiffOptions;

#[global_allocator]
static ALLOCATOR: shading_study::HugePages = shading_study::HugePages;

/// The median of `runs` timings after a warm-up.
fn median<T>(runs: usize, f: impl FnMut() -> T) -> Duration {
    time(runs, f).0
}

/// Decoding alone, to the image's own 8-bit layout: no conversion or copy after it.
fn decode(bytes: &[u8]) -> image::DynamicImage {
    image::load_from_memory_with_format(bytes, image::ImageFormat::Png).unwrap()
}

fn main() {
    // `cargo bench` passes `--bench`; the rest are ours.
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let [reference, test, rest @ ..] = args.as_slice() else {
        eprintln!("usage: cargo bench --bench diff_stages -- REFERENCE.png TEST.png [RUNS]");
        std::process::exit(2);
    };
    let runs: usize = rest.first().map_or(7, |r| r.parse().expect("RUNS is a count"));
    let (reference, test) = (Path::new(reference), Path::new(test));
    let out = tempfile::tempdir().unwrap();
    let bytes = (std::fs::read(reference).unwrap(), std::fs::read(test).unwrap());

    let read = median(runs, || (std::fs::read(reference).unwrap(), std::fs::read(test).unwrap()));
    let floor = median(runs, || rayon::join(|| decode(&bytes.0), || decode(&bytes.1)));
    let loaded = median(runs, || rayon::join(|| load_png(reference).unwrap(), || load_png(test).unwrap()));
    let (reference_pixels, test_pixels) = (load_png(reference).unwrap(), load_png(test).unwrap());
    let options = DiffOptions { flip: false, ..DiffOptions::default() };
    let kernel = median(runs, || diff_pixels(&reference_pixels, &test_pixels, &options).unwrap());
    // As diff runs them: the panels reduced from the bytes while the kernel runs.
    let inputs = || (reference_pixels.clone(), test_pixels.clone());
    let shown = time_each(runs, inputs, |(r, t)| diff_and_show_pixels(r, t, &options).unwrap()).0;
    let flip_options = DiffOptions { flip: true, ..DiffOptions::default() };
    let flip = median(runs.min(3), || diff_pixels(&reference_pixels, &test_pixels, &flip_options).unwrap());
    let (d, shown_reference, shown_test) =
        diff_and_show_pixels(reference_pixels.clone(), test_pixels.clone(), &options).unwrap();
    let names = ["test", "reference"];
    let drawn = median(runs, || images(&d, &shown_reference, &shown_test, 0.25, names));
    let pictures = images(&d, &shown_reference, &shown_test, 0.25, names);
    let heatmap = median(runs, || encode_png(&pictures.heatmap).unwrap());
    let composite = median(runs, || encode_png(&pictures.composite).unwrap());
    let command = |flip: bool, pictures: Pictures| DiffCommand {
        reference: reference.to_owned(),
        test: test.to_owned(),
        out: out.path().join("diff"),
        options: DiffOptions { flip, ..DiffOptions::default() },
        heatmap_scale: 0.25,
        fail_above: Vec::new(),
        fuzzy: None,
        pictures,
    };
    let whole = median(runs, || diff_files(&command(false, Pictures::Always)).unwrap());
    let report_only = median(runs, || diff_files(&command(false, Pictures::Never)).unwrap());
    // Last, so that the pictures measured below are those of the whole diff.
    diff_files(&command(false, Pictures::Always)).unwrap();
    let sizes = |path: PathBuf| std::fs::metadata(path).map_or(0, |m| m.len());
    let (heatmap_bytes, composite_bytes) =
        (sizes(out.path().join("diff/heatmap.png")), sizes(out.path().join("diff/composite.png")));

    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let (w, h) = (reference_pixels.width, reference_pixels.height);
    println!("diff's stages on {w}×{h} PNGs, in this process, medians of {runs} runs:");
    println!("  reading both files            {:>8.1} ms", ms(read));
    println!("  decoding both (the floor)     {:>8.1} ms  (in memory, in parallel, nothing after)", ms(floor));
    println!("  reading and decoding both     {:>8.1} ms  (as diff loads them)", ms(loaded));
    println!("  the kernel                    {:>8.1} ms  (error map, statistics, coverage)", ms(kernel));
    println!("  the kernel and the panels     {:>8.1} ms  (the composite's panels reduced beside it)", ms(shown));
    println!("  the kernel with FLIP          {:>8.1} ms", ms(flip));
    println!("  drawing the pictures          {:>8.1} ms", ms(drawn));
    println!("  encoding heatmap.png          {:>8.1} ms  ({:.1} MB)", ms(heatmap), heatmap_bytes as f64 / 1e6);
    println!("  encoding composite.png        {:>8.1} ms  ({:.1} MB)", ms(composite), composite_bytes as f64 / 1e6);
    println!("  the whole diff, in process    {:>8.1} ms  ({:.2}× the floor)", ms(whole), ms(whole) / ms(floor));
    let (report, ratio) = (ms(report_only), ms(report_only) / ms(floor));
    println!(
        "  the same, --pictures never    {report:>8.1} ms  ({ratio:.2}× the floor: diff.json alone, as a passing gate)"
    );
}
