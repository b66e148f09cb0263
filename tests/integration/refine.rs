//! Adaptive refinement: the mesh operation's invariants on the CPU, and the loop that
//! renders, attributes error to triangles and splits them, on the GPU.

use crate::common;

use std::collections::HashMap;

use crate::common::{gpu, suzanne, v};
use glam::DVec3;
use shading_study::{
    mesh::parse_obj, mesh::subdivide, mesh::to_obj, mesh::Conforming, mesh::Refiner, refine, study::View, Mesh,
    MeshSource, RefineOptions, RefineTarget, Scene, ShadingModel,
};

/// A deterministic pseudo-random marking of about one leaf in `one_in`.
fn marks(count: usize, seed: u64, one_in: u64) -> Vec<bool> {
    let mut state = seed;
    (0..count)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state.is_multiple_of(one_in)
        })
        .collect()
}

/// Barycentric coordinates of `p` in triangle (p0, p1, p2), in f64.
fn barycentric(p0: DVec3, p1: DVec3, p2: DVec3, p: DVec3) -> [f64; 3] {
    let (d1, d2, dp) = (p1 - p0, p2 - p0, p - p0);
    let (d11, d12, d22, dp1, dp2) = (d1.dot(d1), d1.dot(d2), d2.dot(d2), dp.dot(d1), dp.dot(d2));
    let denominator = d11 * d22 - d12 * d12;
    let b1 = (d22 * dp1 - d12 * dp2) / denominator;
    let b2 = (d11 * dp2 - d12 * dp1) / denominator;
    [1.0 - b1 - b2, b1, b2]
}

fn edge_counts(mesh: &Mesh) -> HashMap<(u32, u32), u32> {
    let mut count = HashMap::new();
    for t in mesh.indices.chunks_exact(3) {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *count.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    count
}

/// Every invariant a conforming refinement of `original` must hold.
fn assert_conforming(original: &Mesh, refined: &Conforming, round: usize) {
    let mesh = &refined.mesh;
    mesh.validate("refined").unwrap();
    // The original vertices are where they were.
    assert_eq!(&mesh.positions[..original.positions.len()], &original.positions[..], "round {round}");
    // No T-junction: no vertex of the mesh lies at the midpoint of one of its edges. (New
    // vertices are edge midpoints, so a T-junction would put one exactly there.)
    let vertex_at: HashMap<[u32; 3], u32> =
        mesh.positions.iter().enumerate().map(|(i, p)| (p.map(f32::to_bits), i as u32)).collect();
    let counts = edge_counts(mesh);
    for &(a, b) in counts.keys() {
        let (pa, pb) = (glam::Vec3::from(mesh.positions[a as usize]), glam::Vec3::from(mesh.positions[b as usize]));
        let middle = (0.5 * pa + 0.5 * pb).to_array().map(f32::to_bits);
        assert!(!vertex_at.contains_key(&middle), "round {round}: T-junction on edge ({a}, {b})");
    }
    let original_counts = edge_counts(original);
    // Each original triangle's pieces tile it: inside it, wound the same way, and with its
    // area in all. Overlapping pieces (double cover) would add up to more, gaps (cracks)
    // to less.
    let mut areas = vec![0f64; original.triangle_count()];
    for (k, t) in mesh.indices.chunks_exact(3).enumerate() {
        let [a, b, c] = [0, 1, 2].map(|i| v(mesh.positions[t[i] as usize]));
        assert!((b - a).cross(c - a).length() > 0.0, "round {round}: triangle {k} is degenerate");
        let o = refined.origin[k] as usize;
        let [q0, q1, q2] = [0, 1, 2].map(|i| v(original.positions[original.indices[3 * o + i] as usize]));
        let (piece, whole) = ((b - a).cross(c - a), (q1 - q0).cross(q2 - q0));
        assert!(piece.dot(whole) > 0.0, "round {round}: triangle {k} is wound against its original");
        areas[o] += piece.length() / 2.0;
        let corner = |i: usize| original.indices[3 * o + i];
        let [p0, p1, p2] = [0, 1, 2].map(|i| v(original.positions[corner(i) as usize]));
        let [n0, n1, n2] = [0, 1, 2].map(|i| v(original.normals[corner(i) as usize]));
        let normal = (p1 - p0).cross(p2 - p0);
        let coordinates: Vec<[f64; 3]> =
            t.iter().map(|&i| barycentric(p0, p1, p2, v(mesh.positions[i as usize]))).collect();
        for (&i, bary) in t.iter().zip(&coordinates) {
            let p = v(mesh.positions[i as usize]);
            // On the original flat triangle, with the original triangle's interpolated
            // normal: what Phong evaluates on the original mesh there.
            assert!((p - p0).dot(normal).abs() <= 1e-5 * normal.length(), "round {round}: off the original plane");
            assert!(bary.iter().all(|&b| b > -1e-5), "round {round}: a vertex outside its original triangle");
            let expected = (bary[0] * n0 + bary[1] * n1 + bary[2] * n2).normalize();
            let got = v(mesh.normals[i as usize]);
            assert!((got - expected).length() < 1e-5, "round {round}: normal {got} vs the interpolant {expected}");
        }
        // Every edge is shared by the same triangles on both sides: an edge on an original
        // edge by as many as that edge had (Suzanne has open and three-way edges), any
        // other by two.
        for (x, y) in [(0, 1), (1, 2), (2, 0)] {
            let on_original = (0..3).find(|&m| coordinates[x][m].abs() < 1e-6 && coordinates[y][m].abs() < 1e-6);
            let expected = match on_original {
                Some(m) => {
                    let (i, j) = (corner((m + 1) % 3), corner((m + 2) % 3));
                    original_counts[&(i.min(j), i.max(j))]
                }
                None => 2,
            };
            let (i, j) = (t[x], t[y]);
            assert_eq!(counts[&(i.min(j), i.max(j))], expected, "round {round}: edge ({i}, {j}) of triangle {k}");
        }
    }
    for (o, t) in original.indices.chunks_exact(3).enumerate() {
        let [a, b, c] = [0, 1, 2].map(|i| v(original.positions[t[i] as usize]));
        let whole = (b - a).cross(c - a).length() / 2.0;
        // f32 midpoints round by an ulp: a relative 1e-5 of slack.
        assert!(
            (areas[o] - whole).abs() <= 1e-5 * whole,
            "round {round}: original triangle {o}: {} vs {whole}",
            areas[o]
        );
    }
}

#[test]
fn random_refinements_stay_conforming_and_keep_the_normal_field() {
    let original = suzanne();
    let mut refiner = Refiner::new(&original);
    for round in 0..4 {
        let marked = marks(refiner.leaf_count(), 0x9e37_79b9 + round as u64, 7);
        assert!(marked.iter().any(|&m| m));
        refiner.split(&marked);
        let conforming = refiner.conforming();
        assert_conforming(&original, &conforming, round);
    }
    assert!(refiner.vertex_count() > 2 * original.vertex_count());
}

#[test]
fn refining_is_deterministic() {
    let run = || {
        let mut refiner = Refiner::new(&suzanne());
        for round in 0..3 {
            refiner.split(&marks(refiner.leaf_count(), 42 + round, 5));
        }
        to_obj(&refiner.conforming().mesh, "test")
    };
    assert_eq!(run(), run());
}

#[test]
fn refining_every_triangle_once_is_one_level_of_subdivision() {
    let original = suzanne();
    for levels in 1..=2 {
        let mut refiner = Refiner::new(&original);
        for _ in 0..levels {
            refiner.split(&vec![true; refiner.leaf_count()]);
        }
        assert_eq!(refiner.conforming().mesh, subdivide(&original, levels), "{levels} levels");
    }
}

#[test]
fn a_split_triangle_closes_its_neighbours_and_a_twice_split_edge_splits_its_neighbour() {
    // Two triangles sharing the edge 1–2 (a square).
    let square = Mesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
        normals: vec![[0.0, 0.0, 1.0]; 4],
        indices: vec![0, 1, 2, 2, 1, 3],
        ..Default::default()
    };
    let mut refiner = Refiner::new(&square);
    refiner.split(&[true, false]);
    let once = refiner.conforming();
    // Four red children and the neighbour halved at the shared edge's midpoint.
    assert_eq!((refiner.leaf_count(), once.mesh.triangle_count()), (5, 6));
    assert_eq!(once.leaf[4..], [4, 4]);
    assert_conforming(&square, &once, 0);
    // Splitting the child on the shared edge again would split that edge twice: the
    // neighbour must split too.
    let on_edge = (0..4).find(|&k| {
        let t = &once.mesh.indices[3 * k..3 * k + 3];
        t.contains(&1) && t.iter().any(|&i| once.mesh.positions[i as usize] == [0.5, 0.5, 0.0])
    });
    let mut marked = vec![false; refiner.leaf_count()];
    marked[once.leaf[on_edge.unwrap()] as usize] = true;
    refiner.split(&marked);
    let twice = refiner.conforming();
    assert_conforming(&square, &twice, 1);
    assert!(twice.mesh.triangle_count() > 9, "the neighbour was split: {}", twice.mesh.triangle_count());
}

#[test]
fn the_refined_obj_reads_back_as_the_same_mesh() {
    let mut refiner = Refiner::new(&suzanne());
    refiner.split(&marks(refiner.leaf_count(), 7, 3));
    let mesh = refiner.conforming().mesh;
    let back = parse_obj(&to_obj(&mesh, "a comment\nof two lines"), "refined.obj").unwrap();
    // The reader renumbers vertices by first use; the triangles are the same.
    let triangles = |m: &Mesh| -> Vec<[[u32; 3]; 3]> {
        m.indices.chunks_exact(3).map(|t| [0, 1, 2].map(|i| m.positions[t[i] as usize].map(f32::to_bits))).collect()
    };
    assert_eq!(triangles(&back), triangles(&mesh));
    for t in 0..mesh.triangle_count() {
        for i in 0..3 {
            let (a, b) =
                (back.normals[back.indices[3 * t + i] as usize], mesh.normals[mesh.indices[3 * t + i] as usize]);
            assert!((v(a) - v(b)).length() < 1e-6, "normals read back normalized");
        }
    }
}

fn coverage(renderer: &shading_study::Renderer, scene: &Scene, mesh: &Mesh) -> Vec<bool> {
    let prepared = renderer.prepare(scene, mesh).unwrap();
    common::coverage(&renderer.render(&prepared, ShadingModel::Phong).unwrap())
}

/// Whether pixel i of a `width`-wide coverage map has a 4-neighbour of the other kind: it
/// is on the silhouette.
fn on_silhouette(covered: &[bool], width: usize, i: usize) -> bool {
    let (x, y, height) = (i % width, i / width, covered.len() / width);
    let mut neighbours = Vec::new();
    if x > 0 {
        neighbours.push(i - 1);
    }
    if x + 1 < width {
        neighbours.push(i + 1);
    }
    if y > 0 {
        neighbours.push(i - width);
    }
    if y + 1 < height {
        neighbours.push(i + width);
    }
    neighbours.iter().any(|&j| covered[j] != covered[i])
}

/// Refines `mesh` at random three times and returns, per round, the pixels whose coverage
/// differs from the original's and whether each is on the original's silhouette.
fn coverage_changes(scene: &Scene, mesh: &Mesh, seed: u64) -> Vec<Vec<bool>> {
    let (_, renderer) = gpu();
    let before = coverage(renderer, scene, mesh);
    let width = scene.image.width as usize;
    let mut refiner = Refiner::new(mesh);
    (0..3)
        .map(|round| {
            refiner.split(&marks(refiner.leaf_count(), seed + round, 3));
            let after = coverage(renderer, scene, &refiner.conforming().mesh);
            (0..before.len()).filter(|&i| before[i] != after[i]).map(|i| on_silhouette(&before, width, i)).collect()
        })
        .collect()
}

#[test]
fn coverage_of_a_refined_mesh_equals_the_originals() {
    // A camera-facing plane: every new vertex on the border projects exactly onto its
    // edge, so coverage is equal pixel for pixel.
    let mut plane = Scene::default();
    plane.object.mesh = MeshSource::Plane { quads: 2 };
    let square = shading_study::load_mesh(&plane).unwrap();
    for (round, changed) in coverage_changes(&plane, &square, 77).iter().enumerate() {
        assert!(changed.is_empty(), "plane, round {round}: {} pixels differ", changed.len());
    }
    // In general the pieces tile their triangles (the CPU tests above), so there are no
    // cracks and no double cover; but the rasterizer snaps each projected vertex to 1/256
    // pixel, so a new vertex on a silhouette edge may bend that edge by up to a snap step
    // and flip a pixel whose centre lies that close to it. Only such pixels may differ: on
    // the silhouette, a handful (uniform subdivision of Suzanne shows the same 4–6).
    plane.object.transform.rotation_deg = [0.0, 0.0, 15.0];
    let suzanne_scene = Scene::default();
    for (name, scene, mesh) in [("rotated plane", &plane, square), ("Suzanne", &suzanne_scene, suzanne())] {
        let covered = coverage(&gpu().1, scene, &mesh).iter().filter(|&&c| c).count();
        for (round, changed) in coverage_changes(scene, &mesh, 1000).iter().enumerate() {
            assert!(changed.iter().all(|&edge| edge), "{name}, round {round}: a pixel inside the silhouette differs");
            assert!(
                changed.len() * 10_000 < covered,
                "{name}, round {round}: {} of {covered} pixels differ",
                changed.len()
            );
        }
    }
}

fn refined(scene: &Scene, options: &RefineOptions) -> shading_study::study::Refinement {
    let (ctx, renderer) = gpu();
    let target = RefineTarget {
        name: "test".into(),
        source: "a test scene".into(),
        views: vec![View { name: "scene".into(), scene: scene.clone() }],
        mesh: shading_study::load_mesh(scene).unwrap(),
        range: None,
    };
    refine(ctx, renderer, &target, options, &shading_study::study::Silent).unwrap()
}

#[test]
fn on_one_big_quad_refinement_meets_the_budget_inside_the_highlight_only() {
    // The camera faces the plane and the light comes from the camera, so the highlight is
    // where r·v = cos α is near 1, α the view ray's angle to the normal: the specular factor
    // cos^m α ≥ τ = 0.1 for tan α ≤ tan(acos(0.1^(1/m))) — at m = 1000 a disk of radius
    // 3.5 · tan(3.89°) = 0.238 around the plane's centre, in a 2 × 2 plane.
    let mut scene = Scene::default();
    scene.object.mesh = MeshSource::Plane { quads: 1 };
    scene.directional_light.direction = [0.0, 0.0, 1.0];
    scene.material.shininess = 1000.0;
    scene.image.width = 256;
    scene.image.height = 256;
    let radius = 3.5 * (0.1f64.powf(1.0 / 1000.0).acos()).tan();
    assert!((radius - 0.238).abs() < 1e-3);
    let r = refined(&scene, &RefineOptions::default());
    assert!(r.report.meets_budget, "{}", r.report.statement);
    assert_eq!(r.report.verdict, shading_study::report::RefineVerdict::MeetsBudget);
    let new: Vec<f64> = r.mesh.positions[4..].iter().map(|p| f64::from(p[0]).hypot(f64::from(p[1]))).collect();
    assert!(new.len() > 20, "it refined: {} new vertices", new.len());
    // The first splits of two triangles this large reach the border (their midpoints);
    // after that every split is about the highlight. Spread evenly over the plane, 18 % of
    // new vertices would lie within twice its radius (π · 0.476² / 4); here most do.
    let near = new.iter().filter(|&&d| d <= 2.0 * radius).count();
    assert!(near * 5 >= new.len() * 4, "{near} of {} new vertices near the highlight", new.len());
    // Uniform subdivision needs far more for the same budget.
    let uniform = r.report.uniform.iter().find(|u| u.meets_budget).or(r.report.uniform.last()).unwrap();
    assert!(
        r.report.refined.vertices * 4 <= uniform.mesh.vertices,
        "{} vs {}",
        r.report.refined.vertices,
        uniform.mesh.vertices
    );
}

#[test]
fn a_refinement_is_deterministic_and_stops_at_the_vertex_cap() {
    let mut scene = Scene::default();
    scene.image.width = 128;
    scene.image.height = 128;
    let options = RefineOptions { max_uniform_level: 1, ..Default::default() };
    let (a, b) = (refined(&scene, &options), refined(&scene, &options));
    assert_eq!(to_obj(&a.mesh, ""), to_obj(&b.mesh, ""));
    assert_eq!(shading_study::to_json(&a.report), shading_study::to_json(&b.report));
    assert!(a.report.iterations.len() >= 3);
    // Each round's mesh is larger than the last, and the report's sizes are the meshes'.
    let sizes: Vec<u32> = a.report.iterations.iter().map(|i| i.mesh.vertices).collect();
    assert!(sizes.windows(2).all(|w| w[0] < w[1]), "{sizes:?}");
    assert_eq!(a.report.refined.vertices as usize, a.mesh.vertex_count());

    let capped = refined(&scene, &RefineOptions { max_vertices: 1000, ..options });
    assert_eq!(capped.report.verdict, shading_study::report::RefineVerdict::VertexCap);
    assert!(!capped.report.meets_budget && capped.mesh.vertex_count() <= 1000);
}
