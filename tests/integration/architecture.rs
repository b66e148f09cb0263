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
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(f, src)).collect();
    let (mut tops, mut inner) = (BTreeMap::new(), BTreeMap::new());
    for file in &files {
        let me = module_of(file, src);
        if me == ["lib"] || me == ["main"] {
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
    assert!(!tops.values().any(|uses| uses.contains("app")), "only the binary uses the application layer");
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
    let found = uses("use super::draw::text;\nuse crate::study::Thumbnails;\n#[cfg(test)]\nuse crate::app;", &me);
    assert!(found.contains(&("presentation".to_owned(), Some("draw".to_owned()))));
    // A type after the module (`crate::study::Thumbnails`) names the module only.
    assert!(found.contains(&("study".to_owned(), None)), "{found:?}");
    assert!(!found.iter().any(|(top, _)| top == "app"), "test modules do not count");
}

#[test]
fn the_binary_is_a_thin_shell() {
    let main = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/main.rs")).unwrap();
    let lines = main.lines().count();
    assert!(lines < 250, "src/main.rs has {lines} lines; move the work into src/app/");
}
