//! `merge`: shards of one study combined into everything one run writes. The shards are
//! checked against each other and against the suite before anything is written.

use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::gpu::{Context, Renderer};
use crate::io::{check_plain_tree, copy_tree, create_dir, read_text};
use crate::jobs::inputs::{builtin_or_file_suite, LoadedSuite};
use crate::jobs::progress::Progress;
use crate::jobs::run::study_options;
use crate::jobs::write::{inside, write_run};
use crate::layout::RunLayout;
use crate::presentation::state_answers;
use crate::report::{
    CaseSummary, CaseTimings, FinalistRound, MergedShards, ShardReport, Stages, SummaryReport, TimingsReport,
    SHARD_SCHEMA, SUMMARY_SCHEMA, TIMINGS_SCHEMA,
};
use crate::shard::{case_key, plan_key, refinement_key, shard_of};
use crate::study::{
    answers, measure_finalists, thumbnails_from_bytes, CaseSpec, Silent, StudyOptions, SuiteOutcome, Thumbnails,
};

/// What `merge` is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeSettings {
    /// The shards' folders.
    pub shards: Vec<PathBuf>,
    /// The output folder.
    pub out: PathBuf,
    /// The suite, where it is not where the shards record it.
    pub suite: Option<String>,
    /// Measure the finalists again here (answers by GPU time) instead of ranking by
    /// evaluations.
    pub measure: bool,
}

/// A shard as read: its folder and its report.
struct ReadShard {
    dir: PathBuf,
    report: ShardReport,
}

/// Checks the shards, combines them and writes the merged run into `settings.out`.
pub fn merge(settings: &MergeSettings, progress: &dyn Progress) -> Result<SuiteOutcome, Error> {
    let shards = settings.shards.iter().map(|dir| read_shard(dir)).collect::<Result<Vec<_>, _>>()?;
    check_same_study(&shards)?;
    check_complete(&shards)?;
    let base = &shards[0].report;
    let (loaded, cases) = suite_of_shards(settings, &shards)?;
    let Gathered { summaries, timings: case_timings, thumbnails } = gather_cases(&shards, &cases)?;
    let count = base.shard.count;
    let refinement_names: Vec<&str> = loaded.suite.refine.iter().map(|r| r.name.as_str()).collect();
    let refinements = gather_named(&shards, &refinement_names, refinement_key, "refinement", |report, name| {
        let summary = report.summary.refinements.iter().find(|r| r.name == name)?;
        Some((summary.clone(), report.timings.refinements.iter().find(|r| r.name == name)?.clone()))
    })?;
    let plan_names: Vec<&str> = loaded.suite.plans.iter().map(|p| p.name.as_str()).collect();
    let plans = gather_named(&shards, &plan_names, plan_key, "plan", |report, name| {
        let summary = report.summary.plans.iter().find(|p| p.name == name)?;
        Some((summary.clone(), report.timings.plans.iter().find(|p| p.name == name)?.clone()))
    })?;

    let options = study_options(&base.settings, base.summary.budget, None);
    let (finalists, measured_on) = if settings.measure {
        measure_again(progress, &cases, &summaries, &case_timings, &options)?
    } else {
        (Vec::new(), None)
    };
    // Without a measurement of its own, the merge ranks by evaluations: the shards' GPU
    // times were measured apart, perhaps on different machines.
    let ranking_timings: Vec<CaseTimings> = match measured_on {
        Some(_) => case_timings.clone(),
        None => case_timings.iter().map(|t| CaseTimings { passes: Vec::new(), ..t.clone() }).collect(),
    };
    let (mut sweeps, timed) = answers(&cases, &summaries, &ranking_timings, &finalists, &options.budget);
    crate::study::model_answers(&mut sweeps, &summaries, &options.budget);
    let failed = summaries.iter().filter(|s| !s.ran()).count();
    let mut summary = SummaryReport {
        schema: SUMMARY_SCHEMA.to_owned(),
        suite: base.summary.suite.clone(),
        adapter: base.summary.adapter.clone(),
        budget: base.summary.budget,
        cases: summaries,
        sweeps,
        refinements: refinements.iter().map(|(r, _)| r.clone()).collect(),
        plans: plans.iter().map(|(p, _)| p.clone()).collect(),
        libraries: Vec::new(),
    };
    summary.libraries = crate::study::library_tables(&loaded.libraries, &summary.plans);
    let mut timings = TimingsReport {
        schema: TIMINGS_SCHEMA.to_owned(),
        adapter: base.timings.adapter.clone(),
        wall_ms: shards.iter().map(|s| s.report.timings.wall_ms).sum(),
        stages: Stages::total(&case_timings),
        cases: case_timings,
        finalists,
        answers: timed,
        refinements: refinements.into_iter().map(|(_, t)| t).collect(),
        plans: plans.into_iter().map(|(_, t)| t).collect(),
        models: shards.iter().flat_map(|s| s.report.timings.models.iter().cloned()).collect(),
        merged: Some(MergedShards { shards: count, finalists_measured: measured_on.is_some() }),
    };
    state_answers(&mut summary, &mut timings);
    say_how_measured(&mut timings, measured_on.as_deref());
    let outcome = SuiteOutcome { summary, timings, thumbnails, failed };
    let layout = RunLayout::new(&settings.out);
    let folders = folders_to_copy(&shards, &outcome.summary, &layout)?;
    create_dir(layout.root())?;
    for (from, to) in folders {
        copy_tree(&from, &to)?;
    }
    write_run(&layout, &outcome, &base.stability)?;
    Ok(outcome)
}

/// The suite the shards ran, read again here and checked to be the same (by its content
/// hash), with its cases; and an output folder that is none of the shards'.
fn suite_of_shards(settings: &MergeSettings, shards: &[ReadShard]) -> Result<(LoadedSuite, Vec<CaseSpec>), Error> {
    let base = &shards[0].report;
    let source = settings.suite.clone().unwrap_or_else(|| base.suite.source.clone());
    let read = builtin_or_file_suite(&source).and_then(|l| l.with_libraries(base.settings.skip_bad));
    let loaded =
        crate::jobs::within(read, || "the shards' suite (give it with --suite where it is elsewhere here)".to_owned())?;
    let cases = loaded.checked_cases()?;
    let hash = loaded.content_hash(&cases);
    if hash != base.suite.sha256 {
        return Err(Error::Input(format!(
            "suite {source}: its content (sha256 {}) is not what the shards ran ({}); merge with the suite they ran, \
             or give it with --suite",
            &hash[..12],
            &base.suite.sha256[..12]
        )));
    }
    for shard in shards {
        if is_same_folder(&shard.dir, &settings.out) {
            return Err(Error::Input(format!(
                "--out {}: it is a shard's folder; merge into another folder",
                settings.out.display()
            )));
        }
    }
    Ok((loaded, cases))
}

/// The finalists measured again together on this machine's adapter, and its name.
fn measure_again(
    progress: &dyn Progress,
    cases: &[CaseSpec],
    summaries: &[CaseSummary],
    case_timings: &[CaseTimings],
    options: &StudyOptions,
) -> Result<(Vec<FinalistRound>, Option<String>), Error> {
    let ctx = Context::new()?;
    let renderer = Renderer::new(&ctx)?;
    progress.say(&format!("measuring the finalists again together on {}", ctx.report.name));
    let rounds = measure_finalists(&ctx, &renderer, cases, summaries, case_timings, options, &Silent);
    Ok((rounds, Some(ctx.report.name)))
}

/// Each timed answer says where its GPU times come from: the merge's own measurement on
/// `measured_on`, or the shards' apart.
fn say_how_measured(timings: &mut TimingsReport, measured_on: Option<&str>) {
    for answer in &mut timings.answers {
        let round = timings.finalists.iter().any(|f| f.sweep == answer.sweep && f.series_value == answer.series_value);
        answer.statement.push_str(&match (measured_on, round) {
            (Some(adapter), true) => format!(" (finalists measured again together by merge on {adapter})"),
            (Some(_), false) => " (nothing for merge to measure again: at most one configuration meets the budget \
                                 per question)"
                .to_owned(),
            (None, _) => "; the shards' GPU times were measured apart and do not compare (merge --measure \
                          measures the finalists together)"
                .to_owned(),
        });
    }
}

fn read_shard(dir: &Path) -> Result<ReadShard, Error> {
    let layout = RunLayout::new(dir);
    let path = layout.shard_report();
    if !path.is_file() {
        return Err(Error::Input(format!(
            "{}: no shard.json; the shard did not finish or this is not a shard's folder; run it again with \
             `run --shard I/N --out {}`",
            dir.display(),
            dir.display()
        )));
    }
    let text = read_text(&path)?;
    let schema = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v.get("schema").and_then(|s| s.as_str()).map(str::to_owned));
    if schema.as_deref() != Some(SHARD_SCHEMA) {
        return Err(Error::Input(format!(
            "{}: schema {} is not {SHARD_SCHEMA}; run the shard again with this version",
            path.display(),
            schema.unwrap_or_else(|| "missing".into())
        )));
    }
    let report: ShardReport = {
        let mut de = serde_json::Deserializer::from_str(&text);
        serde_path_to_error::deserialize(&mut de)
            .map_err(|e| Error::Input(format!("{}: {}: {}", path.display(), e.path(), e.inner())))?
    };
    let version = env!("CARGO_PKG_VERSION");
    if report.version != version {
        return Err(Error::Input(format!(
            "{}: written by shading-study {}, this is {version}; merge with the version that ran the shards",
            path.display(),
            report.version
        )));
    }
    Ok(ReadShard { dir: dir.to_owned(), report })
}

/// Shards of one study share the suite, the adapter, the count and the settings.
fn check_same_study(shards: &[ReadShard]) -> Result<(), Error> {
    let first = &shards[0];
    for other in &shards[1..] {
        let (a, b) = (&first.report, &other.report);
        let differs: Option<(&str, String, String)> = if a.suite.sha256 != b.suite.sha256 {
            Some((
                "suite",
                format!("{} ({})", a.suite.source, &a.suite.sha256[..12]),
                format!("{} ({})", b.suite.source, &b.suite.sha256[..12]),
            ))
        } else if a.summary.adapter != b.summary.adapter {
            Some(("adapter", adapter_text(&a.summary.adapter), adapter_text(&b.summary.adapter)))
        } else if a.shard.count != b.shard.count {
            Some(("shard count", a.shard.count.to_string(), b.shard.count.to_string()))
        } else if a.settings != b.settings || a.summary.budget != b.summary.budget {
            Some((
                "settings (repetitions, threshold, scale, FLIP, budget)",
                format!("{:?}", a.settings),
                format!("{:?}", b.settings),
            ))
        } else {
            None
        };
        if let Some((what, x, y)) = differs {
            return Err(Error::Input(format!(
                "shards of different studies: {} has {what} {x}, {} has {y}; merge the shards of one run",
                first.dir.display(),
                other.dir.display()
            )));
        }
    }
    Ok(())
}

fn adapter_text(adapter: &crate::gpu::AdapterReport) -> String {
    format!("{} ({}, driver {})", adapter.name, adapter.backend, adapter.driver)
}

/// Every shard of the count given once.
fn check_complete(shards: &[ReadShard]) -> Result<(), Error> {
    let count = shards[0].report.shard.count;
    for (k, a) in shards.iter().enumerate() {
        if let Some(b) = shards[..k].iter().find(|b| b.report.shard.index == a.report.shard.index) {
            return Err(Error::Input(format!(
                "shard {} given twice: {} and {}; give each shard once",
                a.report.shard,
                b.dir.display(),
                a.dir.display()
            )));
        }
    }
    let missing: Vec<String> = (1..=count)
        .filter(|i| !shards.iter().any(|s| s.report.shard.index == *i))
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(Error::Input(format!(
            "shard{} {} missing; give every shard's folder (run the missing ones with `run --shard I/{count}`)",
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", ")
        )));
    }
    Ok(())
}

/// The shard that runs `key`.
fn owner<'a>(shards: &'a [ReadShard], key: &str, count: u32) -> &'a ReadShard {
    let index = shard_of(key, count);
    shards.iter().find(|s| s.report.shard.index == index).expect("every shard is present")
}

fn not_in_shard(shard: &ReadShard, what: &str) -> Error {
    Error::Input(format!(
        "{}: shard {} should hold {what} but does not; run that shard again",
        shard.dir.display(),
        shard.report.shard
    ))
}

/// Each of `names` (refinements or plans, `what`), in suite order, as `pick` finds it in
/// the report of the shard its key (`key`) names.
fn gather_named<T>(
    shards: &[ReadShard],
    names: &[&str],
    key: fn(&str) -> String,
    what: &str,
    pick: impl Fn(&ShardReport, &str) -> Option<T>,
) -> Result<Vec<T>, Error> {
    let count = shards[0].report.shard.count;
    names
        .iter()
        .map(|name| {
            let shard = owner(shards, &key(name), count);
            pick(&shard.report, name).ok_or_else(|| not_in_shard(shard, &format!("{what} {name}")))
        })
        .collect()
}

/// Each suite case's summary, timings and thumbnails from the shard that ran it, in suite
/// order; a shard holding a case that is not its own, or not in the suite, is refused.
fn gather_cases(shards: &[ReadShard], cases: &[CaseSpec]) -> Result<Gathered, Error> {
    let count = shards[0].report.shard.count;
    let mut thumbnails_of = Vec::with_capacity(shards.len());
    for shard in shards {
        let held = &shard.report.summary.cases;
        for case in held {
            let key = case_key(&case.id);
            if !cases.iter().any(|c| c.id == case.id) || shard_of(&key, count) != shard.report.shard.index {
                return Err(Error::Input(format!(
                    "{}: holds case {}, which is not shard {}'s in this suite; merge the shards of one run",
                    shard.dir.display(),
                    case.id,
                    shard.report.shard
                )));
            }
        }
        let path = RunLayout::new(&shard.dir).thumbnails();
        let bytes = std::fs::read(&path).map_err(|cause| crate::io::IoError::Read {
            path: path.clone(),
            cause,
            hint: "; run the shard again",
        })?;
        let thumbs = thumbnails_from_bytes(&bytes, held.len())
            .map_err(|e| Error::Input(format!("{}: {e}; run the shard again", path.display())))?;
        thumbnails_of.push(thumbs);
    }
    let mut summaries = Vec::with_capacity(cases.len());
    let mut timings = Vec::with_capacity(cases.len());
    let mut thumbnails = Vec::with_capacity(cases.len());
    for case in cases {
        let index = shard_of(&case_key(&case.id), count);
        let k = shards.iter().position(|s| s.report.shard.index == index).expect("every shard is present");
        let shard = &shards[k].report;
        let at = shard.summary.cases.iter().position(|c| c.id == case.id);
        let timing = shard.timings.cases.iter().find(|t| t.id == case.id);
        let (Some(at), Some(timing)) = (at, timing) else {
            return Err(not_in_shard(&shards[k], &format!("case {}", case.id)));
        };
        summaries.push(shard.summary.cases[at].clone());
        timings.push(timing.clone());
        thumbnails.push(thumbnails_of[k][at].clone());
    }
    Ok(Gathered { summaries, timings, thumbnails })
}

/// The suite's cases as the shards ran them, in suite order.
struct Gathered {
    summaries: Vec<CaseSummary>,
    timings: Vec<CaseTimings>,
    thumbnails: Vec<Option<Thumbnails>>,
}

/// A folder a shard wrote, which the merge copies.
enum Folder<'a> {
    Case(&'a str),
    Refinement(&'a str),
    Plan(&'a str),
}

impl Folder<'_> {
    /// Which shard ran it: the key its name hashes from.
    fn key(&self) -> String {
        match self {
            Folder::Case(id) => case_key(id),
            Folder::Refinement(name) => refinement_key(name),
            Folder::Plan(name) => plan_key(name),
        }
    }

    fn path(&self, layout: &RunLayout) -> PathBuf {
        match self {
            Folder::Case(id) => layout.case(id).dir().to_owned(),
            Folder::Refinement(name) => layout.refinement(name).dir().to_owned(),
            Folder::Plan(name) => layout.plan(name).dir().to_owned(),
        }
    }
}

/// Each case's, refinement's and plan's folder in the shard that wrote it and in `out`,
/// checked: inside both folders, and plain folders and files all the way down, so the copy
/// reads nothing outside the shard.
fn folders_to_copy(
    shards: &[ReadShard],
    summary: &SummaryReport,
    out: &RunLayout,
) -> Result<Vec<(PathBuf, PathBuf)>, Error> {
    let count = shards[0].report.shard.count;
    let folders = (summary.cases.iter().filter(|c| c.ran()).map(|c| Folder::Case(&c.id)))
        .chain(summary.refinements.iter().map(|r| Folder::Refinement(&r.name)))
        .chain(summary.plans.iter().map(|p| Folder::Plan(&p.name)));
    let mut pairs = Vec::new();
    for folder in folders {
        let shard = RunLayout::new(&owner(shards, &folder.key(), count).dir);
        let (from, to) = (folder.path(&shard), folder.path(out));
        inside(&shard, &from)?;
        inside(out, &to)?;
        let mut below = shard.root().to_owned();
        for part in from.strip_prefix(shard.root()).unwrap_or(&from).components() {
            below.push(part);
            if std::fs::symlink_metadata(&below).is_ok_and(|m| !m.is_dir()) {
                return Err(Error::Input(format!(
                    "{}: not a plain folder (a link?), where a shard writes plain folders; run the shard again",
                    below.display()
                )));
            }
        }
        check_plain_tree(&from)?;
        pairs.push((from, to));
    }
    Ok(pairs)
}

/// Whether `a` and `b` name one folder (judged on the disk where both exist).
fn is_same_folder(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}
