//! Stanford PLY (Greg Turk's "The PLY Polygon File Format", as in Paul Bourke's copy)
//! through `ply-rs-bw`: ASCII, binary little-endian and big-endian bodies. The `vertex`
//! element gives `x y z` (any scalar type), and when all three are present the normal
//! `nx ny nz` and a texture coordinate (`u v`, `s t` or `texture_u texture_v`); the `face`
//! element gives each polygon as a list property `vertex_indices` (or `vertex_index`),
//! triangulated as a fan from its first vertex. Other elements and properties (colours,
//! edges, materials) are skipped.

use super::{load_error, read};
use crate::{LoadedFile, MeshData, MeshError, MeshInstance, UvOrigin};
use glam::{Vec2, Vec3A};
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Property};
use raycast_core::Transform;
use std::path::Path;

/// The texture-coordinate property pairs PLY writers use, in the order they are looked for.
const UV_NAMES: [(&str, &str); 3] = [("u", "v"), ("s", "t"), ("texture_u", "texture_v")];

/// Loads a `.ply` file as one mesh placed once.
pub(super) fn load(path: &Path) -> Result<LoadedFile, MeshError> {
    let file = path.display().to_string();
    let bytes = read(path)?;
    let parser = Parser::<DefaultElement>::new();
    // The parser reports malformed input as errors; a panic inside it on some input we have
    // not met is turned into one too, so no file brings the caller down.
    let parsed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        parser.read_ply(&mut bytes.as_slice())
    }));
    let ply = match parsed {
        Ok(Ok(ply)) => ply,
        Ok(Err(e)) => return Err(load_error(&file, format!("invalid PLY: {e}"))),
        Err(_) => return Err(load_error(&file, "invalid PLY (the parser gave up)")),
    };
    let vertices = ply.payload.get("vertex").map_or(&[][..], Vec::as_slice);
    let faces = ply.payload.get("face").map_or(&[][..], Vec::as_slice);
    if vertices.is_empty() {
        return Err(load_error(&file, "the file has no `vertex` element"));
    }
    let scalar = |v: &DefaultElement, name: &str| v.get(name).and_then(Property::to_f32_lossy);
    let triple = |v: &DefaultElement, [a, b, c]: [&str; 3]| {
        Some(Vec3A::new(scalar(v, a)?, scalar(v, b)?, scalar(v, c)?))
    };
    let positions = vertices
        .iter()
        .enumerate()
        .map(|(i, v)| {
            triple(v, ["x", "y", "z"]).ok_or_else(|| {
                load_error(&file, format!("vertex {i} lacks a scalar `x`, `y` or `z`"))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    if faces.is_empty() {
        return Err(load_error(
            &file,
            "the file has no faces (a `face` element with `vertex_indices`)",
        ));
    }
    let normals = vertices
        .iter()
        .map(|v| triple(v, ["nx", "ny", "nz"]))
        .collect::<Option<Vec<_>>>();
    let uvs = UV_NAMES.iter().find_map(|&(u, v)| {
        vertices
            .iter()
            .map(|e| Some(Vec2::new(scalar(e, u)?, scalar(e, v)?)))
            .collect::<Option<Vec<_>>>()
    });
    let count = positions.len();
    let mut indices = Vec::with_capacity(faces.len());
    for (k, face) in faces.iter().enumerate() {
        let list = face
            .get("vertex_indices")
            .or_else(|| face.get("vertex_index"))
            .ok_or_else(|| {
                load_error(
                    &file,
                    format!("face {k} has no `vertex_indices` (or `vertex_index`) list"),
                )
            })?;
        let ids = list.to_u32_list().ok_or_else(|| {
            load_error(
                &file,
                format!("face {k}: `vertex_indices` is not a list of indices ≥ 0"),
            )
        })?;
        if ids.len() < 3 {
            return Err(load_error(
                &file,
                format!("face {k} has {} vertices, a polygon needs 3", ids.len()),
            ));
        }
        if let Some(&bad) = ids.iter().find(|&&i| i as usize >= count) {
            return Err(load_error(
                &file,
                format!("face {k} uses vertex {bad}, but there are only {count}"),
            ));
        }
        indices.extend(ids.windows(2).skip(1).map(|w| [ids[0], w[0], w[1]]));
    }
    let name = path
        .file_stem()
        .map_or_else(|| "ply".to_owned(), |s| s.to_string_lossy().into_owned());
    Ok(LoadedFile {
        meshes: vec![MeshData {
            name,
            positions,
            indices,
            normals,
            uvs,
            material: None,
        }],
        materials: Vec::new(),
        instances: vec![MeshInstance {
            mesh: 0,
            transform: Transform::IDENTITY,
        }],
        cameras: Vec::new(),
        lights: Vec::new(),
        uv_origin: UvOrigin::BottomLeft,
    })
}
