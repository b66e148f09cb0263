//! Suites: lists of sweeps declared in data (`assets/suites/*.json`), each a scene and
//! the parameter it varies, expanded into cases.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::report::Budget;
use crate::scene::{Scene, SceneError};
use crate::study::tradeoff::{show, ReferencePer};

/// A suite file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteFile {
    /// The error budget of the answers; fields left out keep their defaults, and `run`'s
    /// `--budget-*` flags override fields given here.
    #[serde(default)]
    pub budget: Budget,
    /// The sweeps, run in order.
    pub sweeps: Vec<Sweep>,
}

/// One sweep: a base scene and the values of one parameter (optionally crossed with a
/// second, drawn as separate series in plots).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Name, used as the output folder.
    pub name: String,
    /// The base scene: a path relative to the suite file, or an inline scene object.
    pub scene: SceneSource,
    /// Dotted path of the varied field in the scene JSON, e.g. `object.subdivide`; none
    /// for a single case.
    #[serde(default)]
    pub parameter: Option<String>,
    /// Its values.
    #[serde(default)]
    pub values: Vec<f64>,
    /// A second parameter, crossed with the first.
    #[serde(default)]
    pub series: Option<Series>,
    /// For a sweep that changes the mesh: the value whose Phong render is every
    /// configuration's reference (default: `object.subdivide` 0, the mesh as authored; for a
    /// shape's tessellation, the last value, the finest).
    #[serde(default)]
    pub reference: Option<f64>,
}

impl Sweep {
    /// Whether every value has its own reference or the sweep (each series) has one.
    pub fn reference_per(&self) -> ReferencePer {
        match &self.parameter {
            Some(p) if changes_mesh(p) => ReferencePer::Sweep,
            _ => ReferencePer::Value,
        }
    }

    /// The reference value of a sweep with one reference.
    pub fn reference_value(&self) -> Option<f64> {
        if self.reference_per() != ReferencePer::Sweep {
            return None;
        }
        self.reference.or_else(|| match self.parameter.as_deref() {
            Some("object.subdivide") => Some(0.0),
            _ => self.values.last().copied(),
        })
    }
}

/// Whether a parameter changes the tessellation of one surface (subdivision, a shape's
/// resolution) rather than what the scene looks like.
pub fn changes_mesh(path: &str) -> bool {
    path == "object.subdivide" || path.starts_with("object.mesh.")
}

/// The second parameter of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Series {
    /// Dotted path of the field.
    pub parameter: String,
    /// Its values.
    pub values: Vec<f64>,
}

/// Where a sweep's base scene comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SceneSource {
    /// A scene file, relative to the suite file.
    File(PathBuf),
    /// A scene written inline.
    Inline(serde_json::Map<String, Value>),
}

/// One case of a suite: a scene and where it sits in its sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseSpec {
    /// Unique id, also the output folder: `sweep/parameter-value[_series-value]`.
    pub id: String,
    /// The sweep it belongs to.
    pub sweep: String,
    /// The varied parameter and value, if any.
    pub parameter: Option<(String, f64)>,
    /// The series parameter and value, if any.
    pub series: Option<(String, f64)>,
    /// The scene, or why it could not be built.
    pub scene: Result<Scene, SceneError>,
    /// Id of the case whose Phong render is this case's reference: itself where each value
    /// is its own reference.
    pub reference: String,
    /// Whether the sweep has one reference per series or one per value.
    pub reference_per: ReferencePer,
}

/// The last part of a dotted path.
fn leaf(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}

/// Sets `path` (dotted) in a JSON object to `value`, creating objects on the way. A whole
/// number is written as an integer, so integer fields accept it.
fn set_path(root: &mut serde_json::Map<String, Value>, path: &str, value: f64) {
    let number = if value.fract() == 0.0 && value.abs() < 9e15 {
        Value::from(value as i64)
    } else {
        serde_json::Number::from_f64(value).map_or(Value::Null, Value::Number)
    };
    let mut parts = path.split('.').peekable();
    let mut object = root;
    while let Some(part) = parts.next() {
        if parts.peek().is_none() {
            object.insert(part.to_owned(), number);
            return;
        }
        let entry = object.entry(part.to_owned()).or_insert_with(|| Value::Object(Default::default()));
        if !entry.is_object() {
            *entry = Value::Object(Default::default());
        }
        object = entry.as_object_mut().expect("just made an object");
    }
}

impl SuiteFile {
    /// Parses a suite; `file` names it in errors and anchors relative scene paths.
    pub fn from_json(text: &str, file: &Path) -> Result<SuiteFile, SceneError> {
        let suite: SuiteFile = serde_json::from_str(text).map_err(|e| SceneError {
            file: file.display().to_string(),
            field: format!("line {} column {}", e.line(), e.column()),
            message: e.to_string(),
        })?;
        for (k, sweep) in suite.sweeps.iter().enumerate() {
            let error = |field: &str, message: String| SceneError {
                file: file.display().to_string(),
                field: format!("sweeps[{k}] ({}){field}", sweep.name),
                message,
            };
            if sweep.parameter.is_some() == sweep.values.is_empty() {
                return Err(error("", "give both `parameter` and `values`, or neither for a single case".into()));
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
                            show(value)
                        ),
                    ))
                }
                _ => {}
            }
        }
        Ok(suite)
    }

    /// The cases, in order; `read` loads a scene file's text. A case whose scene cannot be
    /// built carries the error, so the rest of the suite still runs.
    pub fn cases(&self, suite_file: &Path, read: impl Fn(&Path) -> Result<String, String>) -> Vec<CaseSpec> {
        let folder = suite_file.parent().unwrap_or(Path::new(""));
        let mut cases = Vec::new();
        for sweep in &self.sweeps {
            let (base, origin) = match &sweep.scene {
                SceneSource::File(path) => {
                    let path = folder.join(path);
                    let base = read(&path).and_then(|text| {
                        serde_json::from_str::<serde_json::Map<String, Value>>(&text).map_err(|e| e.to_string())
                    });
                    (base, path)
                }
                SceneSource::Inline(map) => (Ok(map.clone()), suite_file.to_owned()),
            };
            let values: Vec<Option<f64>> =
                if sweep.values.is_empty() { vec![None] } else { sweep.values.iter().copied().map(Some).collect() };
            let series: Vec<Option<f64>> = match &sweep.series {
                Some(s) => s.values.iter().copied().map(Some).collect(),
                None => vec![None],
            };
            let id_of = |value: Option<f64>, series_value: Option<f64>| {
                let parameter = sweep.parameter.clone().zip(value);
                let series = sweep.series.as_ref().map(|s| s.parameter.clone()).zip(series_value);
                let parts: Vec<String> = [&parameter, &series]
                    .iter()
                    .filter_map(|p| p.as_ref().map(|(path, v)| format!("{}-{}", leaf(path), show(*v))))
                    .collect();
                if parts.is_empty() {
                    sweep.name.clone()
                } else {
                    format!("{}/{}", sweep.name, parts.join("_"))
                }
            };
            for &series_value in &series {
                for &value in &values {
                    let parameter = sweep.parameter.clone().zip(value);
                    let series = sweep.series.as_ref().map(|s| s.parameter.clone()).zip(series_value);
                    let id = id_of(value, series_value);
                    let reference = match sweep.reference_value() {
                        Some(reference) => id_of(Some(reference), series_value),
                        None => id.clone(),
                    };
                    let scene = match &base {
                        Ok(base) => {
                            let mut json = base.clone();
                            for (path, v) in parameter.iter().chain(series.iter()) {
                                set_path(&mut json, path, *v);
                            }
                            Scene::from_json(&Value::Object(json).to_string(), &origin)
                        }
                        Err(message) => Err(SceneError {
                            file: origin.display().to_string(),
                            field: "scene".into(),
                            message: format!("cannot read the scene: {message}"),
                        }),
                    };
                    cases.push(CaseSpec {
                        id,
                        sweep: sweep.name.clone(),
                        parameter,
                        series,
                        scene,
                        reference,
                        reference_per: sweep.reference_per(),
                    });
                }
            }
        }
        cases
    }
}
