//! A mesh being split: new vertices sit on the original flat triangles and carry the
//! original triangle's interpolated normal, unnormalized, so that any number of splits
//! reproduces the normal field Phong shading evaluates on the mesh as authored.

use glam::{DVec3, Vec3};

use super::Mesh;

/// Positions, the unnormalized barycentric interpolant of the original unit normals at
/// each vertex (f64, so deep splits stay exact), and the current triangles.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SplitMesh {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<DVec3>,
    pub indices: Vec<u32>,
}

impl SplitMesh {
    pub fn new(mesh: &Mesh) -> Self {
        SplitMesh {
            positions: mesh.positions.clone(),
            normals: mesh.normals.iter().map(|n| Vec3::from(*n).as_dvec3()).collect(),
            indices: mesh.indices.clone(),
        }
    }

    /// Appends the midpoint of vertices `a` and `b` and returns its index. Its normal is
    /// the mean of theirs, which is the original triangle's interpolant there, since both
    /// are interpolants of the same triangle.
    pub fn midpoint(&mut self, a: u32, b: u32) -> u32 {
        let (pa, pb) = (Vec3::from(self.positions[a as usize]), Vec3::from(self.positions[b as usize]));
        let (na, nb) = (self.normals[a as usize], self.normals[b as usize]);
        let mean = 0.5 * na + 0.5 * nb;
        // Opposite normals (a fold) average to nothing: keep one side's.
        let normal =
            if mean.length_squared() > 1e-24 * na.length_squared().max(nb.length_squared()) { mean } else { na };
        // Halves first: the sum of two huge coordinates would overflow.
        self.positions.push((0.5 * pa + 0.5 * pb).to_array());
        self.normals.push(normal);
        (self.positions.len() - 1) as u32
    }

    /// The mesh with unit normals: each interpolant normalized once.
    pub fn to_mesh(&self) -> Mesh {
        Mesh {
            positions: self.positions.clone(),
            normals: self.normals.iter().map(|n| n.normalize_or_zero().as_vec3().to_array()).collect(),
            indices: self.indices.clone(),
            parts: Vec::new(),
        }
    }
}
