//! The report page in a real browser: Debian's Chromium, headless, loads index.html from
//! the file system and the page's own self-check records what it found into the DOM.

use std::path::Path;
use std::process::Command as Process;

const CHROMIUM: &str = "/usr/bin/chromium";

fn chromium(profile: &Path) -> Process {
    assert!(
        Path::new(CHROMIUM).exists(),
        "the browser test needs Debian's chromium at {CHROMIUM}: apt-get install chromium (.ci/run does)"
    );
    let mut command = Process::new(CHROMIUM);
    command
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking"])
        .args(["--disable-component-update", "--disable-sync", "--no-first-run"])
        .arg(format!("--user-data-dir={}", profile.display()));
    command
}

#[test]
fn the_index_page_loads_every_image_lists_every_case_and_flips_the_renders() {
    let out = tempfile::tempdir().unwrap();
    crate::common::study()
        .args(["run", "--suite", "quick", "--quiet", "--repetitions", "1", "--out"])
        .arg(out.path())
        .assert()
        .success();
    let page = out.path().join("index.html");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(!html.contains("http://") && !html.contains("https://"), "the page must not reach a network");

    let profile = tempfile::tempdir().unwrap();
    let dom = chromium(profile.path())
        .arg("--window-size=1280,800")
        .arg("--virtual-time-budget=10000")
        .arg("--dump-dom")
        .arg(format!("file://{}?selfcheck", page.display()))
        .output()
        .unwrap();
    assert!(dom.status.success(), "chromium failed: {}", String::from_utf8_lossy(&dom.stderr));
    let dom = String::from_utf8_lossy(&dom.stdout);
    let start = dom.find("<pre id=\"self-check\">").expect("the self-check element") + "<pre id=\"self-check\">".len();
    let end = start + dom[start..].find("</pre>").unwrap();
    let check: serde_json::Value = serde_json::from_str(&dom[start..end])
        .unwrap_or_else(|e| panic!("the page's self-check did not run ({e}): {:?}", &dom[start..end]));
    let images = check["images"].as_u64().unwrap();
    // Six cases with four pictures each, three plots (error by vertices, by GPU time, by
    // evaluations) and a filmstrip for each of two sweeps, and the refinement's heatmaps
    // before and after and its wireframe.
    assert_eq!(images, 6 * 4 + 2 * 4 + 3, "{check}");
    assert_eq!(check["loaded"].as_u64(), Some(images), "some images did not load: {check}");
    assert_eq!(check["rows"].as_u64(), Some(6), "{check}");
    assert_eq!(check["cases"].as_u64(), Some(6), "{check}");
    assert_eq!(check["toggled"], serde_json::Value::Bool(true), "the toggle did not swap the render: {check}");
    // Plots read at 100 % in a 1280-pixel window: their smallest text, as displayed, is at
    // least 12 CSS pixels.
    assert_eq!(check["plots"].as_u64(), Some(2 * 3), "{check}");
    let text = check["plot_text_px"].as_f64().unwrap_or_else(|| panic!("no plot measured: {check}"));
    assert!(text >= 12.0, "plot text shows at {text:.1} CSS pixels: {check}");
    // The page answers first: the answers, each sweep's filmstrip and figures, the
    // refinement, then the table of cases and each case.
    let order: Vec<String> =
        check["order"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_owned()).collect();
    let kind = |id: &str| id.split('-').next().unwrap().to_owned();
    let mut kinds: Vec<String> = order.iter().map(|id| kind(id)).collect();
    kinds.dedup();
    assert_eq!(kinds, ["answers", "sweep", "refine", "cases", "case"], "{order:?}");
    // One unit throughout: the table's p99 is the summary's in levels of 255.
    let summary: shading_study::SummaryReport =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap()).unwrap();
    // The answers table opens the first screen, one row per answer: a sweep with one
    // reference answers once, one whose values are each their own reference once per value,
    // and each refinement once; nothing stated in a sentence comes before it.
    let questions: usize = summary
        .sweeps
        .iter()
        .flat_map(|s| s.answers.iter().map(move |a| (s.reference_per, a)))
        .map(|(per, a)| match per {
            shading_study::report::ReferencePer::Sweep => 1,
            shading_study::report::ReferencePer::Value => {
                let mut values: Vec<String> =
                    a.answer.configurations.iter().map(|c| format!("{:?}", c.choice.value)).collect();
                values.sort();
                values.dedup();
                values.len()
            }
        })
        .sum();
    let expected_rows =
        questions + summary.refinements.len() + summary.plans.iter().map(|p| p.objects.len() + 1).sum::<usize>();
    assert!(expected_rows >= 3, "the quick suite has answers to show: {expected_rows}");
    assert_eq!(check["answer_rows"].as_u64(), Some(expected_rows as u64), "{check}");
    let top = check["answers_top"].as_f64().unwrap_or_else(|| panic!("no answers table: {check}"));
    // Headless Chromium's 1280×800 window shows a viewport of about 660 CSS pixels.
    let screen = check["viewport_height"].as_f64().unwrap();
    assert!(screen > 500.0, "{check}");
    assert!(top < 200.0, "the answers table starts {top} CSS pixels down, not at the top of the first screen: {check}");
    assert_eq!(check["sentences_above_answers"].as_u64(), Some(0), "{check}");
    let first = &summary.cases[0];
    let table = html.find("<table id=\"summary\"").expect("the table of cases");
    let row_start = table + html[table..].find(&format!(">{}</a></td>", first.id)).expect("the first case's row");
    let row = &html[row_start..row_start + html[row_start..].find("</tr>").unwrap()];
    let cells: Vec<&str> = row.split("<td>").skip(1).map(|c| c.trim_end_matches("</td>")).collect();
    assert_eq!(cells[2], format!("{:.1}", first.result().unwrap().p99 * 255.0), "{row}");

    let screenshot = out.path().join("index.png");
    let shot = chromium(profile.path())
        .arg("--window-size=1280,1600")
        .arg(format!("--screenshot={}", screenshot.display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap();
    assert!(shot.status.success(), "{}", String::from_utf8_lossy(&shot.stderr));
    let image = image::open(&screenshot).unwrap();
    assert_eq!((image.width(), image.height()), (1280, 1600));
}
