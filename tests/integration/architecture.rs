//! The layout holds: no two modules of src/ import each other, directly or around a loop,
//! neither top modules (src/a.rs, src/a/) nor the files of one folder; and the binary
//! stays a thin shell over the application layer.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// A source file's module path under src/ (`study/run`, `report` for report/mod.rs).
fn module_of(path: &Path, src: &Path) -> Vec<String> {
    let rel = path.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

/// The `a` (and `b`) of every `crate::a::b` and `super::b` outside test modules.
fn uses(text: &str, me: &[String]) -> BTreeSet<(String, Option<String>)> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let word = |s: &str| s.chars().take_while(|c| c.is_ascii_lowercase() || *c == '_').collect::<String>();
    let mut found = BTreeSet::new();
    for (k, _) in code.match_indices("crate::") {
        let rest = &code[k + "crate::".len()..];
        let top = word(rest);
        let sub = rest[top.len()..].strip_prefix("::").map(word).filter(|s| !s.is_empty());
        found.insert((top, sub));
    }
    for (k, _) in code.match_indices("super::") {
        let sub = word(&code[k + "super::".len()..]);
        match me {
            [top, _] => found.insert((top.clone(), Some(sub))),
            // Deeper, `super` is a folder inside the top module.
            [top, folder, _, ..] => found.insert((top.clone(), Some(folder.clone()))),
            _ => found.insert((sub, None)),
        };
    }
    found
}

fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The nodes of `graph` that reach themselves.
fn in_loops(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<String> {
    let mut looped = Vec::new();
    for start in graph.keys() {
        let (mut seen, mut stack) = (BTreeSet::new(), vec![start.clone()]);
        while let Some(node) = stack.pop() {
            for next in graph.get(&node).into_iter().flatten() {
                if next == start {
                    looped.push(start.clone());
                }
                if seen.insert(next.clone()) {
                    stack.push(next.clone());
                }
            }
        }
    }
    looped.dedup();
    looped
}

/// Which modules use which: top modules, and files inside one folder.
fn graphs(src: &Path) -> (BTreeMap<String, BTreeSet<String>>, BTreeMap<String, BTreeSet<String>>) {
    let mut files = Vec::new();
    sources(src, &mut files);
    // The binary is its own crate: its `crate::` is not the library's.
    files.retain(|f| !f.starts_with(src.join("bin")));
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(f, src)).collect();
    let (mut tops, mut inner) = (BTreeMap::new(), BTreeMap::new());
    for file in &files {
        let me = module_of(file, src);
        if me == ["lib"] {
            continue;
        }
        for (top, sub) in uses(&std::fs::read_to_string(file).unwrap(), &me) {
            if top != me[0] {
                tops.entry(me[0].clone()).or_insert_with(BTreeSet::new).insert(top);
            } else if let (Some(sub), [_, mine]) = (sub, me.as_slice()) {
                if &sub != mine && modules.contains(&vec![top.clone(), sub.clone()]) {
                    inner.entry(format!("{top}/{mine}")).or_insert_with(BTreeSet::new).insert(format!("{top}/{sub}"));
                }
            }
        }
    }
    (tops, inner)
}

#[test]
fn no_two_modules_import_each_other() {
    let (tops, files) = graphs(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    // The flow itself, spot-checked: the judging code never reaches up to the words.
    assert!(tops["study"].contains("report") && !tops["study"].contains("presentation"), "{:?}", tops["study"]);
    assert!(tops["presentation"].contains("study"), "{:?}", tops["presentation"]);
    assert!(!tops.values().any(|uses| uses.contains("jobs")), "the jobs are the top: nothing in the library uses them");
    assert_eq!(in_loops(&tops), Vec::<String>::new(), "{tops:#?}");
    assert_eq!(in_loops(&files), Vec::<String>::new(), "{files:#?}");
}

#[test]
fn a_planted_loop_is_found() {
    let mut graph = BTreeMap::new();
    graph.insert("study".to_owned(), BTreeSet::from(["report".to_owned()]));
    graph.insert("report".to_owned(), BTreeSet::from(["diff".to_owned()]));
    assert!(in_loops(&graph).is_empty());
    graph.insert("diff".to_owned(), BTreeSet::from(["study".to_owned()]));
    assert_eq!(in_loops(&graph), ["diff", "report", "study"]);
    let me = ["presentation".to_owned(), "heatmap".to_owned()];
    let found = uses("use super::draw::text;\nuse crate::study::Thumbnails;\n#[cfg(test)]\nuse crate::jobs;", &me);
    assert!(found.contains(&("presentation".to_owned(), Some("draw".to_owned()))));
    // A type after the module (`crate::study::Thumbnails`) names the module only.
    assert!(found.contains(&("study".to_owned(), None)), "{found:?}");
    assert!(!found.iter().any(|(top, _)| top == "jobs"), "test modules do not count");
}

#[test]
fn the_binary_is_a_thin_shell() {
    // Arguments, progress and printing: the work is the library's jobs.
    let bin = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/bin/shading-study");
    let mut files = Vec::new();
    sources(&bin, &mut files);
    let lines: usize = files.iter().map(|f| std::fs::read_to_string(f).unwrap().lines().count()).sum();
    assert!(lines < 900, "src/bin/shading-study has {lines} lines; move the work into src/jobs/");
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        for job in ["Context::new", "Renderer::new", "write_atomic", "run_suite("] {
            assert!(!text.contains(job), "{} calls {job}: that is a job's work (src/jobs/)", file.display());
        }
    }
}

/// No library module names the command line's parser or its progress bar: those are the
/// binary's, and a program calling the library gets neither.
#[test]
fn the_library_has_no_command_line() {
    let mut files = Vec::new();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    sources(&src, &mut files);
    for file in files.iter().filter(|f| !f.starts_with(src.join("bin"))) {
        let text = std::fs::read_to_string(file).unwrap();
        let before_tests = text.split("#[cfg(test)]").next().unwrap_or("");
        let code: String = before_tests.lines().filter(|l| !l.trim_start().starts_with("//")).collect();
        for word in ["clap::", "indicatif", "println!", "eprintln!"] {
            assert!(!code.contains(word), "{} uses {word}: the binary's, not the library's", file.display());
        }
    }
}

/// The names a file takes from `crate::study`: `crate::study::a`, `crate::study::{a, b as c}`.
fn study_names(text: &str) -> BTreeSet<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let ident = |s: &str| s.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect::<String>();
    let mut names = BTreeSet::new();
    for (k, _) in code.match_indices("crate::study::") {
        let rest = &code[k + "crate::study::".len()..];
        match rest.strip_prefix('{') {
            Some(list) => {
                let list = &list[..list.find('}').unwrap_or(list.len())];
                names.extend(list.split(',').map(|n| ident(n.trim())).filter(|n| !n.is_empty()));
            }
            None => {
                names.insert(ident(rest));
            }
        }
    }
    names
}

/// What the presentation may take from the study: names, constants, the fitted law over
/// decided answers and plain data. Deciding (choosing, judging a budget, ranking, noise)
/// stays in the study, whose results carry each decision; a page or a sentence that
/// decided again could disagree with the reports it sits beside.
const PRESENTATION_MAY_USE: [&str; 8] = [
    "parameter_name",
    "value_text",
    "RANKED_STATISTIC",
    "Thumbnails",
    "ViewPictures",
    "power_law",
    "required_edge_angles",
    "required_spacings",
];

#[test]
fn the_presentation_decides_nothing() {
    let mut files = Vec::new();
    sources(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src/presentation"), &mut files);
    assert!(files.len() > 5, "{files:?}");
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        for name in study_names(&text) {
            assert!(
                PRESENTATION_MAY_USE.contains(&name.as_str()),
                "{} takes `{name}` from the study: put what it decides in the study's results and read it there",
                file.display()
            );
        }
    }
    // The reader finds a judging function in a list, after a path, and behind `as`.
    let planted = "use crate::study::{parameter_name, decide};\nfn f() { crate::study::meets(c, b); }\n\
                   use crate::study::{failures as broken};";
    assert_eq!(
        study_names(planted),
        BTreeSet::from(["decide", "failures", "meets", "parameter_name"].map(String::from))
    );
}

#[test]
fn no_module_reaches_back_up_to_the_crate_root() {
    // The root only gathers the modules: a module that took a name from it (`crate::Error`)
    // would depend on everything the root re-exports, an arrow up past the whole house.
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    // The binary is its own crate, whose root declares its modules.
    files.retain(|f| !f.starts_with(src.join("bin")));
    let tops: BTreeSet<String> = files.iter().map(|f| module_of(f, &src)[0].clone()).collect();
    for file in &files {
        let me = module_of(file, &src);
        if me == ["lib"] {
            continue;
        }
        let found = uses(&std::fs::read_to_string(file).unwrap(), &me);
        let up: Vec<&String> = found.iter().map(|(top, _)| top).filter(|top| !tops.contains(*top)).collect();
        assert!(up.is_empty(), "{} uses the crate root's {up:?}: name the module instead", file.display());
    }
    let planted = uses("use crate::Error;\nuse crate::io::read_text;", &["study".to_owned()]);
    assert!(planted.iter().any(|(top, _)| !tops.contains(top)), "{planted:?}");
}

#[test]
fn every_module_is_in_the_table() {
    // docs/architecture.md's table names each top module once (`scene/`, `frame.rs`; a row
    // may name two): each name it gives exists, and each module of src/ has a row.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/architecture.md")).unwrap();
    let mut named = BTreeSet::new();
    for line in doc.lines().filter(|l| l.starts_with("| `")) {
        let first = line.split('|').nth(1).unwrap();
        for name in first.split('`').skip(1).step_by(2) {
            assert!(root.join("src").join(name).exists(), "docs/architecture.md names {name}, which src/ lacks");
            let top = name.split('/').next().unwrap_or(name);
            named.insert(top.trim_end_matches(".rs").to_owned());
        }
    }
    let mut files = Vec::new();
    sources(&root.join("src"), &mut files);
    let tops: BTreeSet<String> = files.iter().map(|f| module_of(f, &root.join("src"))[0].clone()).collect();
    let missing: Vec<&String> = tops.iter().filter(|t| *t != "lib" && !named.contains(*t)).collect();
    assert!(missing.is_empty(), "docs/architecture.md has no row for {missing:?}");
}

#[test]
fn the_crate_root_names_fewer_than_sixty_things() {
    // A user reads the root to learn what to call: the few types of each concept, and the
    // modules that hold the rest.
    let lib = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    let code: String = lib.lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n");
    let modules = code.lines().filter(|l| l.starts_with("pub mod ")).count();
    let items: usize = code
        .split("pub use ")
        .skip(1)
        .map(|u| {
            let list = &u[..u.find(';').unwrap()];
            match list.find('{') {
                Some(open) => {
                    list[open + 1..].trim_end_matches('}').split(',').filter(|i| !i.trim().is_empty()).count()
                }
                None => 1,
            }
        })
        .sum();
    assert!(modules >= 10 && items >= 20, "{modules} modules, {items} items: the count misread lib.rs");
    assert!(modules + items < 60, "the crate root names {modules} modules and {items} items");
}
