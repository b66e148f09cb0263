//! Procedural shapes with exact normals: the meshes the sweeps need.

use std::f64::consts::PI;

use glam::DVec3;

use super::{subdivide, Mesh};

/// A unit UV sphere centred at the origin, poles on ±y: `rings − 1` latitude rows of
/// `segments` vertices plus one vertex at each pole. There is no seam: the last column
/// connects to the first, so computed normals see every neighbour. Normals are exact.
pub fn uv_sphere(segments: u32, rings: u32) -> Mesh {
    assert!(segments >= 3 && rings >= 2, "uv_sphere needs segments ≥ 3 and rings ≥ 2");
    let mut mesh = Mesh::default();
    let push = |p: DVec3, mesh: &mut Mesh| {
        mesh.positions.push(p.as_vec3().to_array());
        mesh.normals.push(p.as_vec3().normalize().to_array());
    };
    push(DVec3::Y, &mut mesh);
    for j in 1..rings {
        let theta = PI * f64::from(j) / f64::from(rings);
        for i in 0..segments {
            let phi = 2.0 * PI * f64::from(i) / f64::from(segments);
            push(DVec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin()), &mut mesh);
        }
    }
    push(-DVec3::Y, &mut mesh);

    let row = |j: u32, i: u32| 1 + (j - 1) * segments + i % segments;
    let south = 1 + (rings - 1) * segments;
    for i in 0..segments {
        mesh.indices.extend_from_slice(&[0, row(1, i + 1), row(1, i)]);
        for j in 1..rings - 1 {
            mesh.indices.extend_from_slice(&[row(j, i), row(j, i + 1), row(j + 1, i)]);
            mesh.indices.extend_from_slice(&[row(j, i + 1), row(j + 1, i + 1), row(j + 1, i)]);
        }
        mesh.indices.extend_from_slice(&[row(rings - 1, i), row(rings - 1, i + 1), south]);
    }
    mesh
}

/// A unit icosphere: the icosahedron split `level` times at edge midpoints, every vertex
/// projected onto the sphere. 20 · 4^level triangles; normals are exact.
pub fn icosphere(level: u32) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let corners = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut mesh = Mesh {
        positions: corners.iter().map(|c| DVec3::from_array(*c).normalize().as_vec3().to_array()).collect(),
        normals: Vec::new(),
        indices: vec![
            0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4,
            3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1,
        ],
        ..Default::default()
    };
    mesh.normals = mesh.positions.clone();
    for _ in 0..level {
        mesh = subdivide(&mesh, 1);
        for p in &mut mesh.positions {
            *p = DVec3::from(p.map(f64::from)).normalize().as_vec3().to_array();
        }
        mesh.normals = mesh.positions.clone();
    }
    mesh
}

/// The square [-1, 1]² in the z = 0 plane, normal +z, as `quads × quads` quads of two
/// triangles each: `(quads + 1)²` vertices, row-major from y = −1.
pub fn plane(quads: u32) -> Mesh {
    assert!(quads >= 1, "plane needs at least one quad");
    let side = quads + 1;
    let mut mesh = Mesh::default();
    for j in 0..side {
        for i in 0..side {
            let coord = |k: u32| (2.0 * f64::from(k) / f64::from(quads) - 1.0) as f32;
            mesh.positions.push([coord(i), coord(j), 0.0]);
            mesh.normals.push([0.0, 0.0, 1.0]);
        }
    }
    for j in 0..quads {
        for i in 0..quads {
            let corner = |di: u32, dj: u32| (j + dj) * side + i + di;
            let (a, b, c, d) = (corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1));
            mesh.indices.extend_from_slice(&[a, b, c, a, c, d]);
        }
    }
    mesh
}
