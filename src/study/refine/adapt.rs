//! The adaptive loop: judge the current mesh in every view, mark the triangles that draw
//! a pixel breaking the budget, split them, and repeat.

use crate::diff::Diff;
use crate::error::Error;
use crate::gpu::Renderer;
use crate::mesh::{Mesh, Refiner};
use crate::metric::Metric;
use crate::report::{Budget, Failure, RefineIteration, RefineVerdict, ViewJudged};
use crate::study::observer::{JudgedStep, MeshJudgement, Observer};

use super::judge::{judge, Judgement, Reference, Tested};
use super::{size, RefineOptions, View};

/// The pixels of one view that break the budget: above the p99 limit (when p99 fails),
/// inside a reference highlight or lit pool and above the highlight limit (when that
/// fails), in a spurious one (when those fail), and the whole footprint of a highlight or
/// pool whose verdict the budget rejects: its box, widened by half its size (at least
/// [`FOOTPRINT_MARGIN`] pixels) each way. A distorted highlight's wrong shape lies partly
/// outside the reference region, where no pixel's error alone would split a triangle, so
/// marking only the region's own pixels can stall.
fn breaking_pixels(d: &Diff, failures: &[Failure], budget: &Budget) -> Vec<bool> {
    let fails = |criterion: Metric| failures.iter().any(|f| f.criterion == criterion);
    let verdict_fails = |region: &crate::diff::Region| match region.verdict {
        Some(crate::diff::Verdict::Missed) => fails(Metric::Missed),
        Some(crate::diff::Verdict::Attenuated) => fails(Metric::Attenuated),
        Some(crate::diff::Verdict::Distorted) => fails(Metric::Distorted),
        _ => false,
    };
    // Highlights and lit pools alike: the budget counts both.
    let analyses: Vec<&crate::diff::HighlightAnalysis> =
        [d.highlights.as_ref(), d.light_pools.as_ref()].into_iter().flatten().collect();
    let (width, height) = (d.error.width as i64, d.error.height as i64);
    let footprints: Vec<[i64; 4]> = analyses
        .iter()
        .flat_map(|a| a.highlights.regions.iter().filter(|r| verdict_fails(r)))
        .map(|r| {
            let [x0, y0, x1, y1] = r.bbox.map(i64::from);
            let (mx, my) = (((x1 - x0) / 2).max(FOOTPRINT_MARGIN), ((y1 - y0) / 2).max(FOOTPRINT_MARGIN));
            [(x0 - mx).max(0), (y0 - my).max(0), (x1 + mx).min(width - 1), (y1 + my).min(height - 1)]
        })
        .collect();
    let (p99, highlight, spurious) = (fails(Metric::P99), fails(Metric::HighlightMax), fails(Metric::Spurious));
    (0..d.error.mask.len())
        .map(|i| {
            if !d.error.mask[i] {
                return false;
            }
            let e = f64::from(d.error.max_channel[i]);
            let in_region =
                highlight && e > budget.highlight_max && analyses.iter().any(|a| a.reference_labels[i] != 0);
            let (x, y) = (i as i64 % width, i as i64 / width);
            let in_footprint =
                footprints.iter().any(|&[x0, y0, x1, y1]| (x0..=x1).contains(&x) && (y0..=y1).contains(&y));
            let in_spurious = spurious && analyses.iter().any(|a| a.spurious_labels[i] != 0);
            (p99 && e > budget.p99) || in_region || in_footprint || in_spurious
        })
        .collect()
}

/// The least a rejected highlight's footprint is widened by, in pixels.
const FOOTPRINT_MARGIN: i64 = 2;

/// The adaptive loop's end: why it stopped, the last mesh and its judgement.
pub(crate) struct Adapted {
    pub(crate) verdict: RefineVerdict,
    pub(crate) mesh: Mesh,
    /// Per triangle of `mesh`, the original triangle it lies in.
    pub(crate) origin: Vec<u32>,
    pub(crate) judgement: Judgement,
}

pub(crate) fn judged(step: JudgedStep, mesh: &Mesh, views: &[ViewJudged], observer: &dyn Observer) {
    observer.mesh_judged(&MeshJudgement { step, mesh: size(mesh), views });
}

/// The triangles of the current mesh that draw a pixel breaking the budget in some view,
/// as leaves of the refiner.
fn marked_leaves(leaf: &[u32], judgement: &Judgement, refiner: &Refiner, budget: &Budget) -> Vec<bool> {
    let mut marked = vec![false; refiner.leaf_count()];
    for ((d, judged), ids) in judgement.diffs.iter().zip(&judgement.views).zip(&judgement.ids) {
        if judged.failures.is_empty() {
            continue;
        }
        let breaking = breaking_pixels(d, &judged.failures, budget);
        for (&bad, &id) in breaking.iter().zip(ids) {
            if bad && id != 0 {
                marked[leaf[id as usize - 1] as usize] = true;
            }
        }
    }
    marked
}

/// Splits `refiner`'s mesh where the budget breaks in some view until every view meets
/// it, a limit stops it, or nothing is left to split. Each judged mesh is appended to
/// `iterations`, numbered on from the last there; `options.max_iterations` bounds the
/// rounds of this call.
pub(crate) fn adapt(
    renderer: &Renderer,
    views: &[View],
    references: &[&Reference],
    refiner: &mut Refiner,
    iterations: &mut Vec<RefineIteration>,
    options: &RefineOptions,
    observer: &dyn Observer,
) -> Result<Adapted, Error> {
    let first = iterations.len() as u32;
    loop {
        let conforming = refiner.conforming();
        let current = conforming.mesh;
        let judging = Tested { mesh: &current, origin: &conforming.origin };
        let judgement = judge(renderer, views, references, judging, options)?;
        let k = iterations.len() as u32;
        judged(JudgedStep::Round(k), &current, &judgement.views, observer);
        iterations.push(RefineIteration {
            iteration: k,
            mesh: size(&current),
            views: judgement.views.clone(),
            meets_budget: judgement.meets(),
            marked: 0,
        });
        let verdict = if judgement.meets() {
            Some(RefineVerdict::MeetsBudget)
        } else if k - first >= options.max_iterations {
            Some(RefineVerdict::IterationLimit)
        } else {
            None
        };
        if let Some(verdict) = verdict {
            return Ok(Adapted { verdict, mesh: current, origin: conforming.origin, judgement });
        }
        let marked = marked_leaves(&conforming.leaf, &judgement, refiner, &options.budget);
        let count = marked.iter().filter(|&&m| m).count() as u32;
        if count == 0 {
            return Ok(Adapted {
                verdict: RefineVerdict::NothingToSplit,
                mesh: current,
                origin: conforming.origin,
                judgement,
            });
        }
        if !refiner.split_within(&marked, options.max_vertices as usize) {
            return Ok(Adapted {
                verdict: RefineVerdict::VertexCap,
                mesh: current,
                origin: conforming.origin,
                judgement,
            });
        }
        iterations.last_mut().expect("just pushed").marked = count;
    }
}

impl Adapted {
    /// Its mesh, to judge.
    pub(crate) fn tested(&self) -> Tested<'_> {
        Tested { mesh: &self.mesh, origin: &self.origin }
    }
}
