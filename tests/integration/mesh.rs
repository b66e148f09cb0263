//! Meshes: the shipped asset, procedural shapes, computed normals, subdivision and bad OBJ
//! input (CPU only).

use std::collections::HashSet;

use crate::common::{suzanne, v};
use glam::{DVec3, Vec3};
use shading_study::{
    mesh::angle_weighted_normals, mesh::icosphere, mesh::parse_obj, mesh::plane, mesh::subdivide, mesh::uv_sphere, Mesh,
};

/// Every triangle's winding agrees with its vertex normals (counter-clockwise seen from
/// the side they face).
fn wound_against_normals(mesh: &Mesh) -> usize {
    mesh.indices
        .chunks_exact(3)
        .filter(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| v(mesh.positions[t[k] as usize]));
            let normals: DVec3 = t.iter().map(|&i| v(mesh.normals[i as usize])).sum();
            (b - a).cross(c - a).dot(normals) <= 0.0
        })
        .count()
}

fn assert_wound_like_normals(mesh: &Mesh, name: &str) {
    assert_eq!(wound_against_normals(mesh), 0, "{name} has triangles wound against their normals");
}

fn unique_edges(mesh: &Mesh) -> usize {
    let mut edges = HashSet::new();
    for t in mesh.indices.chunks_exact(3) {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            edges.insert((a.min(b), a.max(b)));
        }
    }
    edges.len()
}

#[test]
fn suzanne_has_the_documented_counts() {
    let mesh = suzanne();
    assert_eq!(mesh.vertex_count(), 507);
    assert_eq!(mesh.triangle_count(), 967);
    assert_eq!(mesh.degenerate_triangle_count(), 0);
    // Suzanne has two folds where smooth normals face away from their triangle.
    assert!(wound_against_normals(&mesh) <= 2);
    // Face toward +z: the nose is the frontmost point.
    let front = mesh.positions.iter().map(|p| p[2]).fold(f32::MIN, f32::max);
    let back = mesh.positions.iter().map(|p| p[2]).fold(f32::MAX, f32::min);
    assert!(front > 0.8 && back < -0.8, "z range {back}..{front}");
}

#[test]
fn shipped_asset_is_the_shared_one() {
    let ours = include_str!("../../assets/suzanne.obj");
    let vertex_lines = ours.lines().filter(|l| l.starts_with("v ")).count();
    let face_lines = ours.lines().filter(|l| l.starts_with("f ")).count();
    assert_eq!((vertex_lines, face_lines), (507, 967));
}

#[test]
fn computed_uv_sphere_normals_are_within_1e_3_of_the_exact_ones() {
    let sphere = uv_sphere(128, 64);
    let computed = angle_weighted_normals(&sphere.positions, &sphere.indices);
    let mut worst: f64 = 0.0;
    for (p, n) in sphere.positions.iter().zip(&computed) {
        // The exact normal of the unit sphere is the position itself.
        worst = worst.max((v(*n) - v(*p).normalize()).length());
    }
    assert!(worst < 1e-3, "max deviation {worst}");
}

#[test]
fn shapes_have_closed_form_counts_and_outward_winding() {
    let (segments, rings) = (16, 8);
    let sphere = uv_sphere(segments, rings);
    assert_eq!(sphere.vertex_count() as u32, segments * (rings - 1) + 2);
    assert_eq!(sphere.triangle_count() as u32, 2 * segments * (rings - 1));
    assert_wound_like_normals(&sphere, "uv_sphere");
    for level in 0..4 {
        let ico = icosphere(level);
        assert_eq!(ico.triangle_count(), 20 * 4usize.pow(level));
        // Euler: V − E + F = 2 with E = 3F/2.
        assert_eq!(ico.vertex_count(), 2 + ico.triangle_count() / 2);
        assert_wound_like_normals(&ico, "icosphere");
        for p in &ico.positions {
            assert!((Vec3::from(*p).length() - 1.0).abs() < 1e-6);
        }
    }
    let grid = plane(3);
    assert_eq!((grid.vertex_count(), grid.triangle_count()), (16, 18));
    assert_wound_like_normals(&grid, "plane");
    assert!(grid.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]));
}

#[test]
fn subdivision_quadruples_triangles_and_keeps_normals_unit() {
    let base = suzanne();
    let mut previous = base.clone();
    for level in 1..=3u32 {
        let mesh = subdivide(&base, level);
        assert_eq!(mesh.triangle_count(), 967 * 4usize.pow(level));
        // One new vertex per edge of the previous level.
        assert_eq!(mesh.vertex_count(), previous.vertex_count() + unique_edges(&previous));
        for n in &mesh.normals {
            assert!((Vec3::from(*n).length() - 1.0).abs() < 1e-6, "normal {n:?}");
        }
        // Each child keeps its parent's orientation and a quarter of its vector area.
        for (k, parent) in previous.indices.chunks_exact(3).enumerate() {
            let area = |m: &Mesh, t: &[u32]| {
                let [a, b, c] = [0, 1, 2].map(|i| v(m.positions[t[i] as usize]));
                (b - a).cross(c - a)
            };
            let expected = area(&previous, parent) / 4.0;
            for child in mesh.indices[12 * k..12 * k + 12].chunks_exact(3) {
                let error = (area(&mesh, child) - expected).length() / expected.length();
                // f32 rounding of midpoints on tiny triangles; a flipped or misplaced child errs by ≥ 1.
                assert!(error < 1e-3, "level {level} triangle {k}: relative vector-area error {error}");
            }
        }
        previous = mesh;
    }
}

#[test]
fn subdivision_keeps_the_surface_and_averages_edge_normals() {
    let mesh = Mesh {
        positions: vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]],
        normals: vec![[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        indices: vec![0, 1, 2],
        ..Default::default()
    };
    let out = subdivide(&mesh, 1);
    assert_eq!(out.triangle_count(), 4);
    // The midpoint of edge 0–1 is (1, 0, 0) with normal normalize((0,0,1) + (1,0,0)).
    let i = out.positions.iter().position(|p| *p == [1.0, 0.0, 0.0]).expect("midpoint of edge 0-1");
    let h = std::f32::consts::FRAC_1_SQRT_2;
    assert!((Vec3::from(out.normals[i]) - Vec3::new(h, 0.0, h)).length() < 1e-6);
    // Every new vertex stays in the original triangle's plane z = 0.
    assert!(out.positions.iter().all(|p| p[2] == 0.0));
}

#[test]
fn subdivided_vertices_take_the_original_triangles_interpolated_normal() {
    // Three very different unit normals, so that renormalizing at every level (the old
    // rule) and interpolating once differ by far more than the tolerance.
    let normals = [DVec3::new(0.0, 0.0, 1.0), DVec3::new(1.0, 0.0, 0.0), DVec3::new(0.0, 0.6, 0.8)];
    let corners = [DVec3::new(0.0, 0.0, 0.0), DVec3::new(4.0, 0.0, 0.0), DVec3::new(0.0, 4.0, 0.0)];
    let mesh = Mesh {
        positions: corners.map(|c| c.as_vec3().to_array()).to_vec(),
        normals: normals.map(|n| n.as_vec3().to_array()).to_vec(),
        indices: vec![0, 1, 2],
        ..Default::default()
    };
    for levels in 1..=4u32 {
        let out = subdivide(&mesh, levels);
        for (p, n) in out.positions.iter().zip(&out.normals) {
            // Barycentric coordinates of the vertex in the original triangle, from its
            // position (x = 4·b1, y = 4·b2).
            let (b1, b2) = (f64::from(p[0]) / 4.0, f64::from(p[1]) / 4.0);
            let expected = ((1.0 - b1 - b2) * normals[0] + b1 * normals[1] + b2 * normals[2]).normalize();
            assert!((v(*n) - expected).length() < 1e-6, "level {levels} at {p:?}: {n:?} vs {expected}");
        }
    }
    // The vertex at barycentric (1/4, 1/4, 1/2) appears at level 2, as the midpoint of two
    // level-1 midpoints.
    let out = subdivide(&mesh, 2);
    let i = out.positions.iter().position(|p| *p == [1.0, 2.0, 0.0]).expect("the vertex at (1/4, 1/4, 1/2)");
    let expected = (0.25 * normals[0] + 0.25 * normals[1] + 0.5 * normals[2]).normalize();
    assert!((v(out.normals[i]) - expected).length() < 1e-6, "{:?} vs {expected}", out.normals[i]);
    let renormalized_twice =
        ((normals[0] + normals[2]).normalize() + (normals[1] + normals[2]).normalize()).normalize();
    assert!((renormalized_twice - expected).length() > 1e-3, "the test tells the two rules apart");
}

#[test]
fn obj_without_normals_gets_angle_weighted_ones() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";
    let mesh = parse_obj(text, "square.obj").unwrap();
    assert_eq!(mesh.triangle_count(), 2);
    assert!(mesh.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]));

    // Half a unit square in z = 0 and a thin sliver folded up along x = 1. At (1, 0, 0)
    // both triangles have a right-angle corner, so by hand the normal is the even blend of
    // (0, 0, 1) and the sliver's (−1, 0, 0): (−1, 0, 1)/√2. Area weighting would give
    // nearly (0, 0, 1), letting the sliver's size decide.
    let folded = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 1 0 0.1\nf 1 2 3\nf 2 4 3\n";
    let mesh = parse_obj(folded, "folded.obj").unwrap();
    let corner = (0..mesh.vertex_count()).find(|&i| mesh.positions[i] == [1.0, 0.0, 0.0]).unwrap();
    let expected = DVec3::new(-1.0, 0.0, 1.0) / 2f64.sqrt();
    assert!((v(mesh.normals[corner]) - expected).length() < 1e-6, "{:?}", mesh.normals[corner]);
}

#[test]
fn obj_polygons_are_triangulated_and_normals_normalized() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 2\nf 1//1 2//1 3//1 4//1\n";
    let mesh = parse_obj(text, "quad.obj").unwrap();
    assert_eq!(mesh.triangle_count(), 2);
    assert!(mesh.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]));
}

#[test]
fn bad_obj_input_names_the_file_and_line() {
    let cases = [
        ("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "bad.obj: line 2: "),
        ("v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n", "bad.obj: line 3: "),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", "bad.obj: line 4: vertex index 7"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", "bad.obj: line 4: vertex index -4"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n", "bad.obj: line 4: normal"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n", "bad.obj: line 5: normal index 2"),
        ("v 0 0\n", "bad.obj: line 1: "),
        ("v 0 zero 0\n", "bad.obj: line 1: "),
        ("f 1 2\n", "bad.obj: line 1: "),
        ("", "bad.obj: has no triangles"),
        ("# only a comment\nv 0 0 0\n", "bad.obj: has no triangles"),
    ];
    for (text, expected) in cases {
        let message = parse_obj(text, "bad.obj").expect_err(text).to_string();
        assert!(message.starts_with(expected), "{text:?} gave: {message}");
        assert!(!message.contains('\n'), "multi-line: {message}");
    }
}

#[test]
fn degenerate_triangles_are_counted_not_fatal() {
    // One real triangle, one with a repeated index, one with collinear corners.
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\nf 1 2 4\n";
    let mesh = parse_obj(text, "degenerate.obj").unwrap();
    assert_eq!(mesh.triangle_count(), 3);
    assert_eq!(mesh.degenerate_triangle_count(), 2);
}

#[test]
fn subdividing_huge_coordinates_stays_finite() {
    // Found by reasoning about the OBJ fuzz target: (a + b) / 2 overflows near f32::MAX.
    let text = "v 3e38 3e38 0\nv 3e38 -3e38 0\nv -3e38 3e38 0\nf 1 2 3\n";
    let mesh = parse_obj(text, "huge.obj").unwrap();
    subdivide(&mesh, 2).validate("huge.obj").unwrap();
    assert!(subdivide(&mesh, 1).positions.contains(&[3e38, 0.0, 0.0]));
}

#[test]
fn a_fold_keeps_one_sides_normal_whatever_the_normals_lengths() {
    // Nearly opposite normals of length 10⁶: their mean is 5·10⁻⁸ long, 5·10⁻¹⁴ of theirs,
    // under the fold's relative cut-off (10⁻¹² in length), so the midpoint keeps the first
    // vertex's normal, +x — not the mean's direction, +y. The cut-off is relative: the same
    // holds for unit normals scaled by any factor.
    let mesh = Mesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        normals: vec![[1e6, 0.0, 0.0], [-1e6, 1e-7, 0.0], [0.0, 0.0, 1.0]],
        indices: vec![0, 1, 2],
        ..Default::default()
    };
    let split = subdivide(&mesh, 1);
    let midpoint = split.positions.iter().position(|p| *p == [0.5, 0.0, 0.0]).expect("the midpoint of edge 0–1");
    assert_eq!(split.normals[midpoint], [1.0, 0.0, 0.0]);
}
