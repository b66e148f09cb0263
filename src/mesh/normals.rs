//! Smooth vertex normals for meshes that come without them.

use glam::DVec3;

/// Angle-weighted smooth normals (Thürmer and Wüthrich): each vertex gets the normalized
/// sum of its triangles' unit normals, each weighted by the triangle's corner angle at that
/// vertex. Unlike area weighting, the result does not depend on how the surface around the
/// vertex is split into triangles, and on a UV sphere it converges to the exact normal at
/// second order (area weighting errs at first order next to the poles). Accumulated in f64.
/// Degenerate triangles contribute nothing; a vertex with no usable triangle gets +z, so
/// every normal is unit length.
pub fn angle_weighted_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut sums = vec![DVec3::ZERO; positions.len()];
    let at = |i: u32| DVec3::from(positions[i as usize].map(f64::from));
    for t in indices.chunks_exact(3) {
        let corners = [at(t[0]), at(t[1]), at(t[2])];
        let Some(face) = (corners[1] - corners[0]).cross(corners[2] - corners[0]).try_normalize() else {
            continue;
        };
        for k in 0..3 {
            let (a, b, c) = (corners[k], corners[(k + 1) % 3], corners[(k + 2) % 3]);
            sums[t[k] as usize] += face * (b - a).angle_between(c - a);
        }
    }
    sums.into_iter().map(|sum| sum.try_normalize().unwrap_or(DVec3::Z).as_vec3().to_array()).collect()
}
