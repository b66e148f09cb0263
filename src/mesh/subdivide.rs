//! Midpoint subdivision: denser lighting samples on the same surface.

use std::collections::HashMap;

use glam::Vec3;

use super::Mesh;

/// Splits every triangle into four at its edge midpoints, `levels` times. New vertices lie
/// on the original flat triangles and take the normalized average of their edge's two
/// normals, so the surface and its normal field stay the original mesh's while Gouraud
/// samples the lighting more densely. Shared edges share their midpoint; triangle k of the
/// input becomes triangles 4k..4k+3, wound the same way.
pub fn subdivide(mesh: &Mesh, levels: u32) -> Mesh {
    let mut mesh = mesh.clone();
    for _ in 0..levels {
        mesh = subdivide_once(&mesh);
    }
    mesh
}

fn subdivide_once(mesh: &Mesh) -> Mesh {
    let mut out = Mesh {
        positions: mesh.positions.clone(),
        normals: mesh.normals.clone(),
        indices: Vec::with_capacity(mesh.indices.len() * 4),
    };
    let mut midpoints: HashMap<(u32, u32), u32> = HashMap::with_capacity(mesh.indices.len() * 3 / 2);
    let mut midpoint = |a: u32, b: u32, out: &mut Mesh| -> u32 {
        *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let (pa, pb) = (Vec3::from(out.positions[a as usize]), Vec3::from(out.positions[b as usize]));
            let (na, nb) = (Vec3::from(out.normals[a as usize]), Vec3::from(out.normals[b as usize]));
            // Opposite normals (a fold) average to nothing: keep one side's.
            let normal = (na + nb).try_normalize().unwrap_or(na);
            // Halves first: the sum of two huge coordinates would overflow.
            out.positions.push((0.5 * pa + 0.5 * pb).to_array());
            out.normals.push(normal.to_array());
            (out.positions.len() - 1) as u32
        })
    };
    for t in mesh.indices.chunks_exact(3) {
        let (a, b, c) = (t[0], t[1], t[2]);
        let ab = midpoint(a, b, &mut out);
        let bc = midpoint(b, c, &mut out);
        let ca = midpoint(c, a, &mut out);
        out.indices.extend_from_slice(&[a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca]);
    }
    out
}
