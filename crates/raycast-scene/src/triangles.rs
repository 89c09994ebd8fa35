//! `shape = "triangles"`: a triangle mesh given in the scene itself (vertex positions and
//! index triples, optional shading normals and uvs) rather than in a mesh file: what a
//! pbrt-v4 `Shape "trianglemesh"` says (`crate::pbrt`). Built as a mesh file's single mesh
//! is (its BVH by the object's accuracy), so it emits as an area light like one.

use crate::SceneError;
use crate::ctx::{Ctx, Parts, V3};
use crate::geometry::Object;
use crate::kinds::{ShapeSpec, Site};
use glam::{Vec2, Vec3A};
use raycast_core::{Accuracy, Transform};
use raycast_mesh::{Mesh, MeshData, MeshOptions};
use serde::Deserialize;
use std::sync::Arc;
use toml::Spanned;

/// `positions = [[x, y, z], …]`, `indices = [[a, b, c], …]` (from 0), `normals` (one per
/// position), `uvs = [[u, v], …]` (one per position).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TrianglesKeys {
    positions: Spanned<Vec<V3>>,
    indices: Spanned<Vec<[u32; 3]>>,
    normals: Option<Spanned<Vec<V3>>>,
    uvs: Option<Spanned<Vec<[f32; 2]>>>,
}

impl ShapeSpec for TrianglesKeys {
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError> {
        let n = self.positions.get_ref().len();
        let per_vertex = |len: usize, key: &str, span| {
            if len == n {
                Ok(())
            } else {
                Err(cx.err(
                    span,
                    site.key(key),
                    format!("has {len} entries for {n} positions (one per position)"),
                ))
            }
        };
        if let Some(v) = &self.normals {
            per_vertex(v.get_ref().len(), "normals", v.span())?;
        }
        if let Some(v) = &self.uvs {
            per_vertex(v.get_ref().len(), "uvs", v.span())?;
        }
        if let Some(k) = (self.indices.get_ref().iter().flatten()).position(|&i| i as usize >= n) {
            return Err(cx.err(
                self.indices.span(),
                site.key("indices"),
                format!(
                    "index {} (triangle {}) is out of range: there are {n} positions",
                    self.indices.get_ref()[k / 3][k % 3],
                    k / 3
                ),
            ));
        }
        let v3 = |v: &[V3]| v.iter().map(|&p| Vec3A::from(p)).collect::<Vec<_>>();
        let data = MeshData {
            name: site.at.to_owned(),
            positions: v3(self.positions.get_ref()),
            indices: self.indices.get_ref().clone(),
            normals: self.normals.as_ref().map(|v| v3(v.get_ref())),
            uvs: (self.uvs.as_ref()).map(|v| v.get_ref().iter().map(|&t| Vec2::from(t)).collect()),
            material: None,
        };
        let mesh = Mesh::new(data, MeshOptions::from_accuracy(acc))
            .map_err(|e| cx.err_from(self.positions.span(), site.key("positions"), "", e))?;
        Ok((Object::mesh(Arc::new(mesh), xf), Parts::new()))
    }

    fn feature(&self) -> &'static str {
        "mesh"
    }
}
