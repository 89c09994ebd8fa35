//! What every section of the compiler shares while one scene is compiled: the source (to
//! locate errors), the scene's folder, the caches (mesh files, images), what the scene
//! needs (crate features, frame patterns seen) and what its parts cost. Builders take a
//! `&mut Ctx` and return what they built; nothing calls back into the compiler.

use crate::SceneError;
use crate::error::Source;
use crate::geometry::Component;
use glam::{Vec3, Vec3A};
use raycast_core::{Aabb, Accuracy, Transform};
use raycast_mesh::{Mesh, MeshInstance};
use raycast_render::{Material, Texture};
use std::collections::{BTreeSet, HashMap};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toml::Spanned;

/// Three numbers.
pub type V3 = [f32; 3];

/// Materials by primitive id for one object: `(first_prim, material)`, each running to
/// the next; `None` where the file assigns none.
pub(crate) type Parts = Vec<(u32, Option<Material>)>;

/// A mesh file loaded once and shared by every object that names it: its meshes (each with
/// its BVH), their placements in the file and the file's materials, mapped to the render
/// crate's.
pub(crate) struct MeshFile {
    pub(crate) meshes: Vec<Arc<Mesh>>,
    pub(crate) instances: Vec<MeshInstance>,
    pub(crate) materials: Vec<Material>,
}

impl MeshFile {
    /// Triangles over the file's meshes (each counted once, however often it is placed).
    pub(crate) fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangle_count()).sum()
    }
}

/// What a mesh object changes in its file's normals: `flip` reverses every triangle's
/// winding (so its geometric normal, the side it emits from and the side a one-sided
/// material reflects on) and negates the file's normals; `faces` drops the file's vertex
/// normals, so shading uses each triangle's own; `smooth` gives a mesh without vertex
/// normals angle-weighted ones ([`raycast_mesh::MeshData::angle_weighted_normals`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub(crate) struct NormalOptions {
    pub flip: bool,
    pub faces: bool,
    pub smooth: bool,
}

impl NormalOptions {
    /// Applies the options to a mesh as loaded.
    pub(crate) fn apply(self, data: &mut raycast_mesh::MeshData) {
        if self.faces {
            data.normals = None;
        } else if self.smooth && data.normals.is_none() {
            data.normals = Some(data.angle_weighted_normals());
        }
        if self.flip {
            for t in &mut data.indices {
                t.swap(1, 2);
            }
            for n in data.normals.iter_mut().flatten() {
                *n = -*n;
            }
        }
    }
}

/// A [`MeshFile`] shared by the objects that name it.
pub(crate) type SharedMesh = Arc<MeshFile>;

/// What identifies an image across materials and files: its resolved path, or the
/// file holding it and its label there.
pub(crate) type TextureKey = (PathBuf, String);

/// `transform = { translate, rotate_deg, scale }` or `{ matrix = [16] }`.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransformDesc {
    pub translate: Option<Spanned<V3>>,
    pub rotate_deg: Option<Spanned<V3>>,
    pub scale: Option<Spanned<V3>>,
    pub matrix: Option<Spanned<Vec<f32>>>,
}

/// `bounds = { min, max }`.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsDesc {
    pub min: Spanned<V3>,
    pub max: Spanned<V3>,
}

/// The compile of one scene.
pub(crate) struct Ctx<'a> {
    pub src: Source<'a>,
    /// The scene file's folder: relative paths start there.
    pub base: &'a Path,
    /// Mesh files already loaded, by resolved path, accuracy, BVH preset and normal options: instances
    /// share them.
    pub meshes: HashMap<(PathBuf, Accuracy, Option<&'static str>, NormalOptions), SharedMesh>,
    /// Textures loaded by materials, in `World::textures` order.
    pub textures: Vec<Texture>,
    /// Where each image already loaded sits in `textures`.
    pub texture_ids: HashMap<TextureKey, u32>,
    /// The CSG nodes built, by key path, with their incomplete-query counts.
    pub csg_counters: Vec<(String, crate::features::CsgCounter)>,
    /// What the parts built so far cost, in build order.
    pub components: Vec<Component>,
    /// The crate features the scene needs.
    pub features: BTreeSet<&'static str>,
    /// The scene's preset: `[render] accuracy` or the caller's override.
    pub accuracy: Accuracy,
    /// The frame that frame patterns expand to.
    pub frame: u64,
    /// Whether some key held a frame pattern.
    pub sequence: bool,
}

/// The number (or vector) in `v`, checked finite.
pub(crate) trait Finite {
    type Out;
    fn finite(&self) -> Option<Self::Out>;
}

impl Finite for f32 {
    type Out = f32;
    fn finite(&self) -> Option<f32> {
        self.is_finite().then_some(*self)
    }
}

impl Finite for V3 {
    type Out = Vec3A;
    fn finite(&self) -> Option<Vec3A> {
        let v = Vec3A::from_array(*self);
        v.is_finite().then_some(v)
    }
}

impl Finite for [f32; 2] {
    type Out = [f32; 2];
    fn finite(&self) -> Option<[f32; 2]> {
        self.iter().all(|x| x.is_finite()).then_some(*self)
    }
}

impl<'a> Ctx<'a> {
    /// A compile of the scene read from `src`, its relative paths from `base`, at `frame`.
    pub fn new(src: Source<'a>, base: &'a Path, frame: u64) -> Self {
        Self {
            src,
            base,
            meshes: HashMap::new(),
            textures: Vec::new(),
            texture_ids: HashMap::new(),
            csg_counters: Vec::new(),
            components: Vec::new(),
            features: BTreeSet::new(),
            accuracy: Accuracy::default(),
            frame,
            sequence: false,
        }
    }

    /// An error about `key` at `span`.
    pub fn err(
        &self,
        span: Range<usize>,
        key: impl Into<String>,
        problem: impl Into<String>,
    ) -> SceneError {
        self.src.invalid(span, key, problem)
    }

    /// An error about `key` at `span` caused by library error `source` (see
    /// [`Source::invalid_from`]).
    pub fn err_from(
        &self,
        span: Range<usize>,
        key: impl Into<String>,
        context: &str,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> SceneError {
        self.src.invalid_from(span, key, context, source)
    }

    /// A located error: the scene uses `what`, which needs `feature`.
    pub fn feature_off(
        &self,
        span: Range<usize>,
        key: impl Into<String>,
        what: &str,
        feature: &str,
    ) -> SceneError {
        self.err(span, key, crate::features::missing(what, feature))
    }

    /// A finite number or vector.
    pub fn finite<T: Finite>(&self, v: &Spanned<T>, key: &str) -> Result<T::Out, SceneError> {
        v.get_ref()
            .finite()
            .ok_or_else(|| self.err(v.span(), key, "must be finite (no nan or inf)"))
    }

    /// An optional finite number or vector, or `default`.
    pub fn finite_or<T: Finite>(
        &self,
        v: &Option<Spanned<T>>,
        key: &str,
        default: T::Out,
    ) -> Result<T::Out, SceneError> {
        v.as_ref().map_or(Ok(default), |v| self.finite(v, key))
    }

    /// What the name `v` (at `key`) stands for by `from_name`, the owning library's parser
    /// of `names`; another name is an error listing them.
    pub fn named<T>(
        &self,
        v: &Spanned<String>,
        key: &str,
        names: &[&str],
        from_name: impl Fn(&str) -> Option<T>,
    ) -> Result<T, SceneError> {
        let name = v.get_ref().as_str();
        from_name(name).ok_or_else(|| {
            self.err(
                v.span(),
                key,
                format!(
                    "unknown variant `{name}`, {}{}",
                    crate::tree::one_of(names),
                    crate::tree::did_you_mean(name, names)
                ),
            )
        })
    }

    /// A finite, non-negative colour.
    pub(crate) fn colour(&self, v: &Spanned<V3>, key: &str) -> Result<Vec3, SceneError> {
        let c: Vec3 = self.finite(v, key)?.into();
        if c.min_element() < 0.0 {
            return Err(self.err(v.span(), key, "must not be negative"));
        }
        Ok(c)
    }

    /// A checked `bounds = { min, max }` of the object at key path `at`.
    pub fn bounds(&self, at: &str, b: &Spanned<BoundsDesc>) -> Result<Aabb, SceneError> {
        let key = |name: &str| format!("{at}.bounds.{name}");
        let min = self.finite(&b.get_ref().min, &key("min"))?;
        let max = self.finite(&b.get_ref().max, &key("max"))?;
        if !min.cmplt(max).all() {
            return Err(self.err(
                b.span(),
                format!("{at}.bounds"),
                "`min` must be below `max` on every axis",
            ));
        }
        Ok(Aabb::new(min, max))
    }

    /// The transform `t` of the object at key path `at`, if it has one.
    pub(crate) fn transform(
        &self,
        at: &str,
        t: Option<&Spanned<TransformDesc>>,
    ) -> Result<Option<Transform>, SceneError> {
        let Some(t) = t else {
            return Ok(None);
        };
        let key = |name: &str| format!("{at}.transform.{name}");
        let d = t.get_ref();
        if let Some(m) = &d.matrix {
            if let Some(other) = [&d.translate, &d.rotate_deg, &d.scale]
                .into_iter()
                .flatten()
                .next()
            {
                return Err(self.err(
                    other.span(),
                    format!("{at}.transform"),
                    "use either `matrix` or `translate`/`rotate_deg`/`scale`",
                ));
            }
            let rows: [f32; 16] = m.get_ref().as_slice().try_into().map_err(|_| {
                self.err(
                    m.span(),
                    key("matrix"),
                    format!(
                        "needs 16 numbers (row-major 4×4), got {}",
                        m.get_ref().len()
                    ),
                )
            })?;
            return Transform::try_from_rows(rows)
                .map(Some)
                .map_err(|e| self.err_from(m.span(), key("matrix"), "", e));
        }
        let translate = self.finite_or(&d.translate, &key("translate"), Vec3A::ZERO)?;
        let rotate = self.finite_or(&d.rotate_deg, &key("rotate_deg"), Vec3A::ZERO)?;
        let scale = self.finite_or(&d.scale, &key("scale"), Vec3A::ONE)?;
        Transform::try_from_srt(scale.into(), rotate.into(), translate.into())
            .map(Some)
            .map_err(|e| {
                let span = d.scale.as_ref().map_or(t.span(), Spanned::span);
                self.err_from(span, key("scale"), "", e)
            })
    }

    /// Resolves `path` against the scene's folder.
    pub fn resolve(&self, path: &str) -> PathBuf {
        self.base.join(path)
    }
}

/// `outer` after `own`: a node's transform composed onto an operand's or a member's.
pub(crate) fn compose(outer: Option<Transform>, own: Option<Transform>) -> Option<Transform> {
    match (outer, own) {
        (Some(a), Some(b)) => Some(a * b),
        (a, b) => a.or(b),
    }
}
