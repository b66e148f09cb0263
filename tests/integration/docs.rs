//! The README and the guides say what runs: every command in a ```sh block runs here, in a
//! temporary folder, with the exit code its `# exits N` gives (0 otherwise); the lines of a
//! ```text output block after it appear in what it printed, numbers aside; a ```sh ci block
//! is what .ci/run itself runs; and every relative link leads to a file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// A fenced block of a Markdown file: its info string and its lines.
#[derive(Debug, Clone, PartialEq)]
struct Block {
    info: String,
    lines: Vec<String>,
}

fn blocks(text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut open: Option<Block> = None;
    for line in text.lines() {
        match (&mut open, line.strip_prefix("```")) {
            (None, Some(info)) => open = Some(Block { info: info.trim().to_owned(), lines: vec![] }),
            (Some(_), Some(_)) => out.push(open.take().unwrap()),
            (Some(b), None) => b.lines.push(line.to_owned()),
            (None, None) => {}
        }
    }
    out
}

/// The README and every guide.
fn documents() -> Vec<PathBuf> {
    let mut files = vec![Path::new(ROOT).join("README.md")];
    let mut guides: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    guides.sort();
    files.extend(guides);
    files
}

/// The commands of a ```sh block, each with the exit code it expects.
fn commands(block: &Block) -> Vec<(String, i32)> {
    block
        .lines
        .iter()
        .map(|l| l.trim())
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| {
            let code = l.split("# exits ").nth(1).map_or(0, |n| n.trim().parse().expect("# exits N"));
            (l.to_owned(), code)
        })
        .collect()
}

/// A line with every number made `#`, so output matches across drivers and runs.
fn shape(line: &str) -> String {
    let mut out = String::new();
    let mut in_number = false;
    for c in line.trim().chars() {
        let digit = c.is_ascii_digit() || (in_number && c == '.');
        if digit && !in_number {
            out.push('#');
        } else if !digit {
            out.push(c);
        }
        in_number = digit;
    }
    out.trim_end_matches('.').to_owned()
}

/// Whether `shown` (`…` standing for any text) matches a line of `printed`.
fn printed_line(shown: &str, printed: &str) -> bool {
    let pieces: Vec<String> = shown.split('…').map(shape).collect();
    printed.lines().map(shape).any(|line| matches(&pieces, &line))
}

/// Whether `line` is `pieces` with any text between them: it starts with the first and
/// ends with the last.
fn matches(pieces: &[String], line: &str) -> bool {
    let Some((first, others)) = pieces.split_first() else { return line.is_empty() };
    let Some(mut rest) = line.strip_prefix(first.as_str()) else { return false };
    let Some((last, middle)) = others.split_last() else { return rest.is_empty() };
    for piece in middle {
        match rest.find(piece.as_str()) {
            Some(at) => rest = &rest[at + piece.len()..],
            None => return false,
        }
    }
    rest.ends_with(last.as_str())
}

/// Stand-ins on the PATH: `shading-study` is the binary under test, the default suite
/// becomes the quick one with one repetition (the default study takes a minute on a
/// release build); `cargo run --release [-- ARGS]` is `shading-study ARGS`.
fn stand_ins(dir: &Path) {
    let study = format!(
        "#!/usr/bin/env bash\nargs=(\"$@\")\n[ ${{#args[@]}} -eq 0 ] && args=(run)\n\
         if [ \"${{args[0]}}\" = run ]; then\n  for k in \"${{!args[@]}}\"; do [ \"${{args[$k]}}\" = default ] && args[$k]=quick; done\n  \
         [[ \" ${{args[*]}} \" == *\" --suite \"* ]] || args+=(--suite quick)\n  args+=(--repetitions 1 --finalist-repetitions 2)\nfi\n\
         exec {} \"${{args[@]}}\"\n",
        env!("CARGO_BIN_EXE_shading-study")
    );
    let cargo = "#!/usr/bin/env bash\nif [ \"$1 $2\" = \"run --release\" ]; then shift 2; [ \"$1\" = -- ] && shift; exec shading-study \"$@\"; fi\n\
                 echo \"the docs test runs only 'cargo run --release'; mark other cargo commands 'sh ci'\" >&2; exit 97\n";
    for (name, text) in [("shading-study", study.as_str()), ("cargo", cargo)] {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
}

/// A folder to run a document's commands in: the inputs they name, read-only by link, and
/// a `reports/` of its own beside the committed baseline.
fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for input in ["assets", "examples"] {
        std::os::unix::fs::symlink(Path::new(ROOT).join(input), dir.path().join(input)).unwrap();
    }
    std::fs::create_dir(dir.path().join("reports")).unwrap();
    std::os::unix::fs::symlink(Path::new(ROOT).join("reports/baseline"), dir.path().join("reports/baseline")).unwrap();
    dir
}

#[test]
fn every_command_in_the_readme_and_the_guides_runs_and_prints_what_they_show() {
    let bin = tempfile::tempdir().unwrap();
    stand_ins(bin.path());
    let path = format!("{}:{}", bin.path().display(), std::env::var("PATH").unwrap_or_default());
    let ci = std::fs::read_to_string(Path::new(ROOT).join(".ci/run")).unwrap();
    let mut ran: BTreeMap<String, usize> = BTreeMap::new();
    for file in documents() {
        let name = file.strip_prefix(ROOT).unwrap().display().to_string();
        let text = std::fs::read_to_string(&file).unwrap();
        let work = workspace();
        let mut last: Option<(String, String)> = None;
        for block in blocks(&text) {
            let tags: Vec<&str> = block.info.split_whitespace().collect();
            match tags.as_slice() {
                ["sh", "ci"] => {
                    for (command, _) in commands(&block) {
                        assert!(ci.lines().any(|l| l.trim() == command), "{name}: `{command}` is not in .ci/run");
                    }
                }
                ["sh"] => {
                    for (command, code) in commands(&block) {
                        let output = Command::new("bash")
                            .args(["-c", &command])
                            .current_dir(work.path())
                            .env("PATH", &path)
                            .output()
                            .unwrap();
                        let printed = format!(
                            "{}{}",
                            String::from_utf8_lossy(&output.stdout),
                            String::from_utf8_lossy(&output.stderr)
                        );
                        assert_eq!(output.status.code(), Some(code), "{name}: `{command}` printed:\n{printed}");
                        *ran.entry(name.clone()).or_default() += 1;
                        last = Some((command, printed));
                    }
                }
                ["text", "output"] => {
                    let (command, printed) = last.as_ref().unwrap_or_else(|| panic!("{name}: output before a command"));
                    for shown in block.lines.iter().filter(|l| !l.trim().is_empty()) {
                        assert!(
                            printed_line(shown, printed),
                            "{name}: `{command}` did not print\n  {shown}\nit printed:\n{printed}"
                        );
                    }
                }
                [first, ..] if *first == "sh" || *first == "bash" || *first == "console" || *first == "shell" => {
                    panic!(
                        "{name}: a ```{} block: use ```sh (run by this test) or ```sh ci (run by .ci/run)",
                        block.info
                    )
                }
                _ => {}
            }
        }
    }
    // No command hides in an indented block, where this test would not see it.
    for file in documents() {
        for (k, line) in std::fs::read_to_string(&file).unwrap().lines().enumerate() {
            let code = line.strip_prefix("    ").map(str::trim_start).unwrap_or("");
            assert!(
                !["shading-study ", "cargo ", "bash "].iter().any(|c| code.starts_with(c)),
                "{}:{}: a command in an indented block: put it in a ```sh block",
                file.display(),
                k + 1
            );
        }
    }
    // The README shows at least its seven jobs, the guides their own.
    assert!(ran.get("README.md").copied().unwrap_or(0) >= 9, "{ran:?}");
}

#[test]
fn every_relative_link_in_the_readme_and_the_guides_leads_to_a_file() {
    for file in documents() {
        let text = std::fs::read_to_string(&file).unwrap();
        let dir = file.parent().unwrap();
        for (k, _) in text.match_indices("](") {
            let target = &text[k + 2..];
            let target = &target[..target.find(')').unwrap_or(target.len())];
            let target = target.split('#').next().unwrap();
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            assert!(dir.join(target).exists(), "{}: the link {target} leads nowhere", file.display());
        }
    }
}

#[test]
fn shown_output_matches_numbers_aside_and_ellipses_stand_for_any_text() {
    let printed = "iteration 6: 10909 vertices, 21715 triangles: meets the budget\nwrote 6 cases to out";
    assert!(printed_line("iteration 4: 8632 vertices, 17161 triangles: meets the budget", printed));
    assert!(printed_line("wrote 102 cases …", printed));
    assert!(printed_line("iteration …: meets the budget", printed));
    assert!(!printed_line("iteration 6: 10909 vertices, 21715 triangles: breaks the budget", printed));
    assert!(!printed_line("wrote 6 cases", printed), "a shown line without … is the whole line");
    assert!(!printed_line("cases to out", printed), "a shown line starts where the printed one does");
    let nested = "42 rows compared: 0 worse (llvmpipe (LLVM 15.0.6, 256 bits) on gl vs baseline on vulkan)";
    assert!(printed_line("42 rows compared: 0 worse (…)", nested), "the last piece ends the line");
    assert!(!printed_line("42 rows compared: 0 worse (…) on vulkan", nested));
    let md = "text\n```sh\nshading-study check   # exits 1\n# a comment\n```\n```text output\nok\n```\n";
    let found = blocks(md);
    assert_eq!(found.len(), 2);
    assert_eq!(commands(&found[0]), [("shading-study check   # exits 1".to_owned(), 1)]);
    assert_eq!(found[1], Block { info: "text output".into(), lines: vec!["ok".into()] });
}
