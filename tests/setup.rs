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
    let readme = include_str!("../README.md");
    let setup = &readme[readme.find("## Set-up").expect("a Set-up section")..];
    let readme_line = install_line(setup);
    let ci_line = install_line(include_str!("../.ci/run"));
    assert_eq!(readme_line, ci_line, "README.md and .ci/run install different packages");
    // It covers what the tests use: both drivers and the browser.
    for package in ["mesa-vulkan-drivers", "libegl-mesa0", "libgl1-mesa-dri", "chromium"] {
        assert!(readme_line.split_whitespace().any(|w| w == package), "the line lacks {package}");
    }
}
