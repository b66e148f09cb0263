//! What a glTF file must be before anything is read from it: views and accessors inside
//! their buffers, primitives of triangles with the attribute types glTF requires, and nodes
//! that form trees. Each refusal names the file and the glTF field.

use std::path::Path;

use crate::scene::SceneError;

/// A refusal of `file` at its glTF `field`.
pub(super) fn fail(file: &Path, field: impl Into<String>, message: impl Into<String>) -> SceneError {
    SceneError { file: file.display().to_string(), field: field.into(), message: message.into() }
}

/// A primitive draws triangles, and the accessors it is read through have the types glTF
/// requires (POSITION and NORMAL three floats, indices one unsigned integer): the gltf
/// crate's readers assume them.
pub(super) fn check_primitive_kind(path: &Path, at: &str, p: &gltf::Primitive) -> Result<(), SceneError> {
    use gltf::accessor::{DataType, Dimensions};
    use gltf::mesh::Mode;
    let refused = match p.mode() {
        Mode::Points => Some("points"),
        Mode::Lines | Mode::LineLoop | Mode::LineStrip => Some("lines"),
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan => None,
    };
    if let Some(kind) = refused {
        return Err(fail(
            path,
            format!("{at}.mode"),
            format!("draws {kind}, not triangles; the study shades surfaces, so remove it or export it as triangles"),
        ));
    }
    for (semantic, name) in [(gltf::Semantic::Positions, "POSITION"), (gltf::Semantic::Normals, "NORMAL")] {
        if let Some(a) = p.get(&semantic) {
            if a.data_type() != DataType::F32 || a.dimensions() != Dimensions::Vec3 || a.normalized() {
                return Err(fail(
                    path,
                    format!("{at}.attributes.{name}"),
                    format!(
                        "is accessor {}, a {:?} of {:?}; glTF's {name} is a VEC3 of floats (5126), re-export the asset",
                        a.index(),
                        a.dimensions(),
                        a.data_type()
                    ),
                ));
            }
        }
    }
    if let Some(a) = p.indices() {
        if !matches!(a.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
            || a.dimensions() != Dimensions::Scalar
        {
            return Err(fail(
                path,
                format!("{at}.indices"),
                format!(
                    "is accessor {}, a {:?} of {:?}; glTF's indices are a SCALAR of unsigned integers (5121, 5123 or \
                     5125), re-export the asset",
                    a.index(),
                    a.dimensions(),
                    a.data_type()
                ),
            ));
        }
    }
    Ok(())
}

/// Every primitive's POSITION names an accessor the file has.
pub(super) fn check_position_indices(path: &Path, root: &gltf::json::Root) -> Result<(), SceneError> {
    use gltf::json::validation::Checked;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (k, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive.attributes.get(&Checked::Valid(gltf::json::mesh::Semantic::Positions));
            if let Some(index) = position.filter(|i| i.value() >= root.accessors.len()) {
                return Err(fail(
                    path,
                    format!("meshes[{m}].primitives[{k}].attributes.POSITION"),
                    format!(
                        "is accessor {}, but the file has {} accessors; the file is corrupt",
                        index.value(),
                        root.accessors.len()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The nodes form trees, as glTF requires: no node is the child of two nodes or its own
/// ancestor, and a scene lists only roots. A walk from the scenes then visits each node once.
pub(super) fn check_node_trees(path: &Path, document: &gltf::Document) -> Result<(), SceneError> {
    let mut parent: Vec<Option<usize>> = vec![None; document.nodes().len()];
    for node in document.nodes() {
        for child in node.children() {
            let at = format!("nodes[{}].children", node.index());
            match parent[child.index()] {
                Some(first) if first != node.index() => {
                    return Err(fail(
                        path,
                        at,
                        format!(
                            "lists node {}, which is already node {first}'s child; a node has one parent in glTF, \
                         re-export the asset",
                            child.index()
                        ),
                    ));
                }
                Some(_) => {
                    return Err(fail(path, at, format!("lists node {} twice; re-export the asset", child.index())));
                }
                None => parent[child.index()] = Some(node.index()),
            }
        }
    }
    // Each node has one parent at most, so following parents from a node either ends at a
    // root or comes back onto the path walked. Each node is walked once: a walk stops at a
    // node an earlier walk showed to reach a root.
    let mut reaches_root = vec![false; parent.len()];
    let mut on_path = vec![false; parent.len()];
    for start in 0..parent.len() {
        let mut path_walked = Vec::new();
        let mut at = start;
        while !reaches_root[at] {
            if on_path[at] {
                let below = path_walked.last().copied().unwrap_or(at);
                return Err(fail(
                    path,
                    format!("nodes[{at}]"),
                    format!(
                        "is its own ancestor (its parents lead back to it through node {below}); glTF nodes form \
                         trees, re-export the asset"
                    ),
                ));
            }
            on_path[at] = true;
            path_walked.push(at);
            match parent[at] {
                Some(up) => at = up,
                None => break,
            }
        }
        for k in path_walked {
            reaches_root[k] = true;
        }
    }
    for scene in document.scenes() {
        for node in scene.nodes() {
            if let Some(up) = parent[node.index()] {
                return Err(fail(
                    path,
                    format!("scenes[{}].nodes", scene.index()),
                    format!(
                        "lists node {}, which is node {up}'s child; a scene lists root nodes only, re-export the asset",
                        node.index()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Every buffer view lies inside its buffer.
pub(super) fn check_views(path: &Path, document: &gltf::Document) -> Result<(), SceneError> {
    for view in document.views() {
        let end = view.offset().checked_add(view.length());
        if end.is_none_or(|end| end > view.buffer().length()) {
            return Err(fail(
                path,
                format!("bufferViews[{}]", view.index()),
                format!(
                    "bytes {}..{} lie outside buffer {} ({} bytes); the file is corrupt",
                    view.offset(),
                    view.offset().saturating_add(view.length()),
                    view.buffer().index(),
                    view.buffer().length()
                ),
            ));
        }
    }
    Ok(())
}

/// Every accessor is dense and lies inside its buffer view.
pub(super) fn check_accessors(path: &Path, document: &gltf::Document) -> Result<(), SceneError> {
    for accessor in document.accessors() {
        let at = format!("accessors[{}]", accessor.index());
        if accessor.sparse().is_some() {
            return Err(fail(
                path,
                &at,
                "is sparse, which is not supported; export the asset without sparse accessors",
            ));
        }
        let Some(view) = accessor.view() else {
            return Err(fail(path, &at, "has no bufferView; give its data a buffer view"));
        };
        let size = accessor.size();
        let stride = view.stride().unwrap_or(size);
        if accessor.count() == 0 || stride < size {
            return Err(fail(
                path,
                &at,
                format!(
                    "has count {} and stride {stride} for {size}-byte elements; the file is corrupt",
                    accessor.count()
                ),
            ));
        }
        let end = (accessor.count() - 1).checked_mul(stride).and_then(|b| b.checked_add(accessor.offset() + size));
        if end.is_none_or(|end| end > view.length()) {
            return Err(fail(
                path,
                &at,
                format!(
                    "{} elements from byte {} run past its buffer view {} ({} bytes); the accessor is out of range",
                    accessor.count(),
                    accessor.offset(),
                    view.index(),
                    view.length()
                ),
            ));
        }
    }
    Ok(())
}
