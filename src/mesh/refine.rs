//! Adaptive refinement: split chosen triangles of a mesh and only those, conformingly (red–
//! green: a split triangle becomes four at its edge midpoints, and a neighbour left with one
//! split edge is closed by halving it), so every edge is shared by the same triangles on both
//! sides and the rasterizer leaves no cracks. New vertices sit on the original flat
//! triangles and carry the original triangle's interpolated normal, as in [`super::subdivide`].

use std::collections::{HashMap, HashSet};

use super::split::SplitMesh;
use super::Mesh;

/// A mesh under refinement: the red-split triangles ("leaves", which may have a split
/// neighbour across an edge) and the midpoints made so far.
#[derive(Debug, Clone, PartialEq)]
pub struct Refiner {
    split: SplitMesh,
    /// The object of each original triangle (see [`Mesh::parts`]).
    original_parts: Vec<u32>,
    leaves: Vec<[u32; 3]>,
    /// The original triangle each leaf lies in.
    origins: Vec<u32>,
    midpoints: HashMap<(u32, u32), u32>,
}

/// The conforming mesh of a [`Refiner`] and where each of its triangles comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct Conforming {
    /// The mesh: leaves, and leaves with one split edge halved.
    pub mesh: Mesh,
    /// Per triangle, the leaf it is (or is half of): what [`Refiner::split`] takes.
    pub leaf: Vec<u32>,
    /// Per triangle, the original triangle it lies in.
    pub origin: Vec<u32>,
}

fn edge(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

impl Refiner {
    /// Starts from `mesh`, every triangle a leaf.
    pub fn new(mesh: &Mesh) -> Refiner {
        let mut split = SplitMesh::new(mesh);
        let leaves = std::mem::take(&mut split.indices).chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        let origins = (0..mesh.triangle_count() as u32).collect();
        let original_parts = if mesh.parts.is_empty() { Vec::new() } else { mesh.triangle_parts() };
        Refiner { split, original_parts, leaves, origins, midpoints: HashMap::new() }
    }

    /// Number of leaves.
    pub fn leaf_count(&self) -> usize {
        self.leaves.len()
    }

    /// Number of vertices, original and new.
    pub fn vertex_count(&self) -> usize {
        self.split.positions.len()
    }

    /// Per vertex, the original normal field's unnormalized interpolant there: linear
    /// over every leaf, so interpolating it gives the normal Phong shading evaluates.
    pub(crate) fn interpolants(&self) -> &[glam::DVec3] {
        &self.split.normals
    }

    /// The midpoint vertex of edge (a, b), if that edge has been split.
    pub fn midpoint_of(&self, a: u32, b: u32) -> Option<u32> {
        self.midpoints.get(&edge(a, b)).copied()
    }

    /// The leaves with an edge whose two ends' normals differ by more than `max_deg`.
    pub fn leaves_turning_over(&self, max_deg: f64) -> Vec<bool> {
        let cos_max = max_deg.to_radians().cos();
        let normal = |v: u32| self.split.normals[v as usize].normalize_or_zero();
        let turns = |a: u32, b: u32| normal(a).dot(normal(b)) < cos_max;
        self.leaves.iter().map(|&[a, b, c]| turns(a, b) || turns(b, c) || turns(c, a)).collect()
    }

    /// The conforming mesh: each leaf as it is, or halved at its one split edge (the
    /// closure in [`Refiner::split`] leaves at most one).
    pub fn conforming(&self) -> Conforming {
        let mut indices = Vec::with_capacity(self.leaves.len() * 3);
        let (mut leaf, mut origin) = (Vec::with_capacity(self.leaves.len()), Vec::with_capacity(self.leaves.len()));
        for (k, &[a, b, c]) in self.leaves.iter().enumerate() {
            // Rotated so the split edge, if any, comes first; the winding is kept.
            let rotations = [[a, b, c], [b, c, a], [c, a, b]];
            let split = rotations.iter().find_map(|&[p, q, r]| self.midpoint_of(p, q).map(|m| (p, q, r, m)));
            match split {
                None => indices.extend_from_slice(&[a, b, c]),
                Some((p, q, r, m)) => indices.extend_from_slice(&[p, m, r, m, q, r]),
            }
            let halves = if split.is_some() { 2 } else { 1 };
            leaf.extend(std::iter::repeat_n(k as u32, halves));
            origin.extend(std::iter::repeat_n(self.origins[k], halves));
        }
        let mut mesh = self.split.to_mesh();
        mesh.indices = indices;
        // Leaves keep the order of their origins, so each object's triangles stay together.
        if !self.original_parts.is_empty() {
            let objects = self.original_parts.iter().max().map_or(0, |&m| m as usize + 1);
            mesh.parts = vec![0; objects];
            for &o in &origin {
                mesh.parts[self.original_parts[o as usize] as usize] += 1;
            }
        }
        Conforming { mesh, leaf, origin }
    }

    /// Splits the marked leaves as [`Refiner::split`] does, unless the result would have
    /// more than `max_vertices` vertices: then nothing changes and it returns false.
    pub fn split_within(&mut self, marked: &[bool], max_vertices: usize) -> bool {
        let mut next = self.clone();
        next.split(marked);
        if next.vertex_count() > max_vertices {
            return false;
        }
        *self = next;
        true
    }

    /// Splits the marked leaves (`marked[k]` for leaf k) into four, and as many others as
    /// conformity needs: a leaf that would have two or three split edges, or an edge split
    /// twice, is split too, until none is left. Leaves keep their order; a split leaf's
    /// four children take its place, so splitting every leaf once is exactly one level of
    /// [`super::subdivide`].
    pub fn split(&mut self, marked: &[bool]) {
        let mut red: Vec<bool> = (0..self.leaves.len()).map(|k| marked.get(k).copied().unwrap_or(false)).collect();
        loop {
            // Edges that are split already or will be by a red leaf.
            let mut splitting: HashSet<(u32, u32)> = HashSet::new();
            for (k, &[a, b, c]) in self.leaves.iter().enumerate() {
                if red[k] {
                    splitting.extend([edge(a, b), edge(b, c), edge(c, a)]);
                }
            }
            let is_split = |a: u32, b: u32| self.midpoints.contains_key(&edge(a, b)) || splitting.contains(&edge(a, b));
            let mut changed = false;
            for (k, &[a, b, c]) in self.leaves.iter().enumerate() {
                if red[k] {
                    continue;
                }
                let edges = [(a, b), (b, c), (c, a)];
                let split_edges = edges.iter().filter(|(p, q)| is_split(*p, *q)).count();
                let twice = edges
                    .iter()
                    .any(|&(p, q)| self.midpoint_of(p, q).is_some_and(|m| is_split(p, m) || is_split(m, q)));
                if split_edges >= 2 || twice {
                    red[k] = true;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        let mut leaves = Vec::with_capacity(self.leaves.len() + 3 * red.iter().filter(|&&r| r).count());
        let mut origins = Vec::with_capacity(leaves.capacity());
        for (k, &[a, b, c]) in self.leaves.iter().enumerate() {
            if !red[k] {
                leaves.push([a, b, c]);
                origins.push(self.origins[k]);
                continue;
            }
            let mut midpoint = |p: u32, q: u32| -> u32 {
                match self.midpoints.get(&edge(p, q)) {
                    Some(&m) => m,
                    None => {
                        let m = self.split.midpoint(p, q);
                        self.midpoints.insert(edge(p, q), m);
                        m
                    }
                }
            };
            let (ab, bc, ca) = (midpoint(a, b), midpoint(b, c), midpoint(c, a));
            leaves.extend_from_slice(&[[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
            origins.extend(std::iter::repeat_n(self.origins[k], 4));
        }
        self.leaves = leaves;
        self.origins = origins;
    }
}

/// `mesh` split (as [`Refiner`] splits, conformingly) until no edge's two normals differ by
/// more than `max_deg`, or the next round would pass `max_vertices`: the mesh a rule on
/// edge angles asks for, whatever the view. Returns it (with each triangle's origin) and
/// the rounds taken.
pub fn split_to_edge_angle(mesh: &Mesh, max_deg: f64, max_vertices: usize) -> (Conforming, u32) {
    let mut refiner = Refiner::new(mesh);
    let mut rounds = 0;
    loop {
        let marked = refiner.leaves_turning_over(max_deg);
        if !marked.contains(&true) {
            break;
        }
        if !refiner.split_within(&marked, max_vertices) {
            break;
        }
        rounds += 1;
    }
    (refiner.conforming(), rounds)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitting_to_an_edge_angle_halves_the_angles_of_a_sphere_each_round() {
        // An icosahedron's edges subtend 63.4° at the centre; each split halves them (to a
        // first order), so 63.4° needs 2 rounds to pass under 20° and 4 under 5°.
        let ico = crate::mesh::icosphere(0);
        let angle = |m: &Mesh| {
            m.indices
                .chunks_exact(3)
                .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
                .map(|(a, b)| {
                    let (na, nb) = (glam::Vec3::from(m.normals[a as usize]), glam::Vec3::from(m.normals[b as usize]));
                    f64::from(na.dot(nb).clamp(-1.0, 1.0)).acos().to_degrees()
                })
                .fold(0.0, f64::max)
        };
        assert!((angle(&ico) - 63.43).abs() < 0.01);
        let (coarse, rounds) = split_to_edge_angle(&ico, 20.0, usize::MAX);
        let coarse = coarse.mesh;
        assert_eq!(rounds, 2);
        assert!(angle(&coarse) <= 20.0);
        let (fine, rounds) = split_to_edge_angle(&ico, 5.0, usize::MAX);
        let fine = fine.mesh;
        assert_eq!(rounds, 4);
        assert!(angle(&fine) <= 5.0);
        // Uniform throughout: 4 rounds of every triangle are subdivide 4's 20 · 4⁴ triangles.
        assert_eq!(fine.triangle_count(), 20 * 256);
        // A cap stops it before it passes.
        let (capped, _) = split_to_edge_angle(&ico, 5.0, 200);
        assert!(capped.mesh.vertex_count() <= 200);
    }

    #[test]
    fn a_leaf_turns_over_when_any_one_of_its_edges_does() {
        // Normals at −20°, +20° and 0°: only the edge between the first two turns by more
        // than 30°. Each rotation puts that edge at another place in the triangle.
        let tilt = |deg: f64| {
            let r = deg.to_radians();
            [r.sin() as f32, 0.0, r.cos() as f32]
        };
        let normals = [tilt(-20.0), tilt(20.0), tilt(0.0)];
        for turn in 0..3 {
            let order = [turn, (turn + 1) % 3, (turn + 2) % 3];
            let mesh = Mesh {
                positions: order.map(|k| [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]][k]).to_vec(),
                normals: order.map(|k| normals[k]).to_vec(),
                indices: vec![0, 1, 2],
                parts: Vec::new(),
            };
            let refiner = Refiner::new(&mesh);
            assert_eq!(refiner.leaves_turning_over(30.0), [true], "rotation {turn}");
            assert_eq!(refiner.leaves_turning_over(45.0), [false], "rotation {turn}");
        }
    }

    #[test]
    fn a_split_within_a_vertex_cap_may_reach_it_but_not_pass_it_and_objects_keep_their_triangles() {
        let triangle = Mesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            normals: vec![[0.0, 0.0, 1.0]; 3],
            indices: vec![0, 1, 2],
            parts: Vec::new(),
        };
        // One triangle split in four has its 3 corners and 3 midpoints.
        let mut refiner = Refiner::new(&triangle);
        assert!(!refiner.split_within(&[true], 5));
        assert_eq!(refiner.vertex_count(), 3, "a refused split changes nothing");
        assert!(refiner.split_within(&[true], 6));
        assert_eq!(refiner.vertex_count(), 6);
        // Two objects (a triangle, then a two-triangle quad): each keeps its own triangles,
        // counted in its part, in order.
        let two = Mesh::concatenate(&[triangle, crate::mesh::plane(1)]);
        assert_eq!(two.parts, [1, 2]);
        let mut refiner = Refiner::new(&two);
        refiner.split(&[true, true, true]);
        assert_eq!(refiner.conforming().mesh.parts, [4, 8]);
        let mut refiner = Refiner::new(&two);
        refiner.split(&[true, false, false]);
        assert_eq!(refiner.conforming().mesh.parts, [4, 2]);
    }

    #[test]
    fn equal_normals_do_not_differ_by_more_than_zero_degrees() {
        // A flat grid's normals are all +z: at a limit of 0° no edge turns, nothing splits.
        let flat = crate::mesh::plane(4);
        let (same, rounds) = split_to_edge_angle(&flat, 0.0, 10_000);
        assert_eq!((rounds, same.mesh.triangle_count()), (0, flat.triangle_count()));
    }
}
