//! Smooth vertex normals for meshes that come without them.

use glam::DVec3;

/// Area-weighted smooth normals: each vertex gets the normalized sum of the unnormalized
/// cross products of its triangles (twice their areas), so large faces count more and
/// slivers barely at all. Accumulated in f64. A vertex whose triangles cancel or that no
/// triangle uses gets +z, so the result is always unit length.
pub fn area_weighted_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut sums = vec![DVec3::ZERO; positions.len()];
    let at = |i: u32| DVec3::from(positions[i as usize].map(f64::from));
    for t in indices.chunks_exact(3) {
        let face = (at(t[1]) - at(t[0])).cross(at(t[2]) - at(t[0]));
        for &i in t {
            sums[i as usize] += face;
        }
    }
    sums.into_iter().map(|sum| sum.try_normalize().unwrap_or(DVec3::Z).as_vec3().to_array()).collect()
}
