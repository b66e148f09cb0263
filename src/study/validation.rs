//! Reading a suite file and what it may say, checked before any work starts: suites come
//! from other people, and their names become paths. Names are single safe path
//! components, case ids never collide, every number is in range, and there is something
//! to do.

use std::path::Path;

use crate::layout::RESERVED;
use crate::report::ReferencePer;
use crate::scene::SceneError;
use crate::study::suite::{value_text, SuiteFile, Sweep};

impl SuiteFile {
    /// Parses a suite; `file` names it in errors and anchors relative scene paths.
    pub fn from_json(text: &str, file: &Path) -> Result<SuiteFile, SceneError> {
        let deserializer = &mut serde_json::Deserializer::from_str(text);
        let suite: SuiteFile = serde_path_to_error::deserialize(deserializer).map_err(|err| {
            // serde_path_to_error writes `?` for a position it cannot name.
            let path = err.path().to_string().replace(".?", "").replace('?', "");
            let inner = err.into_inner();
            let position = format!("line {} column {}", inner.line(), inner.column());
            let field = if path.is_empty() || path == "." { position } else { format!("{path} ({position})") };
            SceneError { file: file.display().to_string(), field, message: inner.to_string() }
        })?;
        check_sweeps(&suite, file)?;
        check_refinements(&suite, file)?;
        check_models(&suite, file)?;
        check_suite(&suite, file)?;
        Ok(suite)
    }
}

/// Each sweep's parameter, series and reference agree with one another.
fn check_sweeps(suite: &SuiteFile, file: &Path) -> Result<(), SceneError> {
    for (k, sweep) in suite.sweeps.iter().enumerate() {
        let error = |field: &str, message: String| SceneError {
            file: file.display().to_string(),
            field: format!("sweeps[{k}] ({}){field}", sweep.name),
            message,
        };
        if sweep.parameter.is_some() == sweep.values.is_empty() {
            return Err(error("", "give both `parameter` and `values`, or neither for a single case".into()));
        }
        if let Some(series) = &sweep.series {
            for (path, values) in &series.with {
                if values.len() != series.values.len() {
                    return Err(error(
                        &format!(".series.with.{path}"),
                        format!(
                            "has {} values for the series' {}; give one per series value",
                            values.len(),
                            series.values.len()
                        ),
                    ));
                }
            }
        }
        match (sweep.reference_per(), sweep.reference, sweep.reference_value()) {
            (ReferencePer::Value, Some(_), _) => {
                return Err(error(
                    ".reference",
                    format!(
                        "`{}` changes what the scene looks like, so each value is its own reference; \
                         remove `reference` (it applies to object.subdivide and object.mesh.… sweeps)",
                        sweep.parameter.as_deref().unwrap_or("a single case")
                    ),
                ))
            }
            (ReferencePer::Sweep, _, Some(value)) if !sweep.values.contains(&value) => {
                return Err(error(
                    ".reference",
                    format!(
                        "the reference value {} is not among `values`; add it there or declare another \
                         `reference`",
                        value_text(value)
                    ),
                ))
            }
            _ => {}
        }
    }
    Ok(())
}

/// Each refinement names a scene or one of the suite's sweeps.
fn check_refinements(suite: &SuiteFile, file: &Path) -> Result<(), SceneError> {
    for (k, spec) in suite.refine.iter().enumerate() {
        let error = |message: String| SceneError {
            file: file.display().to_string(),
            field: format!("refine[{k}] ({})", spec.name),
            message,
        };
        match (&spec.scene, &spec.sweep) {
            (Some(_), None) => {}
            (None, Some(name)) if suite.sweeps.iter().any(|s| &s.name == name) => {}
            (None, Some(name)) => {
                let names: Vec<&str> = suite.sweeps.iter().map(|s| s.name.as_str()).collect();
                return Err(error(format!("no sweep `{name}` in this suite; use one of {}", names.join(", "))));
            }
            _ => return Err(error("give either `scene` or `sweep`".into())),
        }
    }
    Ok(())
}

/// Each user model's name is a plain name and none of the built-in models'.
fn check_models(suite: &SuiteFile, file: &Path) -> Result<(), SceneError> {
    for name in suite.models.keys() {
        let error =
            |message: String| SceneError { file: file.display().to_string(), field: format!("models.{name}"), message };
        check_name(name).map_err(|why| error(format!("{why}; {}", name_rule())))?;
        if ["gouraud", "phong"].iter().any(|m| m.eq_ignore_ascii_case(name)) {
            return Err(error("names a built-in model; call yours something else".into()));
        }
    }
    Ok(())
}

/// The longest name (a sweep's, a refinement's, a case folder's) accepted.
pub const MAX_NAME: usize = 100;

/// The rule every name follows, as error messages state it.
pub fn name_rule() -> String {
    format!(
        "a name is 1 to {MAX_NAME} letters, digits, `-`, `_` or `.`, does not start with `.`, and is none of {}",
        RESERVED.join(", ")
    )
}

/// Whether `name` is a single safe path component by [`name_rule`]; the error says which
/// part of the rule it breaks.
pub fn check_name(name: &str) -> Result<(), String> {
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.');
    let broken = if name.is_empty() {
        "it is empty".to_owned()
    } else if name.chars().count() > MAX_NAME {
        format!("it has {} characters", name.chars().count())
    } else if let Some(c) = name.chars().find(|&c| !allowed(c)) {
        format!("it holds {c:?}")
    } else if name.starts_with('.') {
        "it starts with `.`".to_owned()
    } else if RESERVED.iter().any(|r| r.eq_ignore_ascii_case(name)) {
        "the output folder uses that name".to_owned()
    } else {
        return Ok(());
    };
    Err(format!("`{}` is not a usable name ({broken}); {}", shortened(name), name_rule()))
}

/// A name as a message quotes it: its first 40 characters and `…` when it is longer.
fn shortened(name: &str) -> String {
    if name.chars().count() > 48 {
        name.chars().take(40).chain(['…']).collect()
    } else {
        name.to_owned()
    }
}

/// Every rule of this module, in the order a reader fixes them: something to do, the
/// budget, the sweeps (names, values, case ids), the refinements.
fn check_suite(suite: &SuiteFile, file: &Path) -> Result<(), SceneError> {
    let fail = |field: String, message: String| SceneError { file: file.display().to_string(), field, message };
    if suite.sweeps.is_empty() && suite.refine.is_empty() && suite.plans.is_empty() && suite.libraries.is_empty() {
        return Err(fail(
            "sweeps".into(),
            "the suite has no sweeps and no refinements: nothing to do; add a sweep".into(),
        ));
    }
    if let Some((criterion, message)) = suite.budget.out_of_range() {
        return Err(fail(format!("budget.{criterion}"), message));
    }
    let sweep_names: Vec<&str> = suite.sweeps.iter().map(|s| s.name.as_str()).collect();
    unique_names(&sweep_names, "sweeps", "sweep").map_err(|(field, m)| fail(field, m))?;
    for (k, sweep) in suite.sweeps.iter().enumerate() {
        check_cases(sweep).map_err(|m| fail(format!("sweeps[{k}] ({})", sweep.name), m))?;
    }
    let refine_names: Vec<&str> = suite.refine.iter().map(|r| r.name.as_str()).collect();
    unique_names(&refine_names, "refine", "refinement").map_err(|(field, m)| fail(field, m))?;
    let plan_names: Vec<&str> = suite.plans.iter().map(|r| r.name.as_str()).collect();
    unique_names(&plan_names, "plans", "plan").map_err(|(field, m)| fail(field, m))?;
    for (k, spec) in suite.plans.iter().enumerate() {
        if let Some(levels) = spec.levels.filter(|&l| l > 4) {
            return Err(fail(format!("plans[{k}].levels"), format!("{levels} is too many levels; use 0..=4")));
        }
    }
    let library_names: Vec<&str> = suite.libraries.iter().map(|l| l.name.as_str()).collect();
    unique_names(&library_names, "libraries", "library").map_err(|(field, m)| fail(field, m))?;
    for (k, library) in suite.libraries.iter().enumerate() {
        if let Some(levels) = library.levels.filter(|&l| l > 4) {
            return Err(fail(format!("libraries[{k}].levels"), format!("{levels} is too many levels; use 0..=4")));
        }
        if library.scene.contains_key("gltf") {
            return Err(fail(
                format!("libraries[{k}].scene.gltf"),
                "each asset of the library is the scene's gltf in turn; leave `gltf` out".into(),
            ));
        }
        if library.assets.trim().is_empty() {
            return Err(fail(
                format!("libraries[{k}].assets"),
                "is empty; give a folder or a glob such as `props/*.glb`".into(),
            ));
        }
    }
    for (k, spec) in suite.refine.iter().enumerate() {
        let field = |part: &str| format!("refine[{k}]{part}");
        if let Some(v) = spec.max_vertices.filter(|&v| v < 3) {
            return Err(fail(field(".max_vertices"), format!("{v} cannot hold a triangle; give at least 3")));
        }
        if let Some(level) = spec.max_uniform_level.filter(|&l| l > 8) {
            return Err(fail(field(".max_uniform_level"), format!("{level} is too many levels; use 0..=8")));
        }
    }
    Ok(())
}

/// Each of the `list`'s names follows the rule, and none is an earlier one's: the error
/// names the field (`list[k].name`) and says why.
fn unique_names(names: &[&str], list: &str, what: &str) -> Result<(), (String, String)> {
    for (k, name) in names.iter().enumerate() {
        let field = format!("{list}[{k}].name");
        check_name(name).map_err(|m| (field.clone(), m))?;
        if let Some(first) = names[..k].iter().position(|other| other == name) {
            return Err((
                field,
                format!("`{name}` is also the name of {list}[{first}]; give each {what} its own name"),
            ));
        }
    }
    Ok(())
}

/// A sweep's case ids: each folder name follows the rule, and no two cases share one.
fn check_cases(sweep: &Sweep) -> Result<(), String> {
    let mut seen: Vec<(String, Option<f64>, Option<f64>)> = Vec::new();
    for (value, series) in sweep.case_keys() {
        let id = sweep.case_id(value, series);
        // Everything after `sweep/` is one folder name: a parameter whose last part holds a
        // `/` must not add levels (found by the suite fuzz target).
        if let Some(folder) = id.strip_prefix(&format!("{}/", sweep.name)) {
            check_name(folder).map_err(|m| format!("case {}: {m}", shortened(&id)))?;
        }
        if let Some((_, v, s)) = seen.iter().find(|(other, _, _)| *other == id) {
            let show = |v: Option<f64>, s: Option<f64>| {
                let series = s.map_or(String::new(), |s| format!(" (series {})", value_text(s)));
                v.map_or("the single case".to_owned(), |v| format!("value {v:?}")) + &series
            };
            return Err(format!(
                "{} and {} give the same case id `{id}`; give each case its own value",
                show(*v, *s),
                show(value, series)
            ));
        }
        seen.push((id, value, series));
    }
    Ok(())
}
