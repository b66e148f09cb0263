//! Wavefront OBJ text to a [`Mesh`], through tobj (triangulated, single index).

use std::collections::HashMap;
use std::io::BufReader;

use glam::Vec3;

use super::{angle_weighted_normals, Mesh, MeshError};

/// Parses OBJ text. `source` names the file in errors. Polygons are fan-triangulated and
/// all objects and groups are merged; normals from the file are normalized, and a part
/// without normals gets [`angle_weighted_normals`]. Materials and texture coordinates are
/// ignored: the exercise's material is the scene's.
///
/// Before tobj sees the text, a scan of the `v`, `vn` and `f` lines reports the first
/// malformed, non-finite or zero-length value and out-of-range index with its line number.
pub fn parse_obj(text: &str, source: &str) -> Result<Mesh, MeshError> {
    scan(text, source)?;
    let options = tobj::LoadOptions { single_index: true, triangulate: true, ignore_points: true, ignore_lines: true };
    let (models, _materials) =
        tobj::load_obj_buf(&mut BufReader::new(text.as_bytes()), &options, |_| Ok((Vec::new(), HashMap::new())))
            .map_err(|err| MeshError::new(source, String::new(), format!("is not a valid OBJ file: {err}")))?;

    let mut mesh = Mesh::default();
    for model in models {
        let part = model.mesh;
        let base = mesh.positions.len() as u32;
        let positions: Vec<[f32; 3]> = part.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
        let normals = if part.normals.len() == part.positions.len() {
            part.normals.chunks_exact(3).map(|n| Vec3::new(n[0], n[1], n[2]).normalize().to_array()).collect()
        } else {
            angle_weighted_normals(&positions, &part.indices)
        };
        mesh.positions.extend(positions);
        mesh.normals.extend(normals);
        mesh.indices.extend(part.indices.iter().map(|i| base + i));
    }
    mesh.validate(source)?;
    Ok(mesh)
}

/// Line-numbered checks of the values tobj would otherwise accept silently or reject
/// without saying where.
fn scan(text: &str, source: &str) -> Result<(), MeshError> {
    let at = |line: usize, message: String| MeshError::new(source, format!("line {line}: "), message);
    let (mut positions, mut normals, mut texcoords) = (0i64, 0i64, 0i64);
    for (number, line) in text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())) {
        let mut fields = line.split_whitespace();
        let keyword = fields.next().unwrap_or("");
        match keyword {
            "v" | "vn" => {
                let values: Vec<&str> = fields.collect();
                if values.len() < 3 {
                    return Err(at(number, format!("`{line}` needs three numbers after `{keyword}`")));
                }
                let mut parsed = [0f32; 3];
                for (slot, value) in parsed.iter_mut().zip(&values) {
                    *slot = value.parse().map_err(|_| at(number, format!("`{value}` in `{line}` is not a number")))?;
                    if !slot.is_finite() {
                        return Err(at(number, format!("`{value}` in `{line}` is not finite")));
                    }
                }
                if keyword == "v" {
                    positions += 1;
                } else {
                    if Vec3::from(parsed).length() == 0.0 {
                        return Err(at(number, format!("normal `{line}` is zero-length")));
                    }
                    normals += 1;
                }
            }
            "vt" => texcoords += 1,
            "f" => {
                let corners: Vec<&str> = fields.collect();
                if corners.len() < 3 {
                    return Err(at(number, format!("face `{line}` has fewer than 3 corners")));
                }
                for corner in corners {
                    for (slot, reference) in corner.split('/').enumerate() {
                        let count = [positions, texcoords, normals][slot.min(2)];
                        if reference.is_empty() && slot > 0 {
                            continue;
                        }
                        let index: i64 = reference
                            .parse()
                            .map_err(|_| at(number, format!("`{corner}` in `{line}` is not a valid face corner")))?;
                        // OBJ indices are 1-based; negative ones count back from the latest.
                        let resolved = if index < 0 { count + index + 1 } else { index };
                        if resolved < 1 || resolved > count {
                            let kind = ["vertex", "texture coordinate", "normal"][slot.min(2)];
                            return Err(at(
                                number,
                                format!("{kind} index {index} in `{line}` is out of range: {count} defined so far"),
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// The mesh as OBJ text: a `#` comment line per line of `comment`, then `v` positions,
/// `vn` unit normals and `f a//a b//b c//c` faces (1-based, one normal per vertex).
/// Numbers are written in the shortest form that reads back to the same f32, so the text
/// is deterministic and [`parse_obj`] returns the same triangles.
pub fn to_obj(mesh: &Mesh, comment: &str) -> String {
    use std::fmt::Write as _;
    let mut text = String::with_capacity(mesh.positions.len() * 60 + mesh.indices.len() * 8);
    for line in comment.lines() {
        let _ = writeln!(text, "# {line}");
    }
    for p in &mesh.positions {
        let _ = writeln!(text, "v {} {} {}", p[0], p[1], p[2]);
    }
    for n in &mesh.normals {
        let _ = writeln!(text, "vn {} {} {}", n[0], n[1], n[2]);
    }
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0] + 1, t[1] + 1, t[2] + 1];
        let _ = writeln!(text, "f {a}//{a} {b}//{b} {c}//{c}");
    }
    text
}
