//! Triangle meshes as plain data: positions, unit vertex normals and a single index list.
//! Built from OBJ text, procedural shapes, subdivision or refinement; no GPU types here.

mod normals;
mod obj;
mod refine;
mod shapes;
mod split;
mod subdivide;

pub use normals::angle_weighted_normals;
pub use obj::{parse_obj, to_obj};
pub use refine::{split_to_edge_angle, Conforming, Refiner};
pub use shapes::{icosphere, plane, uv_sphere};
pub use subdivide::{subdivide, subdivided_origins};

/// An indexed triangle mesh with one unit normal per vertex. Triangles are counter-clockwise
/// seen from the side their normals face.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions, object space.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals, object space, one per position.
    pub normals: Vec<[f32; 3]>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
    /// The mesh's objects: how many triangles each has, in index order (object k's
    /// triangles follow object k − 1's). Empty for a mesh of one object.
    pub parts: Vec<u32>,
}

/// A mesh that cannot be used. Displays as `source: where: problem`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}: {location}{message}")]
pub struct MeshError {
    /// The file or shape the mesh came from.
    pub source_name: String,
    /// `line N: `, `vertex N: ` or empty.
    pub location: String,
    /// What is wrong and what would fix it.
    pub message: String,
}

impl MeshError {
    pub(crate) fn new(source: &str, location: String, message: impl Into<String>) -> Self {
        MeshError { source_name: source.to_owned(), location, message: message.into() }
    }
}

impl Mesh {
    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Triangles with a repeated index or zero area. They rasterize to nothing, so they are
    /// counted and reported rather than rejected.
    pub fn degenerate_triangle_count(&self) -> usize {
        self.indices
            .chunks_exact(3)
            .filter(|t| {
                let [a, b, c] = [t[0], t[1], t[2]].map(|i| glam::Vec3::from(self.positions[i as usize]));
                t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || (b - a).cross(c - a).length_squared() == 0.0
            })
            .count()
    }

    /// The same triangles with three vertices of their own each (vertex 3k + i is corner i
    /// of triangle k), so a vertex index tells its triangle.
    pub fn deindexed(&self) -> Mesh {
        let corner = |i: &u32| (self.positions[*i as usize], self.normals[*i as usize]);
        let (positions, normals) = self.indices.iter().map(corner).unzip();
        Mesh { positions, normals, indices: (0..self.indices.len() as u32).collect(), parts: self.parts.clone() }
    }

    /// Each object's triangles as a range of triangle indices: one range over all of them
    /// for a mesh of one object.
    pub fn part_ranges(&self) -> Vec<std::ops::Range<u32>> {
        if self.parts.is_empty() {
            return std::iter::once(0..self.triangle_count() as u32).collect();
        }
        let mut start = 0;
        self.parts
            .iter()
            .map(|&n| {
                start += n;
                start - n..start
            })
            .collect()
    }

    /// The object each triangle belongs to.
    pub fn triangle_parts(&self) -> Vec<u32> {
        self.part_ranges().iter().enumerate().flat_map(|(k, r)| std::iter::repeat_n(k as u32, r.len())).collect()
    }

    /// Vertices the triangles of each object use.
    pub fn part_vertex_counts(&self) -> Vec<usize> {
        self.part_ranges()
            .iter()
            .map(|r| {
                let mut used: Vec<u32> = self.indices[3 * r.start as usize..3 * r.end as usize].to_vec();
                used.sort_unstable();
                used.dedup();
                used.len()
            })
            .collect()
    }

    /// The meshes concatenated as the objects of one mesh, each keeping its own vertices.
    pub fn concatenate(meshes: &[Mesh]) -> Mesh {
        let mut out = Mesh::default();
        for mesh in meshes {
            let base = out.positions.len() as u32;
            out.positions.extend_from_slice(&mesh.positions);
            out.normals.extend_from_slice(&mesh.normals);
            out.indices.extend(mesh.indices.iter().map(|i| i + base));
            out.parts.push(mesh.triangle_count() as u32);
        }
        out
    }

    /// Object `k` alone, with only the vertices it uses.
    pub fn part(&self, k: usize) -> Mesh {
        let range = self.part_ranges()[k].clone();
        let mut remap = std::collections::HashMap::new();
        let mut part = Mesh::default();
        for &i in &self.indices[3 * range.start as usize..3 * range.end as usize] {
            let next = part.positions.len() as u32;
            let j = *remap.entry(i).or_insert_with(|| {
                part.positions.push(self.positions[i as usize]);
                part.normals.push(self.normals[i as usize]);
                next
            });
            part.indices.push(j);
        }
        part
    }

    /// Mean angle between the unit normals at the two ends of each triangle edge, in
    /// degrees (an edge shared by two triangles counts twice): how far apart per-vertex
    /// lighting samples the normal field. 0 for a mesh without triangles.
    pub fn mean_edge_angle_deg(&self) -> f64 {
        let normal = |i: u32| glam::Vec3::from(self.normals[i as usize]).as_dvec3().normalize_or_zero();
        let (mut sum, mut count) = (0f64, 0u64);
        for t in self.indices.chunks_exact(3) {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                sum += normal(a).angle_between(normal(b));
                count += 1;
            }
        }
        if count == 0 {
            0.0
        } else {
            (sum / count as f64).to_degrees()
        }
    }

    /// Checks the invariants the renderer relies on; `source` names the mesh in errors.
    pub fn validate(&self, source: &str) -> Result<(), MeshError> {
        if self.indices.is_empty() {
            return Err(MeshError::new(source, String::new(), "has no triangles; give a mesh with at least one face"));
        }
        if !self.indices.len().is_multiple_of(3) {
            return Err(MeshError::new(source, String::new(), "index count is not a multiple of 3"));
        }
        if self.normals.len() != self.positions.len() {
            return Err(MeshError::new(
                source,
                String::new(),
                format!("has {} normals for {} positions", self.normals.len(), self.positions.len()),
            ));
        }
        for (i, (p, n)) in self.positions.iter().zip(&self.normals).enumerate() {
            if !p.iter().chain(n).all(|v| v.is_finite()) {
                return Err(MeshError::new(
                    source,
                    format!("vertex {i}: "),
                    format!("position {p:?} or normal {n:?} is not finite"),
                ));
            }
            if glam::Vec3::from(*n).length() == 0.0 {
                return Err(MeshError::new(source, format!("vertex {i}: "), "normal is zero-length"));
            }
        }
        if let Some((k, &i)) = self.indices.iter().enumerate().find(|(_, &i)| i as usize >= self.positions.len()) {
            return Err(MeshError::new(
                source,
                format!("triangle {}: ", k / 3),
                format!("index {i} is out of range for {} vertices", self.positions.len()),
            ));
        }
        Ok(())
    }
}
