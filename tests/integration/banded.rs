//! Frames processed in bands of rows: the diff and the pictures built band by band are the
//! bytes of the whole-frame ones, and a case drawn in bands gives the same files whichever
//! path diffs it.

use std::path::Path;

use shading_study::ShadingModel::{Gouraud, Phong};
use shading_study::{
    diff, diff::BandedDiff, diff::TermWeights, load_mesh, load_scene, pictured::ReducedPanel, pictured::Shown,
    pictured::COMPOSITE_MAX_HEIGHT, presentation::images, shading::LightingParams, to_json, DiffOptions, DiffReport,
    Frame,
};

use crate::common::{gpu, study};

/// Rows `rows` of `frame`, as a band of its own.
fn band(frame: &Frame, rows: std::ops::Range<u32>) -> Frame {
    let span = frame.index(0, rows.start)..frame.index(0, rows.end);
    Frame {
        width: frame.width,
        height: rows.len() as u32,
        color: frame.color[span.clone()].to_vec(),
        terms: frame.terms.as_ref().map(|t| t[span].to_vec()),
    }
}

/// `0..height` cut into bands of `rows` rows (the last shorter).
fn bands_of(height: u32, rows: u32) -> Vec<std::ops::Range<u32>> {
    (0..height.div_ceil(rows)).map(|k| k * rows..((k + 1) * rows).min(height)).collect()
}

#[test]
fn the_banded_diff_gives_the_whole_frame_diffs_json_and_pictures() {
    let (_, renderer) = gpu();
    // Point lights, so the lit pools (the terms kept only once a band has other lights'
    // colour) are compared too; the top rows are background, without any.
    let scene = load_scene(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/exercise-point-lights.json")))
        .unwrap();
    let prepared = renderer.prepare(&scene, &load_mesh(&scene).unwrap()).unwrap();
    let (phong, gouraud) = (renderer.render(&prepared, Phong).unwrap(), renderer.render(&prepared, Gouraud).unwrap());
    let weights = Some(TermWeights::from_params(&LightingParams::from_scene(&scene)));
    let options = DiffOptions::default();
    let whole = diff(&phong, &gouraud, &options, weights).unwrap();
    assert!(whole.light_pools.is_some(), "the scene's point lights make pools");
    assert!(whole.highlights.as_ref().is_some_and(|h| !h.highlights.regions.is_empty()));
    let report = |d: &shading_study::Diff| to_json(&DiffReport::new(d, "phong", "gouraud", &options, 0.25));
    let expected = report(&whole);
    let expected_images = images(&whole, &Shown::of(&phong), &Shown::of(&gouraud), 0.25, ["gouraud", "phong"]);
    let unlit_rows = (0..phong.height)
        .take_while(|&y| (0..phong.width).all(|x| phong.terms.as_ref().unwrap()[phong.index(x, y)][3] == 0.0))
        .count();
    assert!(unlit_rows >= 1, "the first band of one row has no other lights' colour");
    for rows in [1, 7, 64, 200] {
        let mut banded = BandedDiff::new(phong.width, phong.height, &options, weights, true, true);
        let mut panels = [ReducedPanel::new(phong.width, phong.height), ReducedPanel::new(phong.width, phong.height)];
        for rows in bands_of(phong.height, rows) {
            let (p, g) = (band(&phong, rows.clone()), band(&gouraud, rows));
            banded.add_band(&p, &g).unwrap();
            panels[0].add_band(&p);
            panels[1].add_band(&g);
        }
        let (d, rgb) = banded.finish().unwrap();
        assert!(report(&d) == expected, "bands of {rows} rows: diff.json differs");
        let colours = rgb.unwrap();
        let [p_panel, g_panel] = panels;
        let (p_shown, g_shown) = (p_panel.finish(colours.reference), g_panel.finish(colours.test));
        let pictures = images(&d, &p_shown, &g_shown, 0.25, ["gouraud", "phong"]);
        assert!(pictures.heatmap == expected_images.heatmap, "bands of {rows}: heatmap");
        assert!(pictures.highlights == expected_images.highlights, "bands of {rows}: highlight overlay");
        assert!(pictures.composite == expected_images.composite, "bands of {rows}: composite");
    }
}

#[test]
fn a_tall_frames_reduced_panel_built_in_bands_is_the_whole_frames() {
    // Taller than the composite allows (reduced by ⌈2051 / 1024⌉ = 3, a last block of two
    // rows), with colours that do not round alike in 8 bits and in the block means.
    let (width, height) = (13u32, 2 * COMPOSITE_MAX_HEIGHT + 3);
    let color: Vec<[f32; 4]> = (0..width * height)
        .map(|i| {
            let (x, y) = ((i % width) as f32, (i / width) as f32);
            [(x * 0.071 + y * 0.0013) % 1.3, (y * 0.37).sin().abs(), 0.5 / (1.0 + x), 1.0]
        })
        .collect();
    let frame = Frame { width, height, color, terms: None };
    let whole = Shown::of(&frame);
    assert_eq!(whole.panel().dimensions(), (width.div_ceil(3), height.div_ceil(3)));
    for rows in [1, 2, 5, 1000] {
        let mut panel = ReducedPanel::new(width, height);
        for rows in bands_of(height, rows) {
            panel.add_band(&band(&frame, rows));
        }
        let shown = panel.finish(frame.to_rgb8());
        assert!(shown.panel() == whole.panel(), "bands of {rows} rows");
        assert!(shown.image == whole.image);
    }
    // Block means are not the 8-bit pixels' means: the panel is reduced from the floats.
    let first = frame.color[..3].iter().chain(&frame.color[13..16]).chain(&frame.color[26..29]);
    let mean = first.fold(0.0, |s, c| s + c[0].clamp(0.0, 1.0)) / 9.0;
    assert_eq!(whole.panel().get_pixel(0, 0)[0], shading_study::frame::to_level(mean));
}

#[test]
fn a_case_drawn_in_bands_writes_the_files_of_the_whole_frame_path() {
    // 4096 wide: the frame is drawn in bands of 227 rows (32 MiB of targets), and 1030 rows
    // tall, so the composite is reduced. "wide" keeps its frames (its subdivide 0 is the
    // sweep's reference for subdivide 1) and diffs them whole; "alone", the same scene as
    // its own reference, is diffed band by band as it is drawn.
    let dir = tempfile::tempdir().unwrap();
    let image = r#""image": { "width": 4096, "height": 1030 }"#;
    let suite = format!(
        r#"{{ "sweeps": [
            {{ "name": "wide", "scene": {{ {image} }}, "parameter": "object.subdivide", "values": [0, 1] }},
            {{ "name": "alone", "scene": {{ {image} }} }}
        ] }}"#
    );
    std::fs::write(dir.path().join("suite.json"), suite).unwrap();
    let out = dir.path().join("out");
    study()
        .args(["run", "--quiet", "--repetitions", "1", "--finalist-repetitions", "1", "--suite"])
        .arg(dir.path().join("suite.json"))
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let layout = shading_study::layout::RunLayout::new(&out);
    let (whole, banded) = (layout.case("wide/subdivide-0"), layout.case("alone"));
    let mut files = vec![whole.render(Gouraud), whole.render(Phong)];
    let diff = whole.diff();
    files.extend([diff.report(), diff.heatmap(), diff.highlights(), diff.composite()]);
    let banded_diff = banded.diff();
    let twins = [
        banded.render(Gouraud),
        banded.render(Phong),
        banded_diff.report(),
        banded_diff.heatmap(),
        banded_diff.highlights(),
        banded_diff.composite(),
    ];
    for (a, b) in files.iter().zip(&twins) {
        let (a_bytes, b_bytes) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
        assert!(a_bytes == b_bytes, "{} and {} differ", a.display(), b.display());
    }
    let composite = crate::common::png(&diff.composite(), None);
    assert!(composite.height() < 1030, "the composite is reduced ({} rows)", composite.height());
}

#[test]
fn a_band_that_does_not_continue_the_diff_is_refused_with_what_to_give() {
    let flat = |width, height, terms: bool| Frame {
        width,
        height,
        color: vec![[0.5, 0.5, 0.5, 1.0]; (width * height) as usize],
        terms: terms.then(|| vec![[0.5, 0.25, 0.5, 0.0]; (width * height) as usize]),
    };
    let options = DiffOptions { flip: false, ..DiffOptions::default() };
    let mut banded = BandedDiff::new(8, 5, &options, None, true, false);
    banded.add_band(&flat(8, 3, true), &flat(8, 3, true)).unwrap();
    let refused = |reference: Frame, test: Frame, banded: &mut BandedDiff| {
        banded.add_band(&reference, &test).unwrap_err().to_string()
    };
    let message = refused(flat(8, 3, true), flat(8, 3, true), &mut banded);
    assert_eq!(
        message,
        "a band of 8×3 at row 3 does not continue a 8×5 diff; give the frames' next rows at full width"
    );
    assert!(refused(flat(7, 2, true), flat(7, 2, true), &mut banded).starts_with("a band of 7×2 at row 3"));
    let message = refused(flat(8, 2, false), flat(8, 2, true), &mut banded);
    assert!(message.contains("(it has no lighting terms)"), "{message}");
    assert!(refused(flat(8, 2, true), flat(8, 1, true), &mut banded).starts_with("reference is 8×2 but test is 8×1"));
    // A refused band adds nothing: the diff still lacks its last two rows.
    let message = banded.finish().err().unwrap().to_string();
    assert_eq!(message, "the diff has 3 of its 5 rows; add every band before finishing it");
}
