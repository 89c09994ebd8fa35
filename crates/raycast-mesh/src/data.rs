//! Plain mesh data as loaders produce it and meshes consume it.

use glam::{Vec2, Vec3A};

/// An indexed triangle mesh as loaded from a file or built in code. Triangle `i` is
/// `indices[i]`; that index is what hit records report as `prim`, whatever order a BVH uses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    /// Name (OBJ group/object, glTF mesh/node), for messages and `info`.
    pub name: String,
    /// Vertex positions.
    pub positions: Vec<Vec3A>,
    /// Triangles as vertex indices.
    pub indices: Vec<[u32; 3]>,
    /// Per-vertex shading normals, when the file has them (same length as `positions`).
    pub normals: Option<Vec<Vec3A>>,
    /// Per-vertex texture coordinates, when the file has them (same length as `positions`).
    pub uvs: Option<Vec<Vec2>>,
    /// Index into the materials returned alongside, when the file assigns one.
    pub material: Option<usize>,
}

/// A surface description as the file states it, one variant per format: the values the
/// file gives (absent keys stay absent, numbers are not clamped or replaced), before the
/// scene side decides what they mean for rendering. Colours are linear RGB.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum SurfaceMaterial {
    /// A Wavefront MTL material (`newmtl`).
    Mtl(MtlMaterial),
    /// A glTF 2.0 metallic-roughness material.
    Gltf(GltfMaterial),
}

impl SurfaceMaterial {
    /// The material's name in the file (`material{index}` when the file gives none).
    #[must_use]
    pub fn name(&self) -> &str {
        match self {
            Self::Mtl(m) => &m.name,
            Self::Gltf(m) => &m.name,
        }
    }

    /// The base-colour image (MTL `map_Kd`, glTF `baseColorTexture`), if any.
    #[must_use]
    pub const fn base_color_texture(&self) -> Option<&TextureRef> {
        match self {
            Self::Mtl(m) => m.map_kd.as_ref(),
            Self::Gltf(m) => m.base_color_texture.as_ref(),
        }
    }
}

/// An MTL material's statements (MTL specification, Wavefront Advanced Visualizer
/// appendix B2, with the `Pm`/`Pr` PBR extension of Exocortex/Blender); `None` where the
/// file does not state one.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MtlMaterial {
    /// `newmtl` name (`material{index}` when it is empty).
    pub name: String,
    /// `Kd`: diffuse reflectance.
    pub kd: Option<[f32; 3]>,
    /// `Ks`: specular reflectance.
    pub ks: Option<[f32; 3]>,
    /// `Ns`: specular exponent.
    pub ns: Option<f32>,
    /// `Ke`: emitted radiance.
    pub ke: Option<[f32; 3]>,
    /// `Pm`: metallic (PBR extension), when it parses as a number.
    pub pm: Option<f32>,
    /// `Pr`: roughness (PBR extension), when it parses as a number.
    pub pr: Option<f32>,
    /// `map_Kd`: the diffuse image, which `Kd` multiplies; not decoded here.
    pub map_kd: Option<TextureRef>,
}

/// A glTF material's metallic-roughness parameters (glTF 2.0 specification, "Materials"),
/// with the specification's defaults where the file omits a property.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfMaterial {
    /// `name` (`material{index}` when the file gives none).
    pub name: String,
    /// `pbrMetallicRoughness.baseColorFactor`: linear RGBA, default `[1, 1, 1, 1]`.
    pub base_color_factor: [f32; 4],
    /// `pbrMetallicRoughness.metallicFactor`, default 1.
    pub metallic_factor: f32,
    /// `pbrMetallicRoughness.roughnessFactor`, default 1.
    pub roughness_factor: f32,
    /// `emissiveFactor`: emitted radiance, default `[0, 0, 0]`.
    pub emissive_factor: [f32; 3],
    /// `pbrMetallicRoughness.baseColorTexture`, which `base_color_factor` multiplies; not
    /// decoded here.
    pub base_color_texture: Option<TextureRef>,
}

impl Default for GltfMaterial {
    fn default() -> Self {
        Self {
            name: String::new(),
            base_color_factor: [1.0; 4],
            metallic_factor: 1.0,
            roughness_factor: 1.0,
            emissive_factor: [0.0; 3],
            base_color_texture: None,
        }
    }
}

/// Where a material's image is, as the file says it. The bytes are not decoded by this
/// crate: what an image means (its colour space, how it is filtered) is the renderer's call.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureRef {
    /// The image.
    pub source: TextureSource,
    /// The file that names it (the MTL library, the glTF file), for messages.
    pub referrer: std::path::PathBuf,
}

/// An image file or the encoded bytes of one.
#[derive(Clone, Debug, PartialEq)]
pub enum TextureSource {
    /// A file, resolved against the folder of the file that names it.
    File(std::path::PathBuf),
    /// Encoded bytes stored in the file itself (a glTF buffer view or `data:` URI).
    Embedded {
        /// The encoded image (PNG, JPEG, ...).
        bytes: std::sync::Arc<[u8]>,
        /// The declared MIME type, if any (`image/png`).
        mime: Option<String>,
        /// Which image of the file it is (`image 2 "wood"`), for messages and caching.
        label: String,
    },
}

/// Where `uv = (0, 0)` lies on an image, by format: the bottom-left corner for OBJ (the
/// Wavefront convention), the top-left for glTF (the glTF 2.0 specification puts the uv
/// origin at the upper left corner of the image; Khronos' `TextureCoordinateTest` sample
/// model shows it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum UvOrigin {
    /// `v` grows upwards from the bottom row (OBJ).
    #[default]
    BottomLeft,
    /// `v` grows downwards from the top row (glTF).
    TopLeft,
}

/// Why a mesh cannot be built or loaded. Loader variants name the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The mesh has no triangles.
    #[error("{file}: mesh `{name}` has no triangles")]
    Empty {
        /// Source file (or `<memory>`).
        file: String,
        /// Mesh name.
        name: String,
    },
    /// A vertex has a NaN or infinite coordinate.
    #[error("{file}: mesh `{name}` vertex {vertex} is not finite: {value:?}")]
    NonFiniteVertex {
        /// Source file.
        file: String,
        /// Mesh name.
        name: String,
        /// Vertex index.
        vertex: usize,
        /// The coordinates.
        value: [f32; 3],
    },
    /// A triangle refers to a vertex that does not exist.
    #[error(
        "{file}: mesh `{name}` triangle {triangle} uses vertex {index}, but there are only {count}"
    )]
    IndexOutOfRange {
        /// Source file.
        file: String,
        /// Mesh name.
        name: String,
        /// Triangle index.
        triangle: usize,
        /// The bad vertex index.
        index: u32,
        /// Vertex count.
        count: usize,
    },
    /// An attribute array does not match the vertex count.
    #[error("{file}: mesh `{name}` has {got} {attribute} for {expected} vertices")]
    AttributeLength {
        /// Source file.
        file: String,
        /// Mesh name.
        name: String,
        /// `normals` or `uvs`.
        attribute: &'static str,
        /// Its length.
        got: usize,
        /// The vertex count.
        expected: usize,
    },
    /// The file could not be read or parsed.
    #[error("{file}: {message}")]
    Load {
        /// Source file.
        file: String,
        /// What went wrong, from the parser.
        message: String,
    },
    /// The file could not be opened or read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The extension names no format this crate reads.
    #[error("{file}: unknown mesh format (expected .obj, .gltf or .glb)")]
    UnknownFormat {
        /// The file.
        file: String,
    },
    /// The format is known but its loader was compiled out.
    #[error("{file}: loading this format needs raycast-mesh's `{feature}` feature")]
    FeatureDisabled {
        /// The file.
        file: String,
        /// The Cargo feature that enables the loader.
        feature: &'static str,
    },
}

impl MeshData {
    /// Smooth vertex normals from the triangles: each triangle's unit normal (by its
    /// winding) added to each of its corners weighted by the corner's angle (Thürmer and
    /// Wüthrich 1998, "Computing vertex normals from polygonal facets"; the rule Mitsuba 3
    /// applies to a mesh without normals), normalised; a vertex no triangle with an area
    /// touches gets `+x`. Call on a mesh that passed [`MeshData::validate`].
    #[must_use]
    pub fn angle_weighted_normals(&self) -> Vec<Vec3A> {
        let mut sum = vec![Vec3A::ZERO; self.positions.len()];
        for t in &self.indices {
            let p = t.map(|i| self.positions[i as usize]);
            let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
            for k in 0..3 {
                let a = (p[(k + 1) % 3] - p[k]).normalize_or_zero();
                let b = (p[(k + 2) % 3] - p[k]).normalize_or_zero();
                // The angle between unit vectors, accurate near 0 and π.
                let angle = 2.0 * (a - b).length().atan2((a + b).length());
                sum[t[k] as usize] += n * angle;
            }
        }
        sum.into_iter()
            .map(|n| n.try_normalize().unwrap_or(Vec3A::X))
            .collect()
    }

    /// Checks what every consumer relies on: at least one triangle, finite vertices,
    /// indices in range, attribute arrays of the right length. `file` names the source in
    /// the error.
    pub fn validate(&self, file: &str) -> Result<(), MeshError> {
        let err_ctx = || (file.to_owned(), self.name.clone());
        if self.indices.is_empty() {
            let (file, name) = err_ctx();
            return Err(MeshError::Empty { file, name });
        }
        if let Some((vertex, p)) = self
            .positions
            .iter()
            .enumerate()
            .find(|(_, p)| !p.is_finite())
        {
            let (file, name) = err_ctx();
            return Err(MeshError::NonFiniteVertex {
                file,
                name,
                vertex,
                value: p.to_array(),
            });
        }
        let count = self.positions.len();
        for (triangle, tri) in self.indices.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= count) {
                let (file, name) = err_ctx();
                return Err(MeshError::IndexOutOfRange {
                    file,
                    name,
                    triangle,
                    index,
                    count,
                });
            }
        }
        let lens = [
            ("normals", self.normals.as_ref().map(Vec::len)),
            ("uvs", self.uvs.as_ref().map(Vec::len)),
        ];
        for (attribute, len) in lens {
            if let Some(got) = len.filter(|&l| l != count) {
                let (file, name) = err_ctx();
                return Err(MeshError::AttributeLength {
                    file,
                    name,
                    attribute,
                    got,
                    expected: count,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {

    /// A cube's corners get `(±1, ±1, ±1)/√3` whichever diagonals split its faces (each
    /// face's angles at a corner sum to 90°); a flat square's normals are its plane's; a
    /// vertex no triangle uses gets `+x`.
    #[test]
    fn angle_weighted_normals_are_the_corners_diagonals() {
        let p = |i: u32| Vec3A::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32);
        // Faces wound outwards, split along alternating diagonals.
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let mut indices = Vec::new();
        for (k, q) in quads.iter().enumerate() {
            if k % 2 == 0 {
                indices.extend([[q[0], q[1], q[2]], [q[0], q[2], q[3]]]);
            } else {
                indices.extend([[q[1], q[2], q[3]], [q[1], q[3], q[0]]]);
            }
        }
        let mut cube = MeshData {
            positions: (0..8).map(p).collect(),
            indices,
            ..MeshData::default()
        };
        cube.positions.push(Vec3A::splat(9.0));
        let n = cube.angle_weighted_normals();
        for i in 0..8 {
            let want = (p(i) - Vec3A::splat(0.5)).normalize();
            assert!(
                (n[i as usize] - want).length() < 1e-5,
                "{i}: {}",
                n[i as usize]
            );
        }
        assert_eq!(n[8], Vec3A::X);
        let square = MeshData {
            positions: vec![Vec3A::ZERO, Vec3A::X, Vec3A::new(1.0, 1.0, 0.0), Vec3A::Y],
            indices: vec![[0, 1, 2], [0, 2, 3]],
            ..MeshData::default()
        };
        assert!(
            square
                .angle_weighted_normals()
                .iter()
                .all(|n| (*n - Vec3A::Z).length() < 1e-6)
        );
    }
    use super::*;

    fn tri() -> MeshData {
        MeshData {
            name: "t".into(),
            positions: vec![Vec3A::ZERO, Vec3A::X, Vec3A::Y],
            indices: vec![[0, 1, 2]],
            ..Default::default()
        }
    }

    #[test]
    fn validate_names_the_problem() {
        assert!(tri().validate("a.obj").is_ok());
        let mut m = tri();
        m.indices[0][2] = 3;
        let e = m.validate("a.obj").unwrap_err().to_string();
        assert!(e.contains("a.obj") && e.contains("vertex 3"), "{e}");
        let mut m = tri();
        m.positions[1].y = f32::NAN;
        assert!(matches!(
            m.validate("a.obj"),
            Err(MeshError::NonFiniteVertex { vertex: 1, .. })
        ));
        let mut m = tri();
        m.indices.clear();
        assert!(matches!(m.validate("a.obj"), Err(MeshError::Empty { .. })));
        let mut m = tri();
        m.uvs = Some(vec![Vec2::ZERO]);
        assert!(matches!(
            m.validate("a.obj"),
            Err(MeshError::AttributeLength {
                attribute: "uvs",
                ..
            })
        ));
    }
}

/// One placement of a loaded mesh (glTF nodes place meshes many times; OBJ places each once).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshInstance {
    /// Index into [`LoadedFile::meshes`].
    pub mesh: usize,
    /// Local → world (the file's node hierarchy flattened).
    pub transform: raycast_core::Transform,
}

/// A camera as a glTF file places it (glTF 2.0 specification, "Cameras"): the world
/// transform of its node, whose local `−z` is the view direction and `+y` up, and the
/// projection's parameters as the file states them. What they mean for a rendered image is
/// the renderer's side's call.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedCamera {
    /// The camera's `name`, if any.
    pub name: Option<String>,
    /// The node's local → world transform (the node hierarchy flattened).
    pub transform: raycast_core::Transform,
    /// The projection.
    pub projection: CameraProjection,
}

/// A glTF camera's projection parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraProjection {
    /// `perspective`.
    Perspective {
        /// `yfov`: vertical field of view in radians.
        yfov: f32,
        /// `aspectRatio` (width / height), if given.
        aspect_ratio: Option<f32>,
        /// `znear`.
        znear: f32,
        /// `zfar`; `None` for an infinite projection.
        zfar: Option<f32>,
    },
    /// `orthographic`.
    Orthographic {
        /// `xmag`: half the view's width in world units.
        xmag: f32,
        /// `ymag`: half the view's height in world units.
        ymag: f32,
        /// `znear`.
        znear: f32,
        /// `zfar`.
        zfar: f32,
    },
}

/// A light of glTF's `KHR_lights_punctual` extension as a node places it: the node's world
/// transform (the light sits at the local origin and shines along local `−z`) and the
/// light's properties as the file states them (intensity in candela for point and spot
/// lights, in lux for directional lights).
#[derive(Clone, Debug, PartialEq)]
pub struct PunctualLight {
    /// The light's `name`, if any.
    pub name: Option<String>,
    /// The node's local → world transform.
    pub transform: raycast_core::Transform,
    /// `color`: linear RGB, default white.
    pub color: [f32; 3],
    /// `intensity`, default 1.
    pub intensity: f32,
    /// `range`: the distance beyond which the light may be treated as zero, if given.
    pub range: Option<f32>,
    /// The light's type.
    pub kind: PunctualKind,
}

/// A punctual light's type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PunctualKind {
    /// `directional`: parallel rays along local `−z`.
    Directional,
    /// `point`: from the local origin in every direction.
    Point,
    /// `spot`: a cone about local `−z`.
    Spot {
        /// `innerConeAngle` in radians: full intensity inside it.
        inner_cone_angle: f32,
        /// `outerConeAngle` in radians: no light outside it.
        outer_cone_angle: f32,
    },
}

impl MeshInstance {
    /// Mesh `mesh` (an index into the meshes of an [`InstanceSet`](crate::InstanceSet) or a
    /// [`LoadedFile`]) placed by `transform`.
    #[inline]
    #[must_use]
    pub const fn new(mesh: usize, transform: raycast_core::Transform) -> Self {
        Self { mesh, transform }
    }
}

/// Everything a loader read from one file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadedFile {
    /// The meshes, each loaded once.
    pub meshes: Vec<MeshData>,
    /// Materials referenced by [`MeshData::material`].
    pub materials: Vec<SurfaceMaterial>,
    /// Placements of the meshes.
    pub instances: Vec<MeshInstance>,
    /// Cameras in the file, in the order a depth-first walk of the scene's node tree
    /// meets them.
    pub cameras: Vec<LoadedCamera>,
    /// `KHR_lights_punctual` lights placed by the file's nodes, in the same order.
    pub lights: Vec<PunctualLight>,
    /// Where the file's uvs put `(0, 0)` on its images.
    pub uv_origin: UvOrigin,
}

impl LoadedFile {
    /// Every placement of every mesh merged into one mesh, in world space: positions moved
    /// by each instance's transform, normals by its inverse transpose (renormalised),
    /// triangles in instance order. Normals and uvs are kept only when every merged part has
    /// them; the material and the name only when every part shares them. A multi-object OBJ
    /// becomes one mesh this way (one BVH over all objects). `file` names the source in
    /// errors: `Empty` when nothing is placed, `Load` when the vertices overflow `u32`.
    pub fn merged(&self, file: &str) -> Result<MeshData, MeshError> {
        let parts: Vec<(&MeshData, &raycast_core::Transform)> = self
            .instances
            .iter()
            .filter_map(|i| self.meshes.get(i.mesh).map(|m| (m, &i.transform)))
            .collect();
        let Some(&(first, _)) = parts.first() else {
            return Err(MeshError::Empty {
                file: file.to_string(),
                name: String::new(),
            });
        };
        let all_normals = parts.iter().all(|(m, _)| m.normals.is_some());
        let all_uvs = parts.iter().all(|(m, _)| m.uvs.is_some());
        let mut out = MeshData {
            name: if parts.iter().all(|(m, _)| m.name == first.name) {
                first.name.clone()
            } else {
                "merged".to_string()
            },
            material: first
                .material
                .filter(|_| parts.iter().all(|(m, _)| m.material == first.material)),
            normals: all_normals.then(Vec::new),
            uvs: all_uvs.then(Vec::new),
            ..MeshData::default()
        };
        for (m, xf) in parts {
            let base = u32::try_from(out.positions.len())
                .ok()
                .filter(|b| {
                    u32::try_from(m.positions.len()).is_ok_and(|n| b.checked_add(n).is_some())
                })
                .ok_or_else(|| MeshError::Load {
                    file: file.to_string(),
                    message: "merged mesh has more than 2^32 - 1 vertices".to_string(),
                })?;
            out.positions
                .extend(m.positions.iter().map(|&p| xf.point(p)));
            out.indices
                .extend(m.indices.iter().map(|t| t.map(|i| base + i)));
            if let (Some(dst), Some(src)) = (out.normals.as_mut(), m.normals.as_ref()) {
                dst.extend(src.iter().map(|&n| xf.normal(n).normalize_or(n)));
            }
            if let (Some(dst), Some(src)) = (out.uvs.as_mut(), m.uvs.as_ref()) {
                dst.extend_from_slice(src);
            }
        }
        Ok(out)
    }
}
