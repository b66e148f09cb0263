//! A bound over a whole range, computed on the CPU before any view is rendered: the
//! error of vertex lighting on a triangle, in any view, is the difference between the
//! colours interpolated from its corners and the equations evaluated at each point of it
//! (what the per-fragment pass shows there), so it can be evaluated without rasterizing.
//! Every triangle is judged at points of a barycentric grid in each view of a dense
//! sample of the range (back faces skipped, occlusion ignored, so it over-counts), and the
//! triangles whose error passes the target are split, until none does. Between its points
//! and views it is a sample: the rendered loop, its search and its certificate, starting
//! from this mesh, check what lies between.

use std::collections::HashMap;

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use super::range::DeclaredViews;
use crate::mesh::{Conforming, Mesh, Refiner};
use crate::report::{BoundReport, Budget};
use crate::shading::{displayed, shade, VertexInputs};
use crate::study::observer::Observer;

/// How the bound samples the range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundOptions {
    /// Views of the range's grid the triangles are judged in; 0 skips the bound.
    pub views: usize,
    /// Each triangle is judged on the barycentric grid with this many steps per edge.
    pub steps: u32,
    /// The target: this fraction of the budget's highlight error.
    pub fraction: f64,
}

impl Default for BoundOptions {
    fn default() -> Self {
        BoundOptions { views: 180, steps: 4, fraction: 0.75 }
    }
}

/// The sample's views, per object (`[view][object]`), as the equations see them.
fn sample(declared: &DeclaredViews, views: usize) -> Vec<Vec<VertexInputs>> {
    declared
        .range
        .grid(views)
        .iter()
        .map(|point| {
            let scene = declared.range.apply(&declared.base, point);
            (0..scene.object_count()).map(|k| VertexInputs::of(&scene.object_scene(k))).collect()
        })
        .collect()
}

/// A triangle's corners: positions, unit normals (what the vertex pass shades) and the
/// original normal field's interpolants (what the fragment pass interpolates).
struct Corners {
    positions: [DVec3; 3],
    unit_normals: [DVec3; 3],
    interpolants: [DVec3; 3],
}

/// The barycentric grid with `steps` per edge, corners left out (both passes agree there).
fn grid_points(steps: u32) -> Vec<[f64; 3]> {
    let n = steps.max(1);
    let mut points = Vec::new();
    for i in 0..=n {
        for j in 0..=n - i {
            let k = n - i - j;
            if i == n || j == n || k == n {
                continue;
            }
            points.push([i, j, k].map(|c| f64::from(c) / f64::from(n)));
        }
    }
    points
}

/// The largest max-channel difference of the displayed colours over `points` of the
/// triangle in view `s`; 0 for a back face.
fn triangle_error(s: &VertexInputs, corners: &Corners, points: &[[f64; 3]]) -> f64 {
    let p = corners.positions.map(|q| s.model_view.transform_point3(q));
    // Counter-clockwise front faces: the face's normal points toward the eye at the origin.
    if (p[1] - p[0]).cross(p[2] - p[0]).dot(-p[0]) <= 0.0 {
        return 0.0;
    }
    let vertex = [0, 1, 2].map(|k| shade(&s.params, p[k], s.normal_matrix * corners.unit_normals[k]).color);
    let field = corners.interpolants.map(|n| s.normal_matrix * n);
    let mut worst: f64 = 0.0;
    for w in points {
        let interpolated = w[0] * vertex[0] + w[1] * vertex[1] + w[2] * vertex[2];
        let position = w[0] * p[0] + w[1] * p[1] + w[2] * p[2];
        let normal = w[0] * field[0] + w[1] * field[1] + w[2] * field[2];
        let exact = shade(&s.params, position, normal).color;
        let d = interpolated.to_array().map(displayed);
        let e = exact.to_array().map(displayed);
        worst = worst.max((0..3).map(|c| (d[c] - e[c]).abs()).fold(0.0, f64::max));
    }
    worst
}

/// The largest error of the triangle over the sample.
fn worst_over(sample: &[Vec<VertexInputs>], object: usize, corners: &Corners, points: &[[f64; 3]]) -> f64 {
    sample.iter().map(|view| triangle_error(&view[object], corners, points)).fold(0.0, f64::max)
}

fn corners(conforming: &Conforming, interpolants: &[DVec3], t: usize) -> Corners {
    let mesh = &conforming.mesh;
    let v = [0, 1, 2].map(|k| mesh.indices[3 * t + k] as usize);
    Corners {
        positions: v.map(|i| Vec3::from(mesh.positions[i]).as_dvec3()),
        unit_normals: v.map(|i| Vec3::from(mesh.normals[i]).as_dvec3()),
        interpolants: v.map(|i| interpolants[i]),
    }
}

/// Splits `refiner`'s mesh until no triangle's error over `declared`'s sampled views
/// passes the target, or the next round would pass `max_vertices`. `original` is the mesh
/// as given (its objects pick each triangle's transform and material).
pub(crate) fn split_over_range(
    declared: &DeclaredViews,
    original: &Mesh,
    refiner: &mut Refiner,
    options: &BoundOptions,
    budget: &Budget,
    max_vertices: usize,
    observer: &dyn Observer,
) -> BoundReport {
    let target = options.fraction * budget.highlight_max;
    let parts = original.triangle_parts();
    let sample = sample(declared, options.views);
    let points = grid_points(options.steps);
    // A triangle's error depends only on its corners: judged once, kept across rounds.
    let mut judged: HashMap<[u32; 3], f64> = HashMap::new();
    let mut rounds = 0;
    let (worst, converged) = loop {
        let conforming = refiner.conforming();
        let interpolants = refiner.interpolants();
        let keys: Vec<[u32; 3]> = conforming.mesh.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        let fresh: Vec<usize> = (0..keys.len()).filter(|&t| !judged.contains_key(&keys[t])).collect();
        let errors: Vec<f64> = fresh
            .par_iter()
            .map(|&t| {
                let object = parts[conforming.origin[t] as usize] as usize;
                worst_over(&sample, object, &corners(&conforming, interpolants, t), &points)
            })
            .collect();
        judged.extend(fresh.iter().zip(errors).map(|(&t, e)| (keys[t], e)));
        let mut marked = vec![false; refiner.leaf_count()];
        let mut worst: f64 = 0.0;
        for (t, key) in keys.iter().enumerate() {
            let error = judged[key];
            worst = worst.max(error);
            if error > target {
                marked[conforming.leaf[t] as usize] = true;
            }
        }
        let over = marked.iter().filter(|&&m| m).count();
        observer.bound_round(rounds, refiner.vertex_count(), over, worst);
        if over == 0 {
            break (worst, true);
        }
        if !refiner.split_within(&marked, max_vertices) {
            break (worst, false);
        }
        rounds += 1;
    };
    BoundReport {
        views: sample.len() as u32,
        steps: options.steps,
        target,
        rounds,
        vertices: refiner.vertex_count() as u32,
        worst,
        converged,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Scene, ViewRange};
    use crate::shading::LightingParams;
    use glam::{DMat3, DMat4};

    #[test]
    fn the_grid_leaves_out_the_corners() {
        // Steps 4: 15 points of the triangle's grid, 3 of them corners.
        let points = grid_points(4);
        assert_eq!(points.len(), 12);
        assert!(points.iter().all(|w| (w.iter().sum::<f64>() - 1.0).abs() < 1e-12 && w.iter().all(|&c| c < 1.0)));
        // Steps 3: the centroid is among them.
        assert!(grid_points(3).iter().any(|w| w.iter().all(|&c| (c - 1.0 / 3.0).abs() < 1e-12)));
    }

    /// Diffuse only, white, a light along the camera's z: the colour is n·l.
    fn diffuse_only(distance: f64) -> VertexInputs {
        VertexInputs {
            model_view: DMat4::from_translation(DVec3::new(0.0, 0.0, -distance)),
            normal_matrix: DMat3::IDENTITY,
            view: DMat4::IDENTITY,
            projection: DMat4::IDENTITY,
            params: LightingParams {
                material_color: DVec3::ONE,
                kd: 1.0,
                ks: 0.0,
                shininess: 60.0,
                ambient_color: DVec3::ZERO,
                light_direction: DVec3::Z,
                light_color: DVec3::ONE,
                lights: Vec::new(),
            },
        }
    }

    #[test]
    fn a_triangle_whose_normals_lean_out_by_alpha_misses_one_minus_cos_alpha_at_its_centroid() {
        // Corners on a circle, normals leaning out by α: every corner sees n·l = cos α, so
        // the interpolated colour is cos α everywhere, while the interpolated normal at the
        // centroid is (0, 0, cos α), unit (0, 0, 1), lit at 1. The error is cos α (1/|n| − 1),
        // largest where |n| is smallest, at the centroid: 1 − cos α.
        let alpha = 20f64.to_radians();
        let angles = [90f64, 210.0, 330.0].map(f64::to_radians);
        let normals = angles.map(|t| DVec3::new(alpha.sin() * t.cos(), alpha.sin() * t.sin(), alpha.cos()));
        let corners = Corners {
            positions: angles.map(|t| DVec3::new(t.cos(), t.sin(), 0.0)),
            unit_normals: normals,
            interpolants: normals,
        };
        let error = triangle_error(&diffuse_only(3.0), &corners, &grid_points(3));
        assert!((error - (1.0 - alpha.cos())).abs() < 1e-12, "{error}");
        // Wound the other way it is a back face, culled: nothing to judge.
        let back = Corners {
            positions: [2, 1, 0].map(|k| corners.positions[k]),
            unit_normals: [2, 1, 0].map(|k| normals[k]),
            interpolants: [2, 1, 0].map(|k| normals[k]),
        };
        assert_eq!(triangle_error(&diffuse_only(3.0), &back, &grid_points(3)), 0.0);
    }

    #[test]
    fn the_error_of_interpolation_falls_with_the_square_of_the_edge() {
        // Linear interpolation of a smooth field errs by O(h²): halving a sphere's edges
        // (one icosphere level) quarters the worst diffuse error.
        let worst = |level: u32| {
            let mesh = crate::mesh::icosphere(level);
            let refiner = Refiner::new(&mesh);
            let conforming = refiner.conforming();
            (0..mesh.triangle_count())
                .map(|t| {
                    triangle_error(
                        &diffuse_only(3.5),
                        &corners(&conforming, refiner.interpolants(), t),
                        &grid_points(4),
                    )
                })
                .fold(0.0, f64::max)
        };
        let (coarse, fine) = (worst(2), worst(3));
        assert!(coarse > 0.0 && (3.6..4.4).contains(&(coarse / fine)), "{coarse} / {fine}");
    }

    #[test]
    fn splitting_over_a_turning_sphere_brings_every_triangle_under_the_target() {
        let mut base = Scene::default();
        base.material.shininess = 10.0;
        let declared = DeclaredViews {
            base,
            range: ViewRange::parse("rotation_y_deg=0:360").expect("a range"),
            options: Default::default(),
        };
        let mesh = crate::mesh::icosphere(1);
        let options = BoundOptions { views: 12, ..BoundOptions::default() };
        let budget = Budget::default();
        let mut refiner = Refiner::new(&mesh);
        let report =
            split_over_range(&declared, &mesh, &mut refiner, &options, &budget, usize::MAX, &crate::study::Silent);
        assert!(report.converged && report.rounds > 0, "{report:?}");
        assert!((report.target - 0.75 * 8.0 / 255.0).abs() < 1e-15);
        assert!(report.worst <= report.target && report.vertices as usize == refiner.vertex_count());
        // Judged afresh in each sampled view, no triangle of the result passes the target.
        let sample = sample(&declared, options.views);
        let conforming = refiner.conforming();
        let points = grid_points(options.steps);
        for t in 0..conforming.mesh.triangle_count() {
            let error = worst_over(&sample, 0, &corners(&conforming, refiner.interpolants(), t), &points);
            assert!(error <= report.target, "triangle {t}: {error}");
        }
        // A cap stops it before it passes.
        let mut capped = Refiner::new(&mesh);
        let stopped = split_over_range(&declared, &mesh, &mut capped, &options, &budget, 200, &crate::study::Silent);
        assert!(!stopped.converged && capped.vertex_count() <= 200, "{stopped:?}");
    }
}
