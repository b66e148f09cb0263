//! Refinement over a range of views, not samples of it: split on the CPU to a bound over a
//! dense sample of the range ([`super::bound`]), refine for a few views of the range, then
//! search the range for the worst view the mesh has not been refined for (a
//! dense scan at low resolution, then a local search at full resolution around the worst
//! few), add it if it breaks the budget, and repeat until the search finds none. Views
//! drawn at random from the range, that the loop never used, then certify the mesh; a
//! draw that fails adds its failing views and a new draw is made.

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

use super::bound::{split_over_range, BoundOptions};
use super::judge::ViewJudgement;
use super::{adapt, judge_view, Adapted, Reference, RefineOptions, Tested, View};
use crate::diff::Diff;
use crate::error::Error;
use crate::frame::Frame;
use crate::gpu::Renderer;
use crate::mesh::{Mesh, Refiner};
use crate::metric::Metric;
use crate::report::{
    BoundReport, Budget, Certificate, Measured, RangeReport, RangeView, RefineIteration, RefineVerdict, ScanSettings,
    ViewSearch,
};
use crate::scene::{Scene, ViewPoint, ViewRange};
use crate::study::observer::Observer;

/// How a range is searched and certified.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeOptions {
    /// Views the refinement starts from, on a grid over the range.
    pub start_views: usize,
    /// Views of the dense scan, on a grid over the range.
    pub scan_views: usize,
    /// The scan's image is the scene's divided by this.
    pub scan_divisor: u32,
    /// The scan's worst views searched around at full resolution; each that breaks the
    /// budget is added.
    pub candidates: usize,
    /// The local search stops at this step, degrees.
    pub finest_step_deg: f64,
    /// Views judged at full resolution around one candidate, at most.
    pub evaluations_per_candidate: u32,
    /// Views drawn at random to certify the mesh.
    pub certify_views: usize,
    /// The seed of the first draw; each later draw adds one.
    pub seed: u64,
    /// The most searches for a worst view.
    pub max_searches: u32,
    /// The most draws of certifying views.
    pub max_draws: u32,
    /// The bound the loop starts from.
    pub bound: BoundOptions,
}

impl Default for RangeOptions {
    fn default() -> Self {
        RangeOptions {
            start_views: 24,
            scan_views: 72,
            scan_divisor: 4,
            candidates: 4,
            finest_step_deg: 0.25,
            evaluations_per_candidate: 24,
            certify_views: 24,
            seed: 1,
            max_searches: 32,
            max_draws: 3,
            bound: BoundOptions::default(),
        }
    }
}

/// What moves in a refinement and over which range.
#[derive(Debug, Clone, PartialEq)]
pub struct DeclaredViews {
    /// The scene every view is made from.
    pub base: Scene,
    /// What moves.
    pub range: ViewRange,
    /// How it is searched and certified.
    pub options: RangeOptions,
}

impl DeclaredViews {
    /// `range` of `base`, searched and certified as [`RangeOptions::default`] says.
    pub fn new(base: Scene, range: ViewRange) -> DeclaredViews {
        DeclaredViews { base, range, options: RangeOptions::default() }
    }

    /// The views `scene` declares (its `views`), if it declares any.
    pub fn of_scene(scene: &Scene) -> Option<DeclaredViews> {
        scene.views.clone().map(|range| DeclaredViews::new(scene.clone(), range))
    }
}

/// How much of the budget a view uses: the largest criterion's value over its limit, a
/// count over its allowance scoring 1 + the excess (so every failing view scores above 1
/// and every passing one at most 1).
pub fn load(measured: &Measured, budget: &Budget) -> (f64, Metric) {
    let mut worst = (0.0, Metric::HighlightMax);
    for criterion in Metric::BUDGET {
        let (Some(value), Some(limit)) = (measured.value(criterion), budget.limit(criterion)) else {
            continue;
        };
        let counted = matches!(criterion, Metric::Missed | Metric::Attenuated | Metric::Distorted | Metric::Spurious);
        let l = if counted {
            if value > limit {
                1.0 + value - limit
            } else if limit > 0.0 {
                value / (limit + 1.0)
            } else {
                0.0
            }
        } else if limit > 0.0 {
            value / limit
        } else if value > 0.0 {
            1.0 + value
        } else {
            0.0
        };
        if l > worst.0 {
            worst = (l, criterion);
        }
    }
    worst
}

/// The smallest side of a scan's image.
const SCAN_MIN_SIDE: u32 = 16;

/// `scene`'s image size divided by `divisor`, each side at least [`SCAN_MIN_SIDE`] (the
/// size itself for a divisor of 1).
fn scaled_down(scene: &Scene, divisor: u32) -> [u32; 2] {
    let image = &scene.image;
    if divisor <= 1 {
        return [image.width, image.height];
    }
    [image.width, image.height].map(|side| (side / divisor).max(SCAN_MIN_SIDE.min(side)))
}

/// One view of the range ready to judge: its point, its scene and its reference.
pub(crate) struct Probe {
    pub(crate) point: ViewPoint,
    pub(crate) view: View,
    pub(crate) reference: Reference,
}

impl Probe {
    fn new(
        renderer: &Renderer,
        declared: &DeclaredViews,
        mesh: &Mesh,
        point: ViewPoint,
        divisor: u32,
    ) -> Result<Probe, Error> {
        let mut scene = declared.range.apply(&declared.base, &point);
        [scene.image.width, scene.image.height] = scaled_down(&scene, divisor);
        let reference = Reference::of(renderer, &scene, mesh)?;
        Ok(Probe { view: View { name: declared.range.name_of(&point), scene }, point, reference })
    }
}

/// A probe judged on a mesh.
pub(crate) struct Judged {
    pub(crate) range_view: RangeView,
    pub(crate) frame: Frame,
    pub(crate) diff: Diff,
    /// Which triangle of the mesh drew each pixel (+ 1; 0: none).
    pub(crate) ids: Vec<u32>,
}

fn judge_probe(renderer: &Renderer, probe: &Probe, mesh: Tested, options: &RefineOptions) -> Result<Judged, Error> {
    let ViewJudgement { frame, diff, judged, ids } =
        judge_view(renderer, &probe.view, &probe.reference, mesh, options)?;
    let (load, criterion) = load(&judged.measured, &options.budget);
    Ok(Judged { range_view: RangeView { point: probe.point.clone(), judged, load, criterion }, frame, diff, ids })
}

/// What a refinement over a range made, for [`super::refine`] to report.
pub(crate) struct RangeRefined {
    /// The views refined for, in the order they were added.
    pub(crate) refined: Vec<Probe>,
    pub(crate) adapted: Adapted,
    pub(crate) verdict: RefineVerdict,
    pub(crate) report: RangeReport,
    /// The worst view, on the refined mesh.
    pub(crate) worst: (Probe, Judged),
}

/// Refines `refiner`'s mesh until no view of `declared`'s range breaks the budget (see the
/// module's text). `mesh` is the mesh as given, every view's reference.
pub(crate) fn refine_over_range(
    renderer: &Renderer,
    declared: &DeclaredViews,
    mesh: &Mesh,
    refiner: &mut Refiner,
    iterations: &mut Vec<RefineIteration>,
    options: &RefineOptions,
    observer: &dyn Observer,
) -> Result<RangeRefined, Error> {
    let settings = declared.options;
    let range = &declared.range;
    let bound = (settings.bound.views > 0).then(|| {
        let report = split_over_range(
            declared,
            mesh,
            refiner,
            &settings.bound,
            &options.budget,
            options.max_vertices as usize,
            observer,
        );
        observer.range_bounded(&report);
        report
    });
    let mut refined: Vec<Probe> = range
        .grid(settings.start_views)
        .into_iter()
        .map(|p| Probe::new(renderer, declared, mesh, p, 1))
        .collect::<Result<_, _>>()?;
    let scan: Vec<Probe> = range
        .grid(settings.scan_views)
        .into_iter()
        .map(|p| Probe::new(renderer, declared, mesh, p, settings.scan_divisor))
        .collect::<Result<_, _>>()?;
    let mut searches: Vec<ViewSearch> = Vec::new();
    let mut failed_draws = 0;
    loop {
        let views: Vec<View> = refined.iter().map(|p| p.view.clone()).collect();
        let references: Vec<&Reference> = refined.iter().map(|p| &p.reference).collect();
        let adapted = adapt(renderer, &views, &references, refiner, iterations, options, observer)?;
        let stopped = |verdict: RefineVerdict| verdict != RefineVerdict::MeetsBudget;
        if stopped(adapted.verdict) || searches.len() as u32 >= settings.max_searches {
            let verdict = if stopped(adapted.verdict) { adapted.verdict } else { RefineVerdict::SearchLimit };
            let certificate = certify(renderer, declared, mesh, adapted.tested(), failed_draws, options)?;
            observer.range_certified(&certificate.0);
            return finish(renderer, declared, mesh, refined, adapted, verdict, bound, searches, certificate, options);
        }
        let (search, failing) = search(renderer, declared, mesh, &scan, adapted.tested(), options)?;
        let breaks = !failing.is_empty();
        let search = ViewSearch { added: failing.len() as u32, refined_views: refined.len() as u32, ..search };
        observer.view_searched(&search);
        searches.push(search);
        if breaks {
            for point in failing {
                refined.push(Probe::new(renderer, declared, mesh, point, 1)?);
            }
            continue;
        }
        // The search finds nothing: draw views the loop never used.
        let certificate = certify(renderer, declared, mesh, adapted.tested(), failed_draws, options)?;
        observer.range_certified(&certificate.0);
        let failing: Vec<ViewPoint> = certificate
            .1
            .iter()
            .filter(|j| !j.range_view.judged.failures.is_empty())
            .map(|j| j.range_view.point.clone())
            .collect();
        if failing.is_empty() || failed_draws + 1 >= settings.max_draws {
            let verdict =
                if failing.is_empty() { RefineVerdict::MeetsBudget } else { RefineVerdict::CertificateFailed };
            return finish(renderer, declared, mesh, refined, adapted, verdict, bound, searches, certificate, options);
        }
        failed_draws += 1;
        for point in failing {
            refined.push(Probe::new(renderer, declared, mesh, point, 1)?);
        }
    }
}

/// The scan's worst views, then a local search at full resolution around each: a compass
/// search, each parameter moved by ± a step, the step halved when no move finds a worse
/// view, down to the finest step.
fn search(
    renderer: &Renderer,
    declared: &DeclaredViews,
    mesh: &Mesh,
    scan: &[Probe],
    current: Tested,
    options: &RefineOptions,
) -> Result<(ViewSearch, Vec<ViewPoint>), Error> {
    let settings = declared.options;
    let mut scanned: Vec<(f64, usize)> = Vec::with_capacity(scan.len());
    for (k, probe) in scan.iter().enumerate() {
        scanned.push((judge_probe(renderer, probe, current, options)?.range_view.load, k));
    }
    // Worst first; ties keep the grid's order.
    scanned.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let steps = declared.range.grid_step(settings.scan_views);
    let mut worst: Option<Judged> = None;
    let mut failing: Vec<ViewPoint> = Vec::new();
    let mut evaluated = 0;
    for &(_, k) in scanned.iter().take(settings.candidates.max(1)) {
        let mut best =
            judge_probe(renderer, &Probe::new(renderer, declared, mesh, scan[k].point.clone(), 1)?, current, options)?;
        evaluated += 1;
        let mut step: Vec<f64> = steps.iter().map(|s| s / 2.0).collect();
        let mut budget = settings.evaluations_per_candidate.saturating_sub(1);
        while budget > 0 && step.iter().any(|&s| s >= settings.finest_step_deg) {
            let mut moved = false;
            'moves: for d in 0..step.len() {
                for sign in [1.0, -1.0] {
                    if budget == 0 {
                        break 'moves;
                    }
                    let mut point = best.range_view.point.clone();
                    point[d] += sign * step[d];
                    let point = declared.range.clamp(&point);
                    if point == best.range_view.point {
                        continue;
                    }
                    let probe = Probe::new(renderer, declared, mesh, point, 1)?;
                    let judged = judge_probe(renderer, &probe, current, options)?;
                    budget -= 1;
                    evaluated += 1;
                    if judged.range_view.load > best.range_view.load {
                        best = judged;
                        moved = true;
                    }
                }
            }
            if !moved {
                step.iter_mut().for_each(|s| *s /= 2.0);
            }
        }
        if !best.range_view.judged.failures.is_empty() && !failing.contains(&best.range_view.point) {
            failing.push(best.range_view.point.clone());
        }
        if worst.as_ref().is_none_or(|w| best.range_view.load > w.range_view.load) {
            worst = Some(best);
        }
    }
    let found = worst.expect("at least one candidate");
    let (scanned_load, k) = scanned[0];
    let search = ViewSearch {
        mesh: super::size(current.mesh),
        refined_views: 0,
        scanned_worst: scan[k].point.clone(),
        scanned_load,
        found: found.range_view.clone(),
        evaluated,
        added: 0,
    };
    Ok((search, failing))
}

/// Views drawn uniformly from the range with draw `draw`'s seed, judged on `current`.
fn certify(
    renderer: &Renderer,
    declared: &DeclaredViews,
    mesh: &Mesh,
    current: Tested,
    draw: u32,
    options: &RefineOptions,
) -> Result<(Certificate, Vec<Judged>), Error> {
    let settings = declared.options;
    let seed = settings.seed + u64::from(draw);
    let mut judged = Vec::with_capacity(settings.certify_views);
    for point in random_views(&declared.range, settings.certify_views, seed) {
        judged.push(judge_probe(renderer, &Probe::new(renderer, declared, mesh, point, 1)?, current, options)?);
    }
    let views: Vec<RangeView> = judged.iter().map(|j| j.range_view.clone()).collect();
    let holds = views.iter().all(|v| v.judged.failures.is_empty());
    Ok((Certificate { seed, views, holds, failed_draws: draw }, judged))
}

fn scan_settings(declared: &DeclaredViews) -> ScanSettings {
    let s = declared.options;
    ScanSettings {
        views: declared.range.grid(s.scan_views).len() as u32,
        width: scaled_down(&declared.base, s.scan_divisor)[0],
        height: scaled_down(&declared.base, s.scan_divisor)[1],
        finest_step_deg: s.finest_step_deg,
    }
}

/// The worst of the last search's find and the certificate's views, judged on the final
/// mesh (the search may have run on an earlier one).
fn worst_view(
    renderer: &Renderer,
    declared: &DeclaredViews,
    mesh: &Mesh,
    current: Tested,
    searches: &[ViewSearch],
    certified: &[Judged],
    options: &RefineOptions,
) -> Result<(Probe, Judged), Error> {
    let mut candidates: Vec<&RangeView> = certified.iter().map(|j| &j.range_view).collect();
    candidates.extend(searches.last().map(|s| &s.found));
    let point = candidates
        .iter()
        .max_by(|a, b| a.load.total_cmp(&b.load))
        .map_or_else(|| declared.range.grid(1).remove(0), |v| v.point.clone());
    let probe = Probe::new(renderer, declared, mesh, point, 1)?;
    let judged = judge_probe(renderer, &probe, current, options)?;
    Ok((probe, judged))
}

#[allow(clippy::too_many_arguments)]
fn finish(
    renderer: &Renderer,
    declared: &DeclaredViews,
    mesh: &Mesh,
    refined: Vec<Probe>,
    adapted: Adapted,
    verdict: RefineVerdict,
    bound: Option<BoundReport>,
    searches: Vec<ViewSearch>,
    certificate: (Certificate, Vec<Judged>),
    options: &RefineOptions,
) -> Result<RangeRefined, Error> {
    let worst = worst_view(renderer, declared, mesh, adapted.tested(), &searches, &certificate.1, options)?;
    let report = RangeReport {
        range: declared.range.describe(),
        bound,
        scan: scan_settings(declared),
        searches,
        worst: worst.1.range_view.clone(),
        certificate: certificate.0,
    };
    Ok(RangeRefined { refined, adapted, verdict, report, worst })
}

/// `count` views drawn uniformly from `range`'s box with ChaCha8 seeded by `seed`.
pub fn random_views(range: &ViewRange, count: usize, seed: u64) -> Vec<ViewPoint> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let bounds = range.bounds();
    (0..count)
        .map(|_| bounds.iter().map(|&[lo, hi]| if hi > lo { rng.random_range(lo..hi) } else { lo }).collect())
        .collect()
}

/// Gouraud on `candidate` (whose triangle t lies in `original`'s triangle `origin[t]`) at
/// each of `points` of `declared`'s range, judged against Phong on `original` there: what
/// a mesh made any way (a rule, uniform subdivision, another refinement) does on views the
/// refinement never used.
pub fn judge_range_views(
    renderer: &Renderer,
    declared: &DeclaredViews,
    original: &Mesh,
    candidate: &Mesh,
    origin: &[u32],
    points: &[ViewPoint],
    options: &RefineOptions,
) -> Result<Vec<RangeView>, Error> {
    let tested = Tested { mesh: candidate, origin };
    points
        .iter()
        .map(|p| {
            let probe = Probe::new(renderer, declared, original, p.clone(), 1)?;
            Ok(judge_probe(renderer, &probe, tested, options)?.range_view)
        })
        .collect()
}
