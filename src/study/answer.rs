//! The trade, answered: every configuration of a sweep judged against its reference under
//! the error budget, and the cheapest one that meets it. Data only: the presentation puts
//! it in words.

use crate::gpu::{Statistic, Timing};
use crate::metric::Metric;
use crate::report::{
    Answer, Budget, Choice, DecidedBy, DecidedQuestion, Failure, Judged, Margin, Measured, Ranking, ReferencePer,
    TiedChoice, TimedAnswer, TimedChoice, Weighed,
};
use crate::shading::ShadingModel;

/// One configuration of a sweep, as the answer sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The configuration.
    pub choice: Choice,
    /// Id of the case whose Phong frame is its reference.
    pub reference: String,
    /// Its error against that reference.
    pub measured: Measured,
    /// Vertices of its mesh.
    pub vertices: u32,
    /// GPU time of its shipped pass, ms, where the adapter has timestamps: from its
    /// finalists' round where it had one, from its case's own measurement otherwise.
    pub gpu_time: Option<Timing>,
    /// Whether `gpu_time` comes from a finalists' round.
    pub remeasured: bool,
}

/// The statistic of a pass's repetitions that GPU time is ranked by: of the median and the
/// minimum, the one steadier from run to run of the default suite (bench/reproducible.sh on
/// lavapipe, seven sets of 3–5 runs; range over mean between runs, median over passes):
/// every case's first measurement moved 34 % (mean over the sets) at its minimum and 37 %
/// at its median, steadier at the minimum in 6 sets of 7; the finalists' interleaved
/// rounds 21 % either way. Noise on a shared machine only ever adds time, so the fastest
/// pass is the one least touched by it.
pub const RANKED_STATISTIC: Statistic = Statistic::Minimum;

/// How far a statistic moves between runs of the same suite, relative to its value: in
/// bench/reproducible.sh the finalists' minimum moved by 17–26 % between runs at the median
/// over passes and by 38–58 % at the largest, while one round's interval was often
/// narrower; ranked by those intervals alone, one or two of the default suite's 17 answers
/// changed in each of three sets of three runs (costs such as 0.82 against 0.99 ms in one
/// run and 0.79 against 0.79 in the next). So no interval is taken narrower than the value
/// to 50 % above it: costs closer than 1.5× are a tie on this kind of machine, whatever one
/// round's spread says.
pub const RUN_TO_RUN_NOISE: f64 = 0.5;

/// The interval a cost is compared with: `statistic`'s interval in `t`, its upper end at
/// least [`RUN_TO_RUN_NOISE`] above the value.
pub fn noise_interval(t: &Timing, statistic: Statistic) -> (f64, f64) {
    let (low, high) = statistic.interval(t);
    (low, high.max(statistic.value(t) * (1.0 + RUN_TO_RUN_NOISE)))
}

/// A configuration whose fastest pass took more than this many times the fastest pass of
/// the cheapest configuration is not a finalist: within one run here, passes of identical
/// work measured up to 2.1 times apart.
pub const FINALIST_MARGIN: f64 = 3.0;

/// At most this many finalists per question, the fastest first.
pub const MAX_FINALISTS: usize = 8;

impl Candidate {
    /// Its GPU time under `statistic`, ms.
    pub fn time(&self, statistic: Statistic) -> Option<f64> {
        self.gpu_time.as_ref().map(|t| statistic.value(t))
    }
}

/// The criteria of `budget` that `measured` breaks, in the budget's field order.
pub fn failures(measured: &Measured, budget: &Budget) -> Vec<Failure> {
    Metric::BUDGET
        .into_iter()
        .filter_map(|criterion| {
            let value = measured.value(criterion)?;
            let limit = budget.limit(criterion)?;
            (value > limit).then_some(Failure { criterion, value, limit, excess: value - limit })
        })
        .collect()
}

/// Whether `candidate` meets every criterion of `budget`.
pub fn meets(candidate: &Candidate, budget: &Budget) -> bool {
    failures(&candidate.measured, budget).is_empty()
}

/// Cheapest first: by the ranked cost (GPU time under [`RANKED_STATISTIC`], without its
/// noise), then by the tie rule.
pub fn cheaper(a: &Candidate, b: &Candidate, rank: Ranking) -> std::cmp::Ordering {
    let key = |c: &Candidate| match rank {
        Ranking::GpuTime => c.time(RANKED_STATISTIC).unwrap_or(f64::INFINITY),
        Ranking::Evaluations => c.choice.evaluations as f64,
    };
    key(a).total_cmp(&key(b)).then(by_tie_rule(a, b))
}

/// The tie rule: fewer evaluations, then fewer vertices. Equal on both, two stay in the
/// order they come in, the suite's (its cases in order, Gouraud before Phong): every sort
/// and minimum here is stable, so that order decides, as the statement says ("suite
/// order"), and not the case ids' spelling (`level-10` sorts before `level-2`).
fn by_tie_rule(a: &Candidate, b: &Candidate) -> std::cmp::Ordering {
    a.choice.evaluations.cmp(&b.choice.evaluations).then(a.vertices.cmp(&b.vertices))
}

/// A question's chosen configuration and what decided it.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision<'a> {
    /// The chosen configuration.
    pub chosen: &'a Candidate,
    /// What decided it.
    pub by: DecidedBy,
    /// The others that cost the same within noise, cheapest by the tie rule first (empty
    /// unless a tie rule decided).
    pub tied: Vec<&'a Candidate>,
    /// Where GPU time decided: the cheapest of the rest, which it beat beyond noise.
    pub runner_up: Option<&'a Candidate>,
}

/// Chooses among `meeting` (the configurations that meet the budget) by `rank`. By GPU
/// time, configurations are compared with their noise: those whose [`noise_interval`]
/// starts at or below the lowest upper end of any could each be the fastest, and when that is more than one, the tie rule decides. Where some were measured
/// again in a finalists' round, only those compete: the first measurement showed the rest
/// far slower.
pub fn choose<'a>(meeting: &[&'a Candidate], rank: Ranking, statistic: Statistic) -> Option<Decision<'a>> {
    let decision = |chosen, by| Decision { chosen, by, tied: vec![], runner_up: None };
    match meeting {
        [] => return None,
        [only] => return Some(decision(only, DecidedBy::Budget)),
        _ => {}
    }
    if rank == Ranking::Evaluations || meeting.iter().any(|c| c.gpu_time.is_none()) {
        let chosen = meeting.iter().copied().min_by(|a, b| cheaper(a, b, Ranking::Evaluations))?;
        return Some(decision(chosen, DecidedBy::Evaluations));
    }
    let remeasured: Vec<&Candidate> = meeting.iter().copied().filter(|c| c.remeasured).collect();
    let pool = if remeasured.len() >= 2 { remeasured } else { meeting.to_vec() };
    let interval =
        |c: &Candidate| c.gpu_time.as_ref().map_or((f64::INFINITY, f64::INFINITY), |t| noise_interval(t, statistic));
    let lowest_high = pool.iter().map(|c| interval(c).1).fold(f64::INFINITY, f64::min);
    let mut contenders: Vec<&Candidate> = pool.iter().copied().filter(|c| interval(c).0 <= lowest_high).collect();
    contenders.sort_by(|a, b| by_tie_rule(a, b));
    let chosen = contenders[0];
    if contenders.len() == 1 {
        let runner_up =
            pool.iter().copied().filter(|c| !std::ptr::eq(*c, chosen)).min_by(|a, b| cheaper(a, b, Ranking::GpuTime));
        return Some(Decision { chosen, by: DecidedBy::GpuTime, tied: vec![], runner_up });
    }
    let next = contenders[1];
    let by = if chosen.choice.evaluations < next.choice.evaluations {
        DecidedBy::TieEvaluations
    } else if chosen.vertices < next.vertices {
        DecidedBy::TieVertices
    } else {
        DecidedBy::TieOrder
    };
    Some(Decision { chosen, by, tied: contenders[1..].to_vec(), runner_up: None })
}

/// The configurations of `q` worth measuring again together: those that meet `budget`
/// whose fastest pass is within [`FINALIST_MARGIN`] of the fastest pass of any, and
/// always the fastest of each model, at most [`MAX_FINALISTS`]. Empty when fewer than
/// two meet the budget or one has no GPU time: there is nothing for time to decide.
pub fn finalists<'a>(q: &Question<'a>, budget: &Budget) -> Vec<&'a Candidate> {
    let meeting: Vec<&Candidate> = q.candidates.iter().copied().filter(|c| meets(c, budget)).collect();
    let fastest = |c: &Candidate| c.time(Statistic::Minimum).unwrap_or(f64::INFINITY);
    if meeting.len() < 2 || meeting.iter().any(|c| c.gpu_time.is_none()) {
        return vec![];
    }
    let mut by_speed = meeting;
    by_speed.sort_by(|a, b| fastest(a).total_cmp(&fastest(b)).then(by_tie_rule(a, b)));
    let best = fastest(by_speed[0]);
    let mut chosen: Vec<&Candidate> = Vec::new();
    for model in ShadingModel::ALL {
        chosen.extend(by_speed.iter().copied().find(|c| c.choice.model == model));
    }
    for c in by_speed.iter().copied().filter(|c| fastest(c) <= FINALIST_MARGIN * best) {
        if chosen.len() >= MAX_FINALISTS.max(2) {
            break;
        }
        if !chosen.iter().any(|d| std::ptr::eq(*d, c)) {
            chosen.push(c);
        }
    }
    // In the order of speed (then the tie rule, then the suite's), whichever rule picked each.
    by_speed.retain(|c| chosen.iter().any(|d| std::ptr::eq(*d, *c)));
    by_speed
}

/// One question of a sweep: the configurations judged against one reference, and the
/// cheapest of them that meets the budget.
#[derive(Debug, Clone, PartialEq)]
pub struct Question<'a> {
    /// The parameter value the question is about (for a per-value reference), if any.
    pub value: Option<f64>,
    /// Its configurations, in suite order (the tie rule's last word).
    pub candidates: Vec<&'a Candidate>,
    /// The cheapest that meets the budget and what decided it, if any meets it.
    pub decision: Option<Decision<'a>>,
}

impl<'a> Question<'a> {
    /// The cheapest configuration that meets the budget, if any does.
    pub fn chosen(&self) -> Option<&'a Candidate> {
        self.decision.as_ref().map(|d| d.chosen)
    }

    /// Its configurations of one model, cheapest first.
    pub fn of_model(&self, model: ShadingModel, rank: Ranking) -> Vec<&'a Candidate> {
        let mut v: Vec<&Candidate> = self.candidates.iter().copied().filter(|c| c.choice.model == model).collect();
        v.sort_by(|a, b| cheaper(a, b, rank));
        v
    }
}

/// The questions of a sweep's configurations, undecided: one for a sweep with one
/// reference, one per value where each value is its own.
pub fn questions(per: ReferencePer, candidates: &[Candidate]) -> Vec<Question<'_>> {
    match per {
        ReferencePer::Sweep => vec![Question { value: None, candidates: candidates.iter().collect(), decision: None }],
        ReferencePer::Value => {
            let mut out: Vec<Question> = Vec::new();
            for c in candidates {
                match out.iter_mut().find(|q| q.value == c.choice.value) {
                    Some(q) => q.candidates.push(c),
                    None => out.push(Question { value: c.choice.value, candidates: vec![c], decision: None }),
                }
            }
            out
        }
    }
}

/// The questions of a sweep's configurations, each with its cheapest configuration that
/// meets `budget` by `rank` ([`choose`]).
pub fn decide<'a>(per: ReferencePer, candidates: &'a [Candidate], budget: &Budget, rank: Ranking) -> Vec<Question<'a>> {
    let mut questions = questions(per, candidates);
    for q in &mut questions {
        let meeting: Vec<&Candidate> = q.candidates.iter().copied().filter(|c| meets(c, budget)).collect();
        q.decision = choose(&meeting, rank, RANKED_STATISTIC);
    }
    questions
}

/// Where `measured` meets `budget`: the criterion with a limit above 0 whose value comes
/// closest to it (the first of the budget's order on a tie); `None` where one breaks it.
pub fn tightest(measured: &Measured, budget: &Budget) -> Option<Margin> {
    if !failures(measured, budget).is_empty() {
        return None;
    }
    let mut best: Option<Margin> = None;
    for criterion in Metric::BUDGET {
        let (Some(value), Some(limit)) = (measured.value(criterion), budget.limit(criterion)) else { continue };
        if limit > 0.0 && best.as_ref().is_none_or(|b| value / limit > b.value / b.limit) {
            best = Some(Margin { criterion, value, limit });
        }
    }
    best
}

/// A configuration as its question's answer names it, with its cost under `rank`.
fn weighed(c: &Candidate, budget: &Budget, rank: Ranking) -> Weighed {
    let time = c.gpu_time.as_ref().filter(|_| rank == Ranking::GpuTime);
    Weighed {
        choice: c.choice.clone(),
        vertices: c.vertices,
        gpu_time_ms: time.map(|t| RANKED_STATISTIC.value(t)),
        noise_ms: time.map(|t| {
            let (low, high) = noise_interval(t, RANKED_STATISTIC);
            [low, high]
        }),
        reference: c.choice.model == ShadingModel::Phong && c.reference == c.choice.case,
        failures: failures(&c.measured, budget),
        tightest: tightest(&c.measured, budget),
    }
}

/// A decided question as the reports keep it: every configuration its answer names.
fn record(q: &Question, budget: &Budget, rank: Ranking) -> DecidedQuestion {
    let w = |c: &Candidate| weighed(c, budget, rank);
    let cheapest = |model| q.of_model(model, rank).into_iter().next().map(w);
    let meeting = |model| q.of_model(model, rank).into_iter().find(|c| meets(c, budget)).map(w);
    let closest = match q.decision {
        Some(_) => None,
        None => q.candidates.iter().copied().min_by_key(|c| failures(&c.measured, budget).len()).map(w),
    };
    let finest_gouraud = q
        .of_model(ShadingModel::Gouraud, rank)
        .into_iter()
        .max_by(|a, b| a.choice.value.unwrap_or(0.0).total_cmp(&b.choice.value.unwrap_or(0.0)))
        .map(w);
    let d = q.decision.as_ref();
    DecidedQuestion {
        value: q.value,
        reference: q
            .candidates
            .iter()
            .copied()
            .find(|c| c.choice.model == ShadingModel::Phong && c.reference == c.choice.case)
            .map(w),
        chosen: d.map(|d| w(d.chosen)),
        decided_by: d.map(|d| d.by),
        tied_with: d.map_or(vec![], |d| d.tied.iter().copied().map(w).collect()),
        runner_up: d.and_then(|d| d.runner_up).map(w),
        cheapest_gouraud: cheapest(ShadingModel::Gouraud),
        cheapest_phong: cheapest(ShadingModel::Phong),
        gouraud_meeting: meeting(ShadingModel::Gouraud),
        phong_meeting: meeting(ShadingModel::Phong),
        closest,
        finest_gouraud,
    }
}

/// Every configuration judged under `budget`.
fn judged(candidates: &[Candidate], budget: &Budget) -> Vec<Judged> {
    candidates
        .iter()
        .map(|c| {
            let failures = failures(&c.measured, budget);
            Judged {
                choice: c.choice.clone(),
                reference: c.reference.clone(),
                meets_budget: failures.is_empty(),
                failures,
            }
        })
        .collect()
}

/// Answers "what does this scene require" for the configurations of one sweep (or
/// series), ranked by lighting evaluations: the deterministic answer of `summary.json`.
/// Its `statement` is left empty for the presentation to write (`state_answer`).
pub fn answer(per: ReferencePer, candidates: &[Candidate], budget: &Budget) -> Answer {
    let configurations = judged(candidates, budget);
    let gouraud_required = configurations
        .iter()
        .filter(|j| j.choice.model == ShadingModel::Gouraud && j.meets_budget)
        .filter_map(|j| j.choice.value)
        .min_by(f64::total_cmp);
    let decided = decide(per, candidates, budget, Ranking::Evaluations);
    Answer {
        configurations,
        gouraud_required,
        models_required: Vec::new(),
        chosen: decided.iter().filter_map(|q| q.chosen()).map(|c| c.choice.clone()).collect(),
        questions: decided.iter().map(|q| record(q, budget, Ranking::Evaluations)).collect(),
        statement: String::new(),
    }
}

/// How the timed answer ranks `candidates`: by measured GPU time where every one has it,
/// by evaluations otherwise.
pub fn timed_ranking(candidates: &[Candidate]) -> Ranking {
    if !candidates.is_empty() && candidates.iter().all(|c| c.gpu_time.is_some()) {
        Ranking::GpuTime
    } else {
        Ranking::Evaluations
    }
}

/// The same answer ranked by measured GPU time where every configuration has one (by
/// evaluations otherwise): what the study states, in `timings.json`. Its `statement` is
/// left empty for the presentation to write.
pub fn timed_answer(
    sweep: &str,
    series_value: Option<f64>,
    per: ReferencePer,
    candidates: &[Candidate],
    budget: &Budget,
) -> TimedAnswer {
    let rank = timed_ranking(candidates);
    let decided = decide(per, candidates, budget, rank);
    TimedAnswer {
        sweep: sweep.to_owned(),
        series_value,
        ranked_by: rank,
        statistic: RANKED_STATISTIC,
        chosen: decided
            .iter()
            .filter_map(|q| q.decision.as_ref())
            .map(|d| TimedChoice {
                choice: d.chosen.choice.clone(),
                gpu_time_ms: d.chosen.gpu_time.clone(),
                decided_by: d.by,
                tied_with: d
                    .tied
                    .iter()
                    .map(|c| TiedChoice {
                        case: c.choice.case.clone(),
                        model: c.choice.model,
                        gpu_time_ms: c.gpu_time.clone(),
                    })
                    .collect(),
            })
            .collect(),
        questions: decided.iter().map(|q| record(q, budget, rank)).collect(),
        statement: String::new(),
    }
}
