#![no_main]
//! Any bytes as a suite file: parsing and every check return a suite or an error, never
//! panic, and a suite that passes expands into cases whose ids are unique, plain names.

use std::collections::HashSet;
use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let file = Path::new("fuzz/suite.json");
    let Ok(suite) = shading_study::SuiteFile::from_json(text, file) else { return };
    // Scene files cannot be read here: those cases carry an error, the inline ones build.
    let cases = suite.cases(file, |p| Err(format!("{}: no files while fuzzing", p.display())));
    let mut ids = HashSet::new();
    for case in &cases {
        assert!(ids.insert(case.id.clone()), "two cases share the id {}", case.id);
        for part in case.id.split('/') {
            assert!(shading_study::study::check_name(part).is_ok(), "case id {} has a part {part:?}", case.id);
        }
    }
    for spec in &suite.refine {
        let _ = suite.refine_views(spec, file, |p| Err(format!("{}: no files", p.display())));
    }
});
