//! Midpoint subdivision: denser lighting samples on the same surface and normal field.

use std::collections::HashMap;

use super::split::SplitMesh;
use super::Mesh;

/// Splits every triangle into four at its edge midpoints, `levels` times. New vertices lie
/// on the original flat triangles and take the original triangle's interpolated normal at
/// their position (unnormalized averages carried through the levels, normalized once at
/// the end), so Gouraud on the subdivided mesh converges to Phong on the mesh as authored.
/// Shared edges share their midpoint; triangle k of the input becomes triangles
/// 4k..4k+3, wound the same way, so each object keeps its triangles together.
pub fn subdivide(mesh: &Mesh, levels: u32) -> Mesh {
    if levels == 0 {
        return mesh.clone();
    }
    let mut split = SplitMesh::new(mesh);
    for _ in 0..levels {
        subdivide_once(&mut split);
    }
    let mut out = split.to_mesh();
    out.parts = mesh.parts.iter().map(|&n| n << (2 * levels)).collect();
    out
}

fn subdivide_once(mesh: &mut SplitMesh) {
    let triangles = std::mem::take(&mut mesh.indices);
    let mut indices = Vec::with_capacity(triangles.len() * 4);
    let mut midpoints: HashMap<(u32, u32), u32> = HashMap::with_capacity(triangles.len() * 3 / 2);
    let mut midpoint = |a: u32, b: u32, mesh: &mut SplitMesh| -> u32 {
        *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| mesh.midpoint(a, b))
    };
    for t in triangles.chunks_exact(3) {
        let (a, b, c) = (t[0], t[1], t[2]);
        let ab = midpoint(a, b, mesh);
        let bc = midpoint(b, c, mesh);
        let ca = midpoint(c, a, mesh);
        indices.extend_from_slice(&[a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca]);
    }
    mesh.indices = indices;
}

/// Per triangle of `subdivide(mesh, levels)`, the triangle of `mesh` it lies in: triangle k
/// becomes 4^levels consecutive ones.
pub fn subdivided_origins(mesh: &Mesh, levels: u32) -> Vec<u32> {
    let count = mesh.triangle_count() << (2 * levels);
    (0..count as u32).map(|t| t >> (2 * levels)).collect()
}
