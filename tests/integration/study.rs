//! The study: the answer logic on synthetic sweeps (CPU), sweeps and costs on the GPU, and
//! the quick suite end to end.

use std::path::Path;

use crate::common::{self, gpu};
use shading_study::jobs::RunSettings;
use shading_study::{
    diff, diff::Totals, gpu::Statistic, gpu::Timing, presentation::answer_statement, presentation::question_row,
    presentation::AnswerRow, report::Answer, report::Choice, report::DecidedBy, report::Ranking, report::ReferencePer,
    report::Stages, report::TimedAnswer, run_suite, shading::Specialization, study::answer, study::choose,
    study::failures, study::finalists, study::questions, study::tightest, study::timed_answer, study::Candidate,
    study::CaseArtifacts, study::Observer, Budget, DiffOptions, Measured, MeshSource, Metric, Scene, ShadingModel,
    StudyOptions, SuiteFile,
};

/// The answer with its statement, as a run writes them.
fn stated(parameter: &str, per: ReferencePer, candidates: &[Candidate], budget: &Budget) -> Answer {
    let a = answer(per, candidates, budget);
    Answer { statement: answer_statement(parameter, per, &a.questions, Ranking::Evaluations), ..a }
}

/// The answer ranked by GPU time with its statement, as a run writes them.
fn stated_timed(
    sweep: &str,
    series: Option<f64>,
    parameter: &str,
    per: ReferencePer,
    candidates: &[Candidate],
    budget: &Budget,
) -> TimedAnswer {
    let timed = timed_answer(sweep, series, per, candidates, budget);
    TimedAnswer { statement: answer_statement(parameter, per, &timed.questions, timed.ranked_by), ..timed }
}

fn measured(p99: f64, highlight_max: f64, missed: u32, coverage_mismatch: f64) -> Measured {
    Measured {
        p99,
        max: highlight_max.max(p99),
        highlight_max,
        coverage_mismatch,
        highlights: Totals { missed, ..Totals::default() },
        flip_mean: None,
        flip_p99: None,
    }
}

fn candidate(case: &str, value: f64, model: ShadingModel, evaluations: u64, gpu_ms: f64, m: Measured) -> Candidate {
    Candidate {
        choice: Choice { case: case.into(), value: Some(value), model, evaluations },
        reference: "l4".into(),
        measured: m,
        vertices: 10 * value as u32,
        gpu_time: Some(exactly(gpu_ms)),
        remeasured: false,
    }
}

/// A GPU time without noise.
fn exactly(ms: f64) -> Timing {
    noisy(ms, ms, ms)
}

/// A GPU time whose median's interval is `low..high` (the minimum's too, from `low`).
fn noisy(median: f64, low: f64, high: f64) -> Timing {
    Timing { median, median_low: low, median_high: high, min: low, min_high: high, max: high, repetitions: 20 }
}

use ShadingModel::{Gouraud, Phong};

/// A level sweep against Phong at level 4. Phong on the coarse mesh fails (its silhouette
/// and interpolated normals differ), Gouraud meets the budget from level 3.
fn level_sweep() -> Vec<Candidate> {
    vec![
        candidate("l1", 1.0, Gouraud, 12, 1.0, measured(0.2, 0.6, 1, 0.02)),
        candidate("l1", 1.0, Phong, 9000, 1.5, measured(0.02, 0.05, 0, 0.02)),
        candidate("l2", 2.0, Gouraud, 42, 1.1, measured(0.009, 0.2, 0, 0.004)), // p99 and highlight over
        candidate("l2", 2.0, Phong, 9500, 2.0, measured(0.003, 0.02, 0, 0.004)), // within every limit
        candidate("l3", 3.0, Gouraud, 162, 1.2, measured(0.006, 0.03, 0, 0.001)),
        candidate("l3", 3.0, Phong, 9800, 2.1, measured(0.001, 0.01, 0, 0.001)),
        candidate("l4", 4.0, Gouraud, 642, 2.2, measured(0.002, 0.01, 0, 0.0)),
        candidate("l4", 4.0, Phong, 9900, 2.3, Measured::exact()),
    ]
}

#[test]
fn failures_name_each_broken_criterion_and_by_how_much() {
    let budget = Budget::default();
    let m = Measured {
        p99: 3.0 / 255.0,
        max: 0.5,
        highlight_max: 10.0 / 255.0,
        coverage_mismatch: 0.01,
        highlights: Totals { missed: 2, attenuated: 1, distorted: 0, captured: 3, spurious: 4 },
        flip_mean: Some(0.3),
        flip_p99: Some(0.9),
    };
    // FLIP's criteria are off by default: the FLIP values break nothing.
    let f = failures(&m, &budget);
    let names: Vec<&str> = f.iter().map(|f| f.criterion.name()).collect();
    assert_eq!(names, ["p99", "highlight_max", "missed", "attenuated", "spurious", "coverage_mismatch"]);
    assert!((f[0].excess - 1.0 / 255.0).abs() < 1e-12 && (f[1].excess - 2.0 / 255.0).abs() < 1e-12);
    assert_eq!((f[2].value, f[2].limit, f[2].excess), (2.0, 0.0, 2.0));
    assert!((f[5].excess - 0.005).abs() < 1e-12);
    assert!(failures(&Measured::exact(), &budget).is_empty());
    // Exactly at a limit still meets it.
    let at_limit = Measured { p99: budget.p99, highlight_max: budget.highlight_max, ..Measured::exact() };
    assert!(failures(&at_limit, &budget).is_empty());
}

#[test]
fn phong_on_a_coarse_mesh_fails_and_gouraud_on_a_finer_one_is_cheapest() {
    let a = stated("level", ReferencePer::Sweep, &level_sweep(), &Budget::default());
    let meets: Vec<(&str, ShadingModel)> =
        a.configurations.iter().filter(|j| j.meets_budget).map(|j| (j.choice.case.as_str(), j.choice.model)).collect();
    assert_eq!(meets, [("l2", Phong), ("l3", Gouraud), ("l3", Phong), ("l4", Gouraud), ("l4", Phong)]);
    let phong_l1 = &a.configurations[1];
    let criteria: Vec<&str> = phong_l1.failures.iter().map(|f| f.criterion.name()).collect();
    assert_eq!(criteria, ["p99", "highlight_max", "coverage_mismatch"], "Phong at level 1 has a real error");
    assert_eq!(a.gouraud_required, Some(3.0));
    assert_eq!(a.chosen.len(), 1);
    assert_eq!((a.chosen[0].case.as_str(), a.chosen[0].model, a.chosen[0].evaluations), ("l3", Gouraud, 162));
    assert_eq!(
        a.statement,
        "Gouraud at level 3 meets the budget against Phong at level 4 at the lowest cost: 162 evaluations (ranked by \
         evaluations); the cheapest Phong that meets it, at level 2, takes 59× the evaluations"
    );
    // By GPU time the same configuration wins here, and the statement gives both costs.
    let t = stated_timed("s", None, "level", ReferencePer::Sweep, &level_sweep(), &Budget::default());
    assert_eq!(t.ranked_by, Ranking::GpuTime);
    assert_eq!((t.chosen[0].choice.case.as_str(), t.chosen[0].gpu_time_ms.as_ref()), ("l3", Some(&exactly(1.2))));
    assert_eq!(t.chosen[0].decided_by, DecidedBy::GpuTime);
    assert!(
        t.statement.contains(
            "1.20 ms (+0.60) and 162 evaluations (decided by GPU time: beyond noise below Phong at level 2, 2.00 ms \
             (+1.00))"
        ),
        "{}",
        t.statement
    );
    assert!(t.statement.contains("takes 1.67× the GPU time and 59× the evaluations"), "{}", t.statement);
}

#[test]
fn ranking_by_gpu_time_can_choose_phong_where_evaluations_choose_gouraud() {
    // Gouraud at level 3 has fewer evaluations but, measured, takes longer than Phong at
    // level 2 (vertex work on a dense mesh): the two rankings disagree, on purpose.
    let mut sweep = level_sweep();
    for (k, ms) in [(4, 3.5), (5, 3.2), (6, 3.6), (7, 3.3)] {
        sweep[k].gpu_time = Some(exactly(ms));
    }
    let by_evaluations = stated("level", ReferencePer::Sweep, &sweep, &Budget::default());
    assert_eq!((by_evaluations.chosen[0].case.as_str(), by_evaluations.chosen[0].model), ("l3", Gouraud));
    let by_time = stated_timed("s", None, "level", ReferencePer::Sweep, &sweep, &Budget::default());
    assert_eq!((by_time.chosen[0].choice.case.as_str(), by_time.chosen[0].choice.model), ("l2", Phong));
    assert!(
        by_time.statement.starts_with(
            "Phong at level 2 meets the budget against Phong at level 4 at the lowest cost: 2.00 ms (+1.00) and 9500 \
             evaluations (decided by GPU time: beyond noise below Phong at level 3, 3.20 ms (+1.60)); the cheapest \
             Gouraud that meets it, at level 3, takes 1.75× the GPU time"
        ),
        "{}",
        by_time.statement
    );
    // Without timestamps on every configuration the ranking falls back to evaluations.
    sweep[0].gpu_time = None;
    let fallback = stated_timed("s", None, "level", ReferencePer::Sweep, &sweep, &Budget::default());
    assert_eq!((fallback.ranked_by.name(), fallback.chosen[0].choice.case.as_str()), ("evaluations", "l3"));
}

#[test]
fn a_sweep_where_nothing_meets_the_budget_says_so_and_names_the_closest() {
    // The reference itself is not among the configurations here, so nothing is exact.
    let sweep: Vec<Candidate> = level_sweep().into_iter().take(4).collect();
    let strict = Budget { highlight_max: 0.001, ..Budget::default() };
    let a = stated("level", ReferencePer::Sweep, &sweep, &strict);
    assert!(a.chosen.is_empty() && a.gouraud_required.is_none());
    assert!(a.configurations.iter().all(|j| !j.meets_budget));
    assert_eq!(
        a.statement,
        "nothing in the sweep meets the budget against the reference; closest: Phong at level 2 (highlight error \
         5.1/255 > 0.26/255)"
    );
}

#[test]
fn when_only_the_reference_meets_the_budget_the_answer_is_the_reference() {
    let sweep: Vec<Candidate> = level_sweep()
        .into_iter()
        .map(|mut c| {
            if c.choice.case != "l4" || c.choice.model == Gouraud {
                c.measured.highlight_max = 0.5;
            }
            c
        })
        .collect();
    let a = stated("level", ReferencePer::Sweep, &sweep, &Budget::default());
    assert_eq!((a.chosen[0].case.as_str(), a.chosen[0].model), ("l4", Phong));
    assert!(
        a.statement.starts_with("the reference itself, Phong at level 4, meets the budget at the lowest cost")
            && a.statement.ends_with(
                "; Gouraud meets it at no level in the sweep (Gouraud at level 4: highlight error 127.5/255 > 8/255)"
            ),
        "{}",
        a.statement
    );
}

#[test]
fn a_sweep_with_a_reference_per_value_lists_where_gouraud_is_enough() {
    let pair = |case: &str, value: f64, gouraud: Measured| {
        let mut g = candidate(case, value, Gouraud, 500, 1.0, gouraud);
        let mut p = candidate(case, value, Phong, 9000, 2.5, Measured::exact());
        g.reference = case.into();
        p.reference = case.into();
        [g, p]
    };
    let mut sweep = Vec::new();
    sweep.extend(pair("s1", 1.0, measured(0.001, 0.01, 0, 0.0)));
    sweep.extend(pair("s60", 60.0, measured(0.2, 0.5, 2, 0.0)));
    sweep.extend(pair("s200", 200.0, measured(0.001, 0.5, 0, 0.0)));
    let a = stated("shininess", ReferencePer::Value, &sweep, &Budget::default());
    let chosen: Vec<(&str, ShadingModel)> = a.chosen.iter().map(|c| (c.case.as_str(), c.model)).collect();
    assert_eq!(chosen, [("s1", Gouraud), ("s60", Phong), ("s200", Phong)]);
    assert_eq!(
        a.statement,
        "Gouraud is enough at shininess 1; per-fragment lighting is required at shininess 60, 200 (Gouraud's first \
         failing criterion: p99, highlight_max); Phong takes 18× Gouraud's evaluations"
    );
    let t = stated_timed("s", None, "shininess", ReferencePer::Value, &sweep, &Budget::default());
    assert!(
        t.statement.ends_with(
            "; Phong takes 2.50× Gouraud's GPU time and 18× its evaluations (ranked by GPU time); decided by GPU time \
             at shininess 1, by the budget (only one configuration meets it) at shininess 60, 200"
        ),
        "{}",
        t.statement
    );
}

#[test]
fn a_single_case_answers_whether_gouraud_is_enough() {
    let mut g = candidate("exercise", 0.0, Gouraud, 1101, 3.0, measured(0.22, 0.7, 17, 0.0));
    let mut p = candidate("exercise", 0.0, Phong, 202208, 6.0, Measured::exact());
    for c in [&mut g, &mut p] {
        c.choice.value = None;
        c.reference = "exercise".into();
    }
    let t = stated_timed("exercise", None, "configuration", ReferencePer::Value, &[g, p], &Budget::default());
    assert_eq!(
        t.statement,
        "Gouraud is not enough (p99 56.1/255 > 2/255, highlight error 178.5/255 > 8/255, 17 missed > 0): \
         per-fragment lighting is required, taking 2.00× the GPU time and 184× the evaluations of Gouraud (decided by \
         the budget: the only configuration that meets it)"
    );
}

/// Candidates that all meet the budget, for the ranking tests: (case, model, evaluations,
/// vertices, GPU time).
fn meeting(specs: &[(&str, ShadingModel, u64, u32, Timing)]) -> Vec<Candidate> {
    specs
        .iter()
        .enumerate()
        .map(|(k, (case, model, evaluations, vertices, time))| Candidate {
            choice: Choice {
                case: (*case).into(),
                value: Some(k as f64 + 1.0),
                model: *model,
                evaluations: *evaluations,
            },
            reference: "ref".into(),
            measured: Measured::exact(),
            vertices: *vertices,
            gpu_time: Some(time.clone()),
            remeasured: true,
        })
        .collect()
}

/// The decision by GPU time among `candidates`: their intervals (the same under either
/// statistic here) decide.
fn decide_among(candidates: &[Candidate]) -> shading_study::study::Decision<'_> {
    let all: Vec<&Candidate> = candidates.iter().collect();
    let decision = choose(&all, Ranking::GpuTime, Statistic::Median).expect("something meets the budget");
    let by_minimum = choose(&all, Ranking::GpuTime, Statistic::Minimum).expect("something meets the budget");
    assert_eq!((decision.chosen, decision.by), (by_minimum.chosen, by_minimum.by));
    decision
}

#[test]
fn costs_within_each_others_noise_are_a_tie_broken_by_evaluations() {
    // Phong measured faster at the median, but Gouraud's interval reaches below Phong's
    // upper end: the two are a tie, and Gouraud has fewer evaluations.
    let sweep = meeting(&[
        ("level-5", Gouraud, 14368, 10242, noisy(3.30, 2.90, 3.70)),
        ("level-4", Phong, 240032, 2562, noisy(3.20, 3.10, 3.90)),
    ]);
    let d = decide_among(&sweep);
    assert_eq!((d.chosen.choice.case.as_str(), d.by), ("level-5", DecidedBy::TieEvaluations));
    assert_eq!(d.tied.iter().map(|c| c.choice.case.as_str()).collect::<Vec<_>>(), ["level-4"]);
    // The statement names the tie with both costs and their spread, and the rule.
    let t = stated_timed("s", None, "level", ReferencePer::Sweep, &sweep, &Budget::default());
    assert_eq!(t.chosen[0].decided_by, DecidedBy::TieEvaluations);
    assert_eq!(t.chosen[0].tied_with[0].case, "level-4");
    assert!(
        t.statement.starts_with(
            "Gouraud at level 1 meets the budget against the reference at the lowest cost within noise; Gouraud at \
             level 1, 2.90 ms (+1.45), and Phong at level 2, 3.10 ms (+1.55), cost the same within noise: Gouraud at \
             level 1 for fewer evaluations (decided by a tie rule: 14368 against 240032)"
        ),
        "{}",
        t.statement
    );
    // Equal evaluations: fewer vertices decides, and says so.
    let even = meeting(&[
        ("fine", Phong, 1000, 900, noisy(2.0, 1.8, 2.2)),
        ("coarse", Phong, 1000, 300, noisy(2.1, 1.9, 2.3)),
    ]);
    let d = decide_among(&even);
    assert_eq!((d.chosen.choice.case.as_str(), d.by), ("coarse", DecidedBy::TieVertices));
}

/// The answers table's row of a sweep's one question.
fn row(t: &TimedAnswer) -> AnswerRow {
    question_row("q".into(), "sweep-s".into(), "level", &t.questions[0])
}

#[test]
fn the_answers_table_gives_the_answer_its_closest_criterion_and_its_cost_against_per_fragment() {
    let t = stated_timed("s", None, "level", ReferencePer::Sweep, &level_sweep(), &Budget::default());
    let r = row(&t);
    assert_eq!(r.answer, "Gouraud, level 3");
    // Gouraud at level 3: p99 0.006 of 2/255 (0.77 of it), highlight error 0.03 of 8/255
    // (0.96), coverage 0.001 of 0.005 (0.2): the highlight error comes closest.
    assert_eq!(r.deciding, format!("highlight error {:.1}/255 ≤ 8/255", 0.03 * 255.0));
    // Against the cheapest Phong that meets the budget, level 2's 2.0 ms and 9500
    // evaluations: 1.2 / 2.0 and 162 / 9500 = 0.01705.
    assert_eq!(r.cost, "0.60× GPU time, 0.017× evaluations");
    assert_eq!(r.decided_by, "GPU time, beyond noise");
    // A tie within noise names who it ties with and the rule that broke it.
    let sweep = meeting(&[
        ("level-5", Gouraud, 14368, 10242, noisy(3.30, 2.90, 3.70)),
        ("level-4", Phong, 240032, 2562, noisy(3.20, 3.10, 3.90)),
    ]);
    let tie = row(&stated_timed("s", None, "level", ReferencePer::Sweep, &sweep, &Budget::default()));
    assert_eq!(tie.decided_by, "tie within noise with Phong at level 2: fewer evaluations");
    assert_eq!(tie.cost, format!("{:.2}× GPU time, 0.060× evaluations", 2.90 / 3.10));
    // A per-fragment answer tied with a Gouraud one within noise does not say it is faster.
    let phong_wins_a_tie = meeting(&[
        ("quads-256", Gouraud, 66049, 66049, noisy(0.90, 0.85, 0.95)),
        ("quads-1", Phong, 31680, 4, noisy(0.95, 0.90, 1.00)),
    ]);
    let t = stated_timed("s", None, "level", ReferencePer::Sweep, &phong_wins_a_tie, &Budget::default());
    let tie = row(&t);
    assert_eq!(tie.answer, "per-fragment, level 2");
    assert_eq!(tie.deciding, "GPU time 0.90 ms ≈ 0.85 ms of Gouraud at level 1");
    assert_eq!(tie.decided_by, "tie within noise with Gouraud at level 1: fewer evaluations");
    // Where only the reference meets the budget, the answer is the reference, and what
    // decides is what the finest Gouraud breaks.
    let only = vec![
        candidate("l1", 1.0, Gouraud, 12, 1.0, measured(0.2, 0.6, 1, 0.0)),
        candidate("l4", 4.0, Gouraud, 642, 2.2, measured(0.009, 0.01, 0, 0.0)),
        candidate("l4", 4.0, Phong, 9900, 2.3, Measured::exact()),
    ];
    let reference = row(&stated_timed("s", None, "level", ReferencePer::Sweep, &only, &Budget::default()));
    assert_eq!(reference.answer, "per-fragment (the reference)");
    assert_eq!(reference.deciding, format!("Gouraud at level 4: p99 {:.1}/255 > 2/255", 0.009 * 255.0));
    assert_eq!(reference.cost, "1× (per-fragment)");
    assert_eq!(reference.decided_by, "the budget: the only one that meets it");
    // Nothing meets it: the row says so and names the closest configuration's failure.
    let none = vec![candidate("l1", 1.0, Gouraud, 12, 1.0, measured(0.2, 0.6, 1, 0.0))];
    let nothing = row(&stated_timed("s", None, "level", ReferencePer::Sweep, &none, &Budget::default()));
    assert_eq!(nothing.answer, "nothing meets the budget");
    assert_eq!(nothing.deciding, format!("Gouraud at level 1: p99 {:.1}/255 > 2/255", 0.2 * 255.0));
    assert_eq!((nothing.cost.as_str(), nothing.decided_by.as_str()), ("—", "—"));
}

#[test]
fn costs_apart_beyond_their_noise_rank_by_time() {
    // Nothing to choose from is no choice, by either ranking.
    for rank in [Ranking::GpuTime, Ranking::Evaluations] {
        assert!(choose(&[], rank, Statistic::Minimum).is_none());
    }
    // Intervals 2.8–4.2 (3.0, widened to the run-to-run floor of 50 %) and 4.5–4.7 do not
    // meet: the faster wins though it has 17× the evaluations.
    let sweep = meeting(&[
        ("level-5", Gouraud, 14368, 10242, noisy(4.60, 4.50, 4.70)),
        ("level-4", Phong, 240032, 2562, noisy(2.90, 2.80, 3.00)),
    ]);
    let d = decide_among(&sweep);
    assert_eq!((d.chosen.choice.case.as_str(), d.by), ("level-4", DecidedBy::GpuTime));
    assert!(d.tied.is_empty());
    assert_eq!(d.runner_up.map(|c| c.choice.case.as_str()), Some("level-5"));
    // Touching intervals (one's upper end is the other's lower end) are within noise.
    let touching = meeting(&[("a", Gouraud, 10, 10, noisy(3.1, 3.0, 3.2)), ("b", Phong, 20, 10, noisy(2.9, 2.8, 3.0))]);
    assert_eq!(decide_among(&touching).by, DecidedBy::TieEvaluations);
    // Two tight intervals 10 % apart: one round's spread says they differ, but costs move
    // more than that between runs, so they are a tie.
    let close = meeting(&[("a", Gouraud, 10, 10, noisy(2.2, 2.2, 2.25)), ("b", Phong, 20, 10, noisy(2.0, 2.0, 2.05))]);
    assert_eq!(decide_among(&close).by, DecidedBy::TieEvaluations);
    assert_eq!(shading_study::study::noise_interval(&noisy(2.0, 2.0, 2.05), Statistic::Minimum), (2.0, 3.0));
    assert_eq!(shading_study::study::noise_interval(&noisy(2.0, 2.0, 3.5), Statistic::Minimum), (2.0, 3.5));
}

#[test]
fn a_tie_of_three_is_every_configuration_that_could_be_the_fastest() {
    // The lowest upper end is a's 2.0: a, b and c start at or below it and could each be
    // the fastest; d (from 2.3) overlaps b and c but is slower than a beyond noise.
    let sweep = meeting(&[
        ("a", Phong, 5000, 100, noisy(1.5, 1.0, 2.0)),
        ("b", Phong, 3000, 100, noisy(2.0, 1.5, 2.5)),
        ("c", Gouraud, 4000, 100, noisy(2.4, 1.9, 3.0)),
        ("d", Gouraud, 100, 100, noisy(2.35, 2.3, 2.4)),
    ]);
    let d = decide_among(&sweep);
    assert_eq!((d.chosen.choice.case.as_str(), d.by), ("b", DecidedBy::TieEvaluations));
    let tied: Vec<&str> = d.tied.iter().map(|c| c.choice.case.as_str()).collect();
    assert_eq!(tied, ["c", "a"], "the others in the tie, by the tie rule");
    let t = stated_timed("s", None, "level", ReferencePer::Sweep, &sweep, &Budget::default());
    assert!(
        t.statement.contains(
            "Phong at level 2, 1.50 ms (+1.00), Gouraud at level 3, 1.90 ms (+1.10), and Phong at level 1, 1.00 ms \
             (+1.00), cost the same within noise: Phong at level 2 for fewer evaluations (decided by a tie rule: 3000 \
             against 4000)"
        ),
        "{}",
        t.statement
    );
}

#[test]
fn once_finalists_were_measured_again_only_they_compete() {
    // "old" has a fast first measurement, but the finalists' round did not include it (its
    // first measurement is all it has): the finalists decide among themselves.
    let mut sweep = meeting(&[
        ("new-a", Gouraud, 100, 10, noisy(3.0, 2.9, 3.1)),
        ("new-b", Phong, 900, 10, noisy(5.0, 4.9, 5.1)),
        ("old", Phong, 50, 10, noisy(1.0, 0.9, 1.1)),
    ]);
    sweep[2].remeasured = false;
    let d = decide_among(&sweep);
    assert_eq!((d.chosen.choice.case.as_str(), d.by), ("new-a", DecidedBy::GpuTime));
    // Only one meets the budget: the budget decided.
    let one = decide_among(&sweep[1..2]);
    assert_eq!((one.chosen.choice.case.as_str(), one.by), ("new-b", DecidedBy::Budget));
}

#[test]
fn finalists_are_the_plausibly_cheapest_and_each_models_fastest() {
    // Fastest passes 1.0 (a), 2.5 (b), 3.1 (c), 9 (d, Gouraud), 2.0 (e, failing the budget).
    let mut sweep = meeting(&[
        ("a", Phong, 900, 10, noisy(1.2, 1.0, 1.5)),
        ("b", Phong, 900, 10, noisy(2.7, 2.5, 3.0)),
        ("c", Phong, 900, 10, noisy(3.2, 3.1, 3.4)),
        ("d", Gouraud, 90, 10, noisy(9.5, 9.0, 10.0)),
        ("e", Gouraud, 90, 10, noisy(2.1, 2.0, 2.2)),
    ]);
    sweep[4].measured.highlights.missed = 3;
    let q = &questions(ReferencePer::Sweep, &sweep)[0];
    let chosen: Vec<&str> = finalists(q, &Budget::default()).iter().map(|c| c.choice.case.as_str()).collect();
    // Within 3× of a's 1.0: a and b (c is over, at 3.1); d as Gouraud's fastest that meets
    // it; never e.
    assert_eq!(chosen, ["a", "b", "d"]);
    // Fewer than two meeting: nothing for time to decide.
    let lone: Vec<Candidate> = sweep[..1].to_vec();
    assert!(finalists(&questions(ReferencePer::Sweep, &lone)[0], &Budget::default()).is_empty());
}

#[test]
fn a_tie_in_time_evaluations_and_vertices_goes_to_the_first_in_suite_order() {
    // Same cost within noise, same evaluations and vertices: the suite's order decides,
    // as the statement says, not the case ids' spelling ("level-10" < "level-2").
    let sweep = meeting(&[
        ("level-2", Phong, 1000, 300, noisy(2.1, 1.9, 2.3)),
        ("level-10", Phong, 1000, 300, noisy(2.0, 1.8, 2.2)),
    ]);
    let d = decide_among(&sweep);
    assert_eq!((d.chosen.choice.case.as_str(), d.by), ("level-2", DecidedBy::TieOrder));
    assert_eq!(d.tied.iter().map(|c| c.choice.case.as_str()).collect::<Vec<_>>(), ["level-10"]);
    let t = stated_timed("s", None, "level", ReferencePer::Sweep, &sweep, &Budget::default());
    assert_eq!(row(&t).decided_by, "tie within noise with Phong at level 2: suite order");
    // By evaluations alone (no GPU time), equal evaluations and vertices: the first again.
    let mut untimed = sweep.clone();
    untimed[1].gpu_time = None;
    let all: Vec<&Candidate> = untimed.iter().collect();
    let d = choose(&all, Ranking::GpuTime, Statistic::Minimum).expect("both meet the budget");
    assert_eq!((d.chosen.choice.case.as_str(), d.by), ("level-2", DecidedBy::Evaluations));
}

#[test]
fn finalists_of_two_are_both_and_the_margin_is_three_times_the_fastest() {
    // Exactly two meet the budget, b within 3× of a: both are finalists (time has
    // something to decide between two).
    let two = meeting(&[("a", Phong, 900, 10, noisy(2.0, 2.0, 2.2)), ("b", Phong, 900, 10, noisy(5.0, 5.0, 5.5))]);
    let q = &questions(ReferencePer::Sweep, &two)[0];
    let chosen: Vec<&str> = finalists(q, &Budget::default()).iter().map(|c| c.choice.case.as_str()).collect();
    assert_eq!(chosen, ["a", "b"]);
    // The fastest at 2.0: within 3 × 2.0 = 6.0 are a (2.0), b (5.9) and c (6.0, at the
    // margin); d (6.1) is over, and Gouraud's fastest e (12) is in as its model's fastest.
    let sweep = meeting(&[
        ("a", Phong, 900, 10, noisy(2.2, 2.0, 2.4)),
        ("b", Phong, 900, 10, noisy(6.0, 5.9, 6.2)),
        ("c", Phong, 900, 10, noisy(6.1, 6.0, 6.3)),
        ("d", Phong, 900, 10, noisy(6.2, 6.1, 6.4)),
        ("e", Gouraud, 90, 10, noisy(12.5, 12.0, 13.0)),
        ("f", Gouraud, 90, 10, noisy(13.5, 13.0, 14.0)),
    ]);
    let q = &questions(ReferencePer::Sweep, &sweep)[0];
    let chosen: Vec<&str> = finalists(q, &Budget::default()).iter().map(|c| c.choice.case.as_str()).collect();
    assert_eq!(chosen, ["a", "b", "c", "e"]);
}

#[test]
fn the_tightest_criterion_is_the_first_of_equal_ratios_and_never_one_limited_to_zero() {
    let budget = Budget::default();
    // p99 at half its limit, the highlight error at half its own: a tie of ratios goes to
    // the budget's first criterion, p99 (halving a power-of-two multiple is exact).
    let half = measured(budget.p99 * 0.5, budget.highlight_max * 0.5, 0, 0.0);
    let margin = tightest(&half, &budget).expect("it meets the budget");
    assert_eq!((margin.criterion, margin.value, margin.limit), (Metric::P99, budget.p99 * 0.5, budget.p99));
    // A limit of 0 (no p99 error allowed) met by a p99 of 0 has no ratio to compare: the
    // highlight error, 0.03 of 8/255, is what comes closest.
    let strict = Budget { p99: 0.0, ..Budget::default() };
    let exact_p99 = measured(0.0, 0.03, 0, 0.0);
    let margin = tightest(&exact_p99, &strict).expect("it meets the budget");
    assert_eq!((margin.criterion, margin.value), (Metric::HighlightMax, 0.03));
    // Breaking the budget leaves no margin.
    assert!(tightest(&measured(0.1, 0.03, 0, 0.0), &budget).is_none());
}

#[test]
fn a_timings_intervals_are_the_order_statistics_the_binomial_gives() {
    // 1..=10 shuffled: the median's interval at ≥ 95 % is x(2)..x(9) (P(Bin(10, ½) ≤ 1) =
    // 11/1024 ≤ 2.5 % < P(≤ 2) = 56/1024); the minimum's bootstrap interval reaches x(4)
    // (0.6¹⁰ = 0.6 % ≤ 2.5 % < 0.7¹⁰ = 2.8 %).
    let ten = [7.0, 3.0, 10.0, 1.0, 5.0, 9.0, 2.0, 8.0, 4.0, 6.0];
    let t = Timing::of(&ten);
    assert_eq!(
        (t.median, t.median_low, t.median_high, t.min, t.min_high, t.max, t.repetitions),
        (5.5, 2.0, 9.0, 1.0, 4.0, 10.0, 10)
    );
    let twenty: Vec<f64> = (1..=20).rev().map(f64::from).collect();
    let t = Timing::of(&twenty);
    assert_eq!((t.median, t.median_low, t.median_high, t.min_high), (10.5, 6.0, 15.0, 4.0));
    assert_eq!(Timing::of(&[2.0]), Timing { repetitions: 1, ..exactly(2.0) });
    // The rank against the binomial computed exactly, in integers, for every n to 100.
    for n in 1..=100usize {
        let mut choose = vec![1u128; n + 1];
        for j in 1..=n {
            choose[j] = choose[j - 1] * (n + 1 - j) as u128 / j as u128;
        }
        let total = 1u128 << n;
        // The largest k ≤ n/2 with P(X < k) ≤ 2.5 %, and 1 when none is.
        let expected = (1..=n.div_ceil(2))
            .filter(|&k| k <= n / 2 || n == 1)
            .filter(|&k| 40 * choose[..k].iter().sum::<u128>() <= total)
            .max()
            .unwrap_or(1);
        assert_eq!(shading_study::gpu::median_interval_rank(n), expected, "n = {n}");
    }
    // Large n stays near the normal approximation n/2 − 0.98 √n, without underflow.
    let k = shading_study::gpu::median_interval_rank(2000) as f64;
    assert!((k - (1000.0 - 0.98 * 2000f64.sqrt())).abs() <= 2.0, "{k}");
    for (n, m) in [(1, 1), (2, 2), (5, 3), (10, 4), (20, 4), (1000, 4)] {
        assert_eq!(shading_study::gpu::minimum_interval_rank(n), m, "n = {n}");
    }
}

#[test]
fn suites_expand_sweeps_and_series_into_cases() {
    let text = r#"{"sweeps": [
        {"name": "one", "scene": {"image": {"width": 8, "height": 8}}},
        {"name": "grid", "scene": {"object": {"mesh": {"plane": {"quads": 1}}}},
         "parameter": "object.mesh.plane.quads", "values": [1, 4],
         "series": {"parameter": "material.shininess", "values": [10, 60.5]}},
        {"name": "bad", "scene": {}, "parameter": "material.kd", "values": [-1]}
    ]}"#;
    let suite = SuiteFile::from_json(text, Path::new("suites/s.json")).unwrap();
    let cases = suite.cases(Path::new("suites/s.json"), |_| unreachable!("inline scenes only"));
    let ids: Vec<&str> = cases.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "one",
            "grid/quads-1_shininess-10",
            "grid/quads-4_shininess-10",
            "grid/quads-1_shininess-60.5",
            "grid/quads-4_shininess-60.5",
            "bad/kd--1"
        ]
    );
    let scene = cases[4].scene.as_ref().unwrap();
    assert_eq!((scene.object.mesh.clone(), scene.material.shininess), (MeshSource::Plane { quads: 4 }, 60.5));
    let error = cases[5].scene.as_ref().unwrap_err().to_string();
    assert!(error.contains("material.kd"), "{error}");
    assert!(SuiteFile::from_json(r#"{"sweeps": [{"name": "x", "scene": {}, "values": [1]}]}"#, Path::new("s.json"))
        .is_err());
}

#[test]
fn sweeps_that_change_the_mesh_have_one_reference_per_series() {
    let parse = |sweep: &str| SuiteFile::from_json(&format!(r#"{{"sweeps": [{sweep}]}}"#), Path::new("s.json"));
    let references = |sweep: &str| -> Vec<(String, String)> {
        let suite = parse(sweep).unwrap();
        suite.cases(Path::new("s.json"), |_| unreachable!()).into_iter().map(|c| (c.id, c.reference)).collect()
    };
    // A shape's tessellation: the last (finest) value, per series.
    let levels = references(
        r#"{"name": "ico", "scene": {}, "parameter": "object.mesh.icosphere.level", "values": [2, 3],
            "series": {"parameter": "material.shininess", "values": [10, 60]}}"#,
    );
    assert_eq!(
        levels,
        [
            ("ico/level-2_shininess-10".into(), "ico/level-3_shininess-10".into()),
            ("ico/level-3_shininess-10".into(), "ico/level-3_shininess-10".into()),
            ("ico/level-2_shininess-60".into(), "ico/level-3_shininess-60".into()),
            ("ico/level-3_shininess-60".into(), "ico/level-3_shininess-60".into()),
        ]
    );
    // Subdivision: the mesh as authored, or a declared value.
    let subdivision =
        references(r#"{"name": "sub", "scene": {}, "parameter": "object.subdivide", "values": [0, 1, 2]}"#);
    assert!(subdivision.iter().all(|(_, r)| r == "sub/subdivide-0"), "{subdivision:?}");
    let declared = references(
        r#"{"name": "sub", "scene": {}, "parameter": "object.subdivide", "values": [0, 1, 2], "reference": 2}"#,
    );
    assert!(declared.iter().all(|(_, r)| r == "sub/subdivide-2"), "{declared:?}");
    // A parameter that changes the scene: each value is its own reference.
    let shininess = references(r#"{"name": "m", "scene": {}, "parameter": "material.shininess", "values": [1, 2]}"#);
    assert!(shininess.iter().all(|(id, r)| id == r), "{shininess:?}");

    for (sweep, expected) in [
        (
            r#"{"name": "m", "scene": {}, "parameter": "material.shininess", "values": [1, 2], "reference": 2}"#,
            "sweeps[0] (m).reference: `material.shininess` changes what the scene looks like",
        ),
        (
            r#"{"name": "sub", "scene": {}, "parameter": "object.subdivide", "values": [1, 2]}"#,
            "sweeps[0] (sub).reference: the reference value 0 is not among `values`",
        ),
        (
            r#"{"name": "ico", "scene": {}, "parameter": "object.mesh.icosphere.level", "values": [1, 2], "reference": 5}"#,
            "sweeps[0] (ico).reference: the reference value 5 is not among `values`",
        ),
    ] {
        let error = parse(sweep).unwrap_err().to_string();
        assert!(error.contains(expected), "{error}");
    }
}

fn small(mut scene: Scene) -> Scene {
    scene.image.width = 128;
    scene.image.height = 128;
    scene
}

fn sphere(level: u32) -> Scene {
    let mut scene = small(Scene::default());
    scene.object.mesh = MeshSource::Icosphere { level };
    scene.directional_light.direction = [-0.4, 0.5, 0.8];
    scene
}

fn plane(quads: u32) -> Scene {
    let mut scene = small(Scene::default());
    scene.object.mesh = MeshSource::Plane { quads };
    scene.directional_light.direction = [0.0, 0.0, 1.0];
    scene
}

/// Gouraud's and Phong's frames of a scene, and the diff of Gouraud against Phong.
fn study(scene: &Scene) -> (shading_study::Frame, shading_study::Frame, shading_study::Diff) {
    let (_, renderer) = gpu();
    let mesh = shading_study::load_mesh(scene).unwrap();
    let prepared = renderer.prepare(scene, &mesh).unwrap();
    let g = renderer.render(&prepared, ShadingModel::Gouraud).unwrap();
    let p = renderer.render(&prepared, ShadingModel::Phong).unwrap();
    let d = diff(&p, &g, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
    (g, p, d)
}

#[test]
fn on_the_sphere_gouraud_error_falls_with_tessellation_and_phong_converges() {
    let finest = study(&sphere(6)).1;
    let mut previous = f64::INFINITY;
    for level in 1..=5 {
        let (_, phong, d) = study(&sphere(level));
        let rmse = d.max_channel.rmse;
        assert!(rmse < previous, "Gouraud RMSE {rmse} at level {level} did not fall below {previous}");
        previous = rmse;
        // Phong against the finest sphere where both cover the pixel: the coarse silhouette
        // is geometry, not shading, so only the interpolated normals remain, and they err
        // less than Gouraud at every level.
        let (mut reference, mut test) = (finest.clone(), phong.clone());
        for i in 0..reference.color.len() {
            if !(reference.is_covered(i) && test.is_covered(i)) {
                reference.color[i][3] = 0.0;
                test.color[i][3] = 0.0;
            }
        }
        let phong_error = diff(&reference, &test, &DiffOptions { flip: false, ..Default::default() }, None).unwrap();
        assert!(
            phong_error.max_channel.rmse < rmse,
            "level {level}: Phong {} vs Gouraud {rmse}",
            phong_error.max_channel.rmse
        );
        if level >= 3 {
            assert!(phong_error.max_channel.rmse < 0.005, "level {level}: Phong RMSE {}", phong_error.max_channel.rmse);
        }
    }
}

#[test]
fn on_the_plane_a_coarse_grid_misses_the_highlight_and_a_fine_one_captures_it() {
    let verdicts = |quads| {
        let (_, _, d) = study(&plane(quads));
        let h = d.highlights.unwrap().highlights;
        (h.regions.len(), h.totals)
    };
    let (regions, coarse) = verdicts(1);
    assert_eq!(regions, 1, "one highlight in the middle of the plane");
    assert_eq!(coarse.missed, 1, "{coarse:?}");
    let (_, fine) = verdicts(32);
    assert_eq!((fine.captured, fine.missed), (1, 0), "{fine:?}");
}

/// An upper bound on the fragment shader invocations of drawing `mesh`. Every triangle is
/// rasterized on its own (overdraw counts), and a fragment shader runs on whole groups of
/// pixels: 2×2 quads on most GPUs (the helper lanes derivatives need), 4×4 stamps (four
/// quads) on llvmpipe, which counts every lane of a stamp — on lavapipe the count equals
/// this bound on a camera-facing plane of 1 and of 16 quads. A 2×2 quad the triangle
/// touches lies in a 4×4 block it touches, so 16 × the 4×4 blocks in which the triangle
/// covers a pixel centre bounds both. Centres within 0.01 px of an edge count, whatever the
/// fill rule decides.
fn fragment_bound(scene: &Scene, mesh: &shading_study::Mesh) -> u64 {
    const BLOCK: u32 = 4;
    let (w, h) = (scene.image.width, scene.image.height);
    let mut total = 0u64;
    for tri in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| common::project(scene, mesh.positions[tri[k] as usize]).pixel);
        let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
        let area = (b - a).perp_dot(c - a);
        if area.abs() < 1e-12 {
            continue;
        }
        let mut blocks = std::collections::HashSet::new();
        let (x0, x1) = (lo.x.floor().max(0.0) as u32, (hi.x.ceil() as u32).min(w));
        let (y0, y1) = (lo.y.floor().max(0.0) as u32, (hi.y.ceil() as u32).min(h));
        for y in y0..y1 {
            for x in x0..x1 {
                let p = glam::DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
                let inside =
                    common::barycentric(a, b, c, p).iter().zip([(b, c), (c, a), (a, b)]).all(|(l, (e0, e1))| {
                        // λ in pixels from the opposite edge: λ · 2A / |edge|.
                        l * area.abs() / (e1 - e0).length() >= -0.01
                    });
                if inside {
                    blocks.insert((x / BLOCK, y / BLOCK));
                }
            }
        }
        total += u64::from(BLOCK * BLOCK) * blocks.len() as u64;
    }
    total
}

#[test]
fn lighting_evaluations_are_bounded_by_the_geometry_from_both_sides() {
    let (ctx, renderer) = gpu();
    let vulkan = ctx.report.backend == "vulkan";
    let mut exercise = small(Scene::default());
    exercise.image = shading_study::scene::Image { width: 160, height: 120, ..exercise.image };
    let scenes: Vec<Scene> = [1u32, 4, 16].into_iter().map(plane).chain([exercise]).collect();
    for scene in scenes {
        let mesh = shading_study::load_mesh(&scene).unwrap();
        let prepared = renderer.prepare(&scene, &mesh).unwrap();
        let covered = renderer.render(&prepared, ShadingModel::Phong).unwrap().covered_count() as u64;
        let gouraud = renderer.measure(&prepared, ShadingModel::Gouraud, 3).unwrap();
        let phong = renderer.measure(&prepared, ShadingModel::Phong, 3).unwrap();
        let (v, t) = (mesh.vertex_count() as u64, mesh.triangle_count() as u64);
        assert_eq!((u64::from(gouraud.vertices), u64::from(gouraud.triangles)), (v, t));
        if vulkan {
            // lavapipe has both queries: their absence is a failure, not a skip.
            assert!(gouraud.gpu_time_ms.is_some() && phong.gpu_time_ms.is_some(), "{:?}", phong.gpu_time_unavailable);
            assert!(gouraud.pipeline_statistics.is_some(), "{:?}", gouraud.pipeline_statistics_unavailable);
        }
        match (gouraud.lighting_evaluations(), phong.lighting_evaluations()) {
            (Some(g), Some(p)) => {
                // Vertex shading runs at least once per vertex drawn and at most once per
                // triangle corner (no reuse at all).
                assert!((v..=3 * t).contains(&g), "{v} vertices, {t} triangles: {g} vertex invocations");
                let bound = fragment_bound(&scene, &mesh);
                assert!(
                    (covered..=bound).contains(&p),
                    "{covered} covered pixels: {p} fragment invocations, bound {bound}"
                );
                let statistics = gouraud.pipeline_statistics.unwrap();
                assert_eq!(statistics.clipper_primitives_out, t, "every triangle is in view");
            }
            _ => {
                assert!(!vulkan, "Vulkan counts invocations");
                assert!(gouraud.pipeline_statistics.is_none() && gouraud.pipeline_statistics_unavailable.is_some());
            }
        }
        if let Some(time) = &phong.gpu_time_ms {
            assert_eq!(time.repetitions, 3);
            assert!(time.min <= time.median && time.median <= time.max && time.min >= 0.0);
        }
    }
}

#[test]
fn finalists_are_measured_with_their_repetitions_interleaved() {
    let (ctx, renderer) = gpu();
    let scenes = [plane(1), sphere(3), small(Scene::default())];
    let meshes: Vec<shading_study::Mesh> = scenes.iter().map(|s| shading_study::load_mesh(s).unwrap()).collect();
    let prepared: Vec<_> = scenes.iter().zip(&meshes).map(|(s, m)| renderer.prepare(s, m).unwrap()).collect();
    let passes = [(&prepared[0], Phong), (&prepared[1], Gouraud), (&prepared[2], Phong)];
    let measured = renderer.measure_interleaved(&passes, 5).unwrap();
    let sizes: Vec<(ShadingModel, u32)> = measured.costs.iter().map(|c| (c.model, c.vertices)).collect();
    let expected: Vec<(ShadingModel, u32)> =
        passes.iter().zip(&meshes).map(|((_, model), mesh)| (*model, mesh.vertex_count() as u32)).collect();
    assert_eq!(sizes, expected, "each cost is its own pass's");
    match measured.costs.iter().map(|c| c.gpu_time_ms.as_ref()).collect::<Option<Vec<_>>>() {
        Some(times) => {
            // The GPU's own begin timestamps put the passes in rounds: 0 1 2 0 1 2 …
            let rounds: Vec<usize> = (0..15).map(|k| k % 3).collect();
            assert_eq!(measured.order, rounds);
            assert!(times.iter().all(|t| t.repetitions == 5 && t.min <= t.median && t.median <= t.max));
        }
        None => {
            assert!(ctx.report.backend != "vulkan", "lavapipe has timestamps: their absence is a failure");
            assert!(measured.order.is_empty() && measured.costs.iter().all(|c| c.gpu_time_unavailable.is_some()));
        }
    }
    // Pipeline statistics are each pass's own: the sphere's vertex count is not the plane's.
    if let Some(stats) = measured.costs[1].pipeline_statistics.as_ref() {
        assert!(stats.vertex_shader_invocations >= meshes[1].vertex_count() as u64);
    }
}

#[test]
fn a_specialized_pipeline_gives_the_general_pipelines_image() {
    let (_, renderer) = gpu();
    let mut no_specular = small(Scene::default());
    no_specular.material.ks = 0.0;
    let mut no_ambient = small(Scene::default());
    no_ambient.ambient_light.color = shading_study::scene::Rgb([0.0; 3]);
    for (scene, expected) in [
        (no_specular, Specialization { specular: false, ..Specialization::GENERAL }),
        (no_ambient, Specialization { ambient: false, ..Specialization::GENERAL }),
    ] {
        let mesh = shading_study::load_mesh(&scene).unwrap();
        let prepared = renderer.prepare(&scene, &mesh).unwrap();
        assert_eq!(prepared.specialization, expected);
        for model in ShadingModel::ALL {
            let specialized = renderer.render(&prepared, model).unwrap();
            let general = renderer.render_specialized(&prepared, model, Specialization::GENERAL).unwrap();
            assert_eq!(specialized.color, general.color, "{model} {expected:?}");
        }
    }
    assert_eq!(Specialization::for_scene(&Scene::default()), Specialization::GENERAL);
}

#[test]
fn the_quick_suite_runs_end_to_end_and_writes_every_file() {
    // In-process, through the application layer the binary calls.
    let out = tempfile::tempdir().unwrap();
    let settings = RunSettings { suite: "quick".into(), repetitions: 2, ..RunSettings::default() };
    let outcome = shading_study::jobs::run_suite_to(&settings, out.path(), &shading_study::jobs::Quiet).unwrap();
    assert_eq!(outcome.failed, 0);
    let summary: shading_study::SummaryReport =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap()).unwrap();
    let timings: shading_study::TimingsReport =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("timings.json")).unwrap()).unwrap();
    assert_eq!((&summary, &timings), (&outcome.summary, &outcome.timings), "the files are the reports returned");
    assert_eq!(summary.schema, "shading-study/summary/2");
    assert_eq!(summary.cases.len(), 6);
    assert_eq!(timings.cases.len(), 6);
    for case in &summary.cases {
        let r = case.result().unwrap_or_else(|| panic!("{case:?}"));
        let dir = out.path().join(&case.id);
        // The case's diff.json carries the numbers summary.json states for it.
        let report: shading_study::DiffReport =
            serde_json::from_str(&std::fs::read_to_string(dir.join("diff.json")).unwrap()).unwrap();
        let s = &report.color.max_channel;
        let h = report.highlights.as_ref().unwrap();
        assert_eq!((s.p99, s.rmse, s.mean, s.max), (r.p99, r.rmse, r.mean, r.max), "{}", case.id);
        assert_eq!((h.max_error, &h.totals), (r.highlight_max, &r.highlights), "{}", case.id);
        assert_eq!(report.flip.map(|f| f.mean), r.flip, "{}", case.id);
        assert_eq!(report.attribution.as_ref().and_then(|a| a.specular_share), r.specular_share, "{}", case.id);
        assert_eq!(report.coverage.reference, r.covered_pixels, "{}", case.id);
        // Every picture decodes, at the image's size where it is the image.
        let size = (report.width, report.height);
        for file in ["gouraud.png", "phong.png", "highlights.png"] {
            let image = crate::common::png(&dir.join(file), None);
            assert_eq!((image.width().min(size.0), image.height().min(size.1)), size, "{}/{file}", case.id);
        }
        let heatmap = crate::common::png(&dir.join("heatmap.png"), None);
        assert_eq!((heatmap.width(), heatmap.height()), (size.0 + 84, size.1.max(160)), "{}/heatmap.png", case.id);
        let composite = crate::common::png(&dir.join("composite.png"), None);
        assert!(composite.width() > 3 * size.0.min(1024) / 2, "{}/composite.png", case.id);
    }
    for plot in ["icosphere-level-error-vs-vertices.png", "icosphere-level-pareto.png", "plane-grid-pareto.png"] {
        crate::common::png(&out.path().join("plots").join(plot), Some((1000, 500)));
    }
    for strip in ["icosphere-level-filmstrip.png", "plane-grid-filmstrip.png"] {
        crate::common::png(&out.path().join("plots").join(strip), None);
    }
    // The suite's refinement: its files, and its report in the summary.
    let refined = out.path().join("refine/exercise");
    assert!(refined.join("refined.obj").is_file() && refined.join("refine.json").is_file());
    for file in ["heatmap-before.png", "heatmap-after.png", "wireframe.png"] {
        crate::common::png(&refined.join(file), None);
    }
    let written: shading_study::RefineReport =
        serde_json::from_str(&std::fs::read_to_string(refined.join("refine.json")).unwrap()).unwrap();
    assert_eq!(written, summary.refinements[0], "refine.json is the summary's refinement");
    assert_eq!(summary.refinements.len(), 1);
    assert!(summary.refinements[0].meets_budget, "{}", summary.refinements[0].statement);
    assert_eq!(timings.refinements[0].name, "exercise");
    let plane = summary.sweeps.iter().find(|s| s.name == "plane-grid").unwrap();
    assert_eq!(plane.answers.len(), 1);
    assert!(timings.wall_ms > 0.0 && timings.stages.render_ms > 0.0);
    // Every answer says what decided it, and every finalists' round was interleaved.
    assert!(timings.answers.iter().all(|a| !a.chosen.is_empty()));
    for round in &timings.finalists {
        assert!(round.error.is_none() && round.passes.len() >= 2, "{round:?}");
        let n = round.passes.len() as u32;
        if round.passes.iter().all(|p| p.gpu_time_ms.is_some()) {
            assert_eq!(round.order, (0..round.rounds * n).map(|k| k % n).collect::<Vec<_>>());
        }
    }
}

#[test]
fn two_runs_of_the_quick_suite_give_the_same_answers() {
    // The summary's answers (budget, then evaluations) are the same bytes; the GPU-time
    // ranking may pick either of two configurations whose costs sit at the edge of a tie,
    // so of it only what cannot flip is asserted: each pick meets the budget.
    let settings = RunSettings { suite: "quick".into(), ..RunSettings::default() };
    let run = || {
        let out = tempfile::tempdir().unwrap();
        let outcome = shading_study::jobs::run_suite_to(&settings, out.path(), &shading_study::jobs::Quiet).unwrap();
        (std::fs::read(out.path().join("summary.json")).unwrap(), outcome)
    };
    let (first_bytes, first) = run();
    let (second_bytes, second) = run();
    assert!(first_bytes == second_bytes, "summary.json differs between two runs");
    for outcome in [&first, &second] {
        for timed in &outcome.timings.answers {
            let sweep = outcome.summary.sweeps.iter().find(|s| s.name == timed.sweep).unwrap();
            let series = sweep.answers.iter().find(|a| a.series_value == timed.series_value).unwrap();
            for c in &timed.chosen {
                let judged = series
                    .answer
                    .configurations
                    .iter()
                    .find(|j| j.choice.case == c.choice.case && j.choice.model == c.choice.model);
                assert!(judged.is_some_and(|j| j.meets_budget), "{}: {} meets the budget", timed.sweep, c.choice.case);
            }
        }
    }
    // Not vacuous: at least one answer had more than one configuration meeting the budget
    // (which the budget alone decides), so costs or a tie rule chose among them.
    let several = first
        .summary
        .sweeps
        .iter()
        .flat_map(|s| &s.answers)
        .any(|a| a.answer.configurations.iter().filter(|j| j.meets_budget).count() > a.answer.chosen.len());
    assert!(several, "some question has more than one configuration within budget");
}

/// p99 (nearest rank) of the max-channel colour error over the pixels both frames cover,
/// computed directly.
fn p99_error(reference: &shading_study::Frame, test: &shading_study::Frame) -> f64 {
    let mut errors: Vec<f32> = (0..reference.color.len())
        .filter(|&i| reference.is_covered(i) && test.is_covered(i))
        .map(|i| {
            (0..3)
                .map(|c| (test.color[i][c].clamp(0.0, 1.0) - reference.color[i][c].clamp(0.0, 1.0)).abs())
                .fold(0.0, f32::max)
        })
        .collect();
    errors.sort_by(f32::total_cmp);
    let rank = (0.99 * errors.len() as f64).ceil() as usize;
    f64::from(errors[rank.max(1) - 1])
}

/// The largest max-channel error (displayed values) of `test` against `reference` over the
/// pixels both cover where the reference's specular factor is at least τ = 0.1: the
/// budget's highlight criterion, computed directly.
fn highlight_error(reference: &shading_study::Frame, test: &shading_study::Frame) -> f64 {
    let terms = reference.terms.as_ref().expect("rendered frames have terms");
    let mut worst = 0f64;
    for (i, term) in terms.iter().enumerate() {
        if reference.is_covered(i) && test.is_covered(i) && term[1] >= 0.1 {
            for c in 0..3 {
                let d = (test.color[i][c].clamp(0.0, 1.0) - reference.color[i][c].clamp(0.0, 1.0)).abs();
                worst = worst.max(f64::from(d));
            }
        }
    }
    worst
}

#[test]
fn subdivision_converges_to_phong_on_the_mesh_as_authored() {
    let (_, renderer) = gpu();
    let render = |levels: u32| {
        let mut scene = Scene::default();
        scene.object.subdivide = levels;
        let mesh = shading_study::load_mesh(&scene).unwrap();
        let prepared = renderer.prepare(&scene, &mesh).unwrap();
        (
            renderer.render(&prepared, ShadingModel::Gouraud).unwrap(),
            renderer.render(&prepared, ShadingModel::Phong).unwrap(),
        )
    };
    let reference = render(0).1;
    let (mut gouraud_before, mut phong_before) = (f64::INFINITY, f64::INFINITY);
    for levels in 1..=4 {
        let (gouraud, phong) = render(levels);
        let (g, p) = (highlight_error(&reference, &gouraud), highlight_error(&reference, &phong));
        assert!(
            g < gouraud_before,
            "subdivide {levels}: Gouraud's highlight error {g} did not fall below {gouraud_before}"
        );
        assert!(p < phong_before, "subdivide {levels}: Phong's highlight error {p} did not fall below {phong_before}");
        (gouraud_before, phong_before) = (g, p);
    }
    // Renormalizing at every level moved the normal field: Phong at subdivide 4 stayed
    // 72/255 and Gouraud 73/255 off the authored mesh. Interpolating once converges.
    assert!(
        phong_before < 10.0 / 255.0 && gouraud_before < 50.0 / 255.0,
        "Phong {phong_before}, Gouraud {gouraud_before}"
    );
}

/// Mean angle in degrees between the normals at the ends of each edge (each edge once).
fn mean_edge_angle(mesh: &shading_study::Mesh) -> f64 {
    let mut edges = std::collections::BTreeSet::new();
    for t in mesh.indices.chunks_exact(3) {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let normal = |i: u32| glam::DVec3::from(mesh.normals[i as usize].map(f64::from)).normalize();
    let sum: f64 = edges.iter().map(|&(a, b)| normal(a).dot(normal(b)).clamp(-1.0, 1.0).acos()).sum();
    (sum / edges.len() as f64).to_degrees()
}

/// Keeps every Gouraud frame and the level-8 references' Phong frames of a run.
struct FrameKeeper(std::sync::Mutex<std::collections::HashMap<(String, ShadingModel), shading_study::Frame>>);

impl Observer for FrameKeeper {
    fn case_ran(&self, a: &CaseArtifacts, _: &mut Stages) -> Result<(), shading_study::Error> {
        let mut frames = self.0.lock().unwrap();
        // Every case of the sweep is judged against its level-8 reference or is one.
        let (gouraud, phong) = a.frames.expect("the sweep's cases keep their frames");
        frames.insert((a.id.to_owned(), ShadingModel::Gouraud), gouraud.clone());
        if a.id.starts_with("icosphere-level/level-8_") {
            frames.insert((a.id.to_owned(), ShadingModel::Phong), phong.clone());
        }
        Ok(())
    }
}

#[test]
fn the_icosphere_sweep_requires_finer_meshes_for_sharper_highlights_as_one_over_root_m() {
    // The default suite's icosphere sweep (levels 3–8 × shininess 10…5000) as it ships.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let suite_path = root.join("assets/suites/default.json");
    let mut suite = SuiteFile::from_json(&std::fs::read_to_string(&suite_path).unwrap(), &suite_path).unwrap();
    suite.sweeps.retain(|s| s.name == "icosphere-level");
    let cases = suite.cases(&suite_path, |p| std::fs::read_to_string(p).map_err(|e| e.to_string()));
    assert_eq!(cases.len(), 30);
    let (ctx, renderer) = gpu();
    let options =
        StudyOptions { diff: DiffOptions { flip: false, ..Default::default() }, repetitions: 1, ..Default::default() };
    // Every Gouraud frame and the references' Phong frames, for the direct check below.
    let keeper = FrameKeeper(std::sync::Mutex::new(std::collections::HashMap::new()));
    let outcome = run_suite(ctx, renderer, "default", &cases, &options, &keeper);
    assert_eq!(outcome.failed, 0);
    let frames = keeper.0.into_inner().unwrap();
    let sweep = &outcome.summary.sweeps[0];
    assert_eq!((sweep.reference_per, sweep.reference_value), (ReferencePer::Sweep, Some(8.0)));
    let budget = Budget::default();

    let mut required_before = 0.0;
    let mut points = Vec::new();
    for answer in &sweep.answers {
        let m = answer.series_value.unwrap();
        let required = answer.answer.gouraud_required.unwrap_or(f64::INFINITY);
        assert!(required >= required_before, "shininess {m} requires level {required}, below {required_before}");
        required_before = required;
        let Some(level) = answer.answer.gouraud_required else { continue };
        // At the chosen level no pixel of any reference highlight is off by more than the
        // budget; one level coarser some pixel is (or another criterion fails).
        let id = |l: f64| format!("icosphere-level/level-{l}_shininess-{m}");
        let reference = &frames[&(id(8.0), ShadingModel::Phong)];
        let error = highlight_error(reference, &frames[&(id(level), ShadingModel::Gouraud)]);
        assert!(error <= budget.highlight_max, "shininess {m}, level {level}: highlight error {error}");
        // One level coarser (the sweep starts at 3) fails: the answer is not a level too fine.
        let coarser = id(level - 1.0);
        let judged =
            answer.answer.configurations.iter().find(|j| j.choice.case == coarser && j.choice.model == Gouraud);
        let judged = judged.expect("the coarser level was judged");
        assert!(!judged.meets_budget, "shininess {m}: {coarser} meets the budget too");
        let coarse_frame = &frames[&(coarser.clone(), ShadingModel::Gouraud)];
        let (h, p99) = (highlight_error(reference, coarse_frame), p99_error(reference, coarse_frame));
        let other = judged.failures.iter().any(|f| !matches!(f.criterion, Metric::P99 | Metric::HighlightMax));
        assert!(
            h > budget.highlight_max || p99 > budget.p99 || other,
            "shininess {m}: {coarser} is within the budget on its frames (highlight {h}, p99 {p99}) yet judged failing"
        );
        points.push((m, mean_edge_angle(&shading_study::mesh::icosphere(level as u32))));
    }
    assert!(points.len() >= 4, "Gouraud meets the budget for most shininess values: {points:?}");
    // Least squares of ln(angle) on ln(m), in f64 by hand.
    let n = points.len() as f64;
    let (x, y): (Vec<f64>, Vec<f64>) = points.iter().map(|(m, a)| (m.ln(), a.ln())).unzip();
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let slope = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum::<f64>()
        / x.iter().map(|a| (a - mx).powi(2)).sum::<f64>();
    assert!((slope + 0.5).abs() <= 0.2, "required edge angle ∝ m^{slope}; theory −0.5");
    // The study's own fit (what FINDINGS.md states) is the same law.
    let fitted =
        shading_study::study::power_law(&shading_study::study::required_edge_angles(&outcome.summary, sweep)).unwrap();
    assert!((fitted.0 - slope).abs() < 1e-6, "study fit {} vs {slope}", fitted.0);
}
