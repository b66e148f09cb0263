//! The set-up a newcomer follows: the README's one prerequisite line is the one CI runs.

/// The `apt-get …` command of a text: the first line (trimmed) that runs `apt-get install`.
fn install_line(text: &str) -> String {
    text.lines()
        .map(str::trim)
        .find(|l| l.contains("apt-get install"))
        .unwrap_or_else(|| panic!("no apt-get install line"))
        .to_owned()
}

#[test]
fn the_readme_prerequisite_line_is_what_ci_installs() {
    let readme = include_str!("../../README.md");
    let setup = &readme[readme.find("## Set-up").expect("a Set-up section")..];
    let readme_line = install_line(setup);
    let ci_line = install_line(include_str!("../../.ci/run"));
    assert_eq!(readme_line, ci_line, "README.md and .ci/run install different packages");
    // It covers what the tests use: both drivers, the browser and the glTF validator.
    for package in ["mesa-vulkan-drivers", "libegl-mesa0", "libgl1-mesa-dri", "chromium"] {
        assert!(readme_line.split_whitespace().any(|w| w == package), "the line lacks {package}");
    }
    assert!(readme_line.contains("npm ci --prefix tests/node"), "the line does not install tests/node");
}

#[test]
fn the_study_guides_example_suite_is_a_valid_suite() {
    let guide = include_str!("../../docs/study.md");
    let study = &guide[guide.find("## The study").expect("a study section")..];
    let start = study.find("```json\n").expect("an example suite") + "```json\n".len();
    let text = &study[start..start + study[start..].find("```").unwrap()];
    // As if it sat beside the built-in suites, whose scenes it names.
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/suites/example.json"));
    let suite = shading_study::SuiteFile::from_json(text, path).unwrap();
    let cases = suite.cases(path, |p| std::fs::read_to_string(p).map_err(|e| e.to_string()));
    assert_eq!(cases.len(), 1 + 4 * 2 + 3);
    for case in &cases {
        assert!(case.scene.is_ok(), "{}: {:?}", case.id, case.scene);
    }
    let light = cases.iter().find(|c| c.id == "light-around/direction.0--1").expect("the light sweep's first case");
    assert_eq!(light.scene.as_ref().unwrap().directional_light.direction, [-1.0, 0.5, -0.3]);
    for spec in &suite.refine {
        let views = suite.refine_views(spec, path, |p| std::fs::read_to_string(p).map_err(|e| e.to_string())).unwrap();
        assert_eq!(views.len(), if spec.sweep.is_some() { 3 } else { 1 });
    }
}
