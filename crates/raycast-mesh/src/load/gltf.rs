//! glTF 2.0 through `gltf` (Khronos glTF 2.0 specification): the JSON is parsed and
//! validated by `gltf`; the GLB container (§4.4), buffers (§3.6.1: GLB `BIN` chunk,
//! external files, base64 data URIs) and accessors (§3.6.2: every component type,
//! normalised integers, byte strides, sparse substitution) are read here, with every
//! offset checked against the bytes that exist.
//!
//! The node tree is flattened with `world = parent · local` (§3.5.2), where `local` is the
//! node's matrix or its `T · R · S`. Cameras and `KHR_lights_punctual` lights are handed
//! over with their node's world transform and the file's parameters (§3.8: a camera looks
//! down its local −z with +y up).

use super::{load_error, material_name, read};
use crate::{
    CameraProjection, GltfMaterial, LoadedCamera, LoadedFile, MeshData, MeshError, MeshInstance,
    PunctualKind, PunctualLight, SurfaceMaterial, TextureRef, TextureSource, UvOrigin,
};
use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::mesh::{Mode, Semantic};
use ::gltf::{Accessor, Document, Node};
use glam::{Vec2, Vec3A};
use raycast_core::{Transform, TransformError};
use std::borrow::Cow;
use std::path::Path;

/// Accessors without a buffer view are zeros (§3.6.2.3); refuse to invent more than this.
const MAX_ZERO_BYTES: usize = 1 << 28;

/// GLB chunk types (§4.4.3).
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// Loads a `.gltf` or `.glb` file and the buffers it refers to.
pub(super) fn load(path: &Path) -> Result<LoadedFile, MeshError> {
    let file = path.display().to_string();
    let bytes = read(path)?;
    let (json, blob) = if bytes.starts_with(b"glTF") {
        split_glb(&bytes).map_err(|m| load_error(&file, m))?
    } else {
        (&bytes[..], None)
    };
    if json.starts_with(b"glTF") {
        return Err(load_error(&file, "GLB container nested in the JSON chunk"));
    }
    let doc = ::gltf::Gltf::from_slice(json)
        .map_err(|e| load_error(&file, describe(e)))?
        .document;
    let dir = path.parent().unwrap_or(Path::new(""));
    let buffers = Buffers::load(&doc, blob, dir, &file)?;

    let mut images = vec![None; doc.images().len()];
    let materials = doc
        .materials()
        .map(|m| {
            let texture = match m.pbr_metallic_roughness().base_color_texture() {
                Some(info) => Some(buffers.image(&info.texture().source(), dir, &mut images)?),
                None => None,
            };
            Ok(material(
                &m,
                texture.map(|source| TextureRef {
                    source,
                    referrer: path.to_path_buf(),
                }),
            ))
        })
        .collect::<Result<_, MeshError>>()?;
    // Every triangle primitive is one MeshData; `by_mesh[m]` lists those of glTF mesh `m`.
    let mut meshes = Vec::new();
    let mut by_mesh = Vec::with_capacity(doc.meshes().len());
    for mesh in doc.meshes() {
        let mut ids = Vec::new();
        let many = mesh.primitives().len() > 1;
        for prim in mesh.primitives() {
            let base = mesh
                .name()
                .map_or_else(|| format!("mesh{}", mesh.index()), str::to_owned);
            let name = if many {
                format!("{base}/{}", prim.index())
            } else {
                base
            };
            if let Some(data) = buffers.primitive(&prim, name)? {
                ids.push(meshes.len());
                meshes.push(data);
            }
        }
        by_mesh.push(ids);
    }

    let mut out = LoadedFile {
        meshes,
        materials,
        instances: Vec::new(),
        cameras: Vec::new(),
        lights: Vec::new(),
        uv_origin: UvOrigin::TopLeft,
    };
    flatten(&doc, &by_mesh, &mut out, &file)?;
    if doc.nodes().len() == 0 {
        // A file of bare meshes: place each once.
        out.instances = (0..out.meshes.len())
            .map(|mesh| MeshInstance {
                mesh,
                transform: Transform::IDENTITY,
            })
            .collect();
    }
    Ok(out)
}

/// The JSON and optional BIN chunks of a GLB file.
fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), String> {
    let word = |at: usize| -> Option<u32> {
        let b = bytes.get(at..at.checked_add(4)?)?;
        Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err("GLB header truncated".into());
    };
    if version != 2 {
        return Err(format!("GLB version {version}, only 2 is supported"));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(format!(
            "GLB truncated: header says {length} bytes, the file has {}",
            bytes.len()
        ));
    }
    let bytes = &bytes[..length];
    let (mut at, mut json, mut bin) = (12usize, None, None);
    while at < bytes.len() {
        let (Some(len), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(format!("GLB chunk header at byte {at} truncated"));
        };
        let start = at + 8;
        let Some(chunk) = start
            .checked_add(len as usize)
            .and_then(|end| bytes.get(start..end))
        else {
            return Err(format!(
                "GLB chunk at byte {at} claims {len} bytes past the end of the file"
            ));
        };
        match kind {
            CHUNK_JSON if json.is_none() => json = Some(chunk),
            CHUNK_BIN if bin.is_none() => bin = Some(chunk),
            _ => {} // Unknown chunks are skipped (§4.4.3.3).
        }
        // Chunks are padded to 4 bytes.
        at = start + (len as usize).next_multiple_of(4);
    }
    json.map(|j| (j, bin))
        .ok_or_else(|| "GLB has no JSON chunk".into())
}

/// gltf's error, with validation paths spelt out.
fn describe(e: ::gltf::Error) -> String {
    match e {
        ::gltf::Error::Validation(list) => {
            let items: Vec<String> = list
                .iter()
                .take(4)
                .map(|(path, err)| format!("{path}: {err}"))
                .collect();
            let more = if list.len() > 4 {
                format!(" (and {} more)", list.len() - 4)
            } else {
                String::new()
            };
            format!("invalid glTF: {}{more}", items.join("; "))
        }
        e => format!("invalid glTF: {e}"),
    }
}

/// The bytes of every buffer, checked to be at least as long as declared.
struct Buffers<'a> {
    data: Vec<Cow<'a, [u8]>>,
    file: &'a str,
}

impl<'a> Buffers<'a> {
    fn load(
        doc: &Document,
        blob: Option<&'a [u8]>,
        dir: &Path,
        file: &'a str,
    ) -> Result<Self, MeshError> {
        let mut data = Vec::with_capacity(doc.buffers().len());
        for buffer in doc.buffers() {
            let i = buffer.index();
            let bytes: Cow<'a, [u8]> = match buffer.source() {
                ::gltf::buffer::Source::Bin => Cow::Borrowed(blob.ok_or_else(|| {
                    load_error(
                        file,
                        format!("buffer {i} refers to a missing GLB BIN chunk"),
                    )
                })?),
                ::gltf::buffer::Source::Uri(uri) => Cow::Owned(
                    fetch(uri, dir).map_err(|m| load_error(file, format!("buffer {i}: {m}")))?,
                ),
            };
            if bytes.len() < buffer.length() {
                let msg = format!(
                    "buffer {i} declares {} bytes but has {}",
                    buffer.length(),
                    bytes.len()
                );
                return Err(load_error(file, msg));
            }
            data.push(bytes);
        }
        Ok(Self { data, file })
    }

    fn err(&self, message: String) -> MeshError {
        load_error(self.file, message)
    }

    /// The bytes of a buffer view.
    fn view(&self, view: &::gltf::buffer::View) -> Result<&[u8], MeshError> {
        let buffer = &self.data[view.buffer().index()];
        let end = view.offset().checked_add(view.length());
        end.and_then(|end| buffer.get(view.offset()..end))
            .ok_or_else(|| {
                self.err(format!(
                    "buffer view {} lies outside buffer {}",
                    view.index(),
                    view.buffer().index()
                ))
            })
    }

    /// The accessor's elements, tightly packed, with sparse substitutions applied.
    fn packed(&self, acc: &Accessor) -> Result<Vec<u8>, MeshError> {
        let (elem, count, i) = (acc.size(), acc.count(), acc.index());
        let total = count
            .checked_mul(elem)
            .ok_or_else(|| self.err(format!("accessor {i} is too large")))?;
        let mut out = match acc.view() {
            Some(view) => {
                let bytes = self.view(&view)?;
                let stride = view.stride().unwrap_or(elem);
                if stride < elem {
                    return Err(self.err(format!(
                        "accessor {i}: byte stride {stride} is less than its element size {elem}"
                    )));
                }
                let end = match count {
                    0 => Some(0),
                    _ => (count - 1)
                        .checked_mul(stride)
                        .and_then(|s| s.checked_add(acc.offset())?.checked_add(elem)),
                };
                if end.is_none_or(|end| end > bytes.len()) {
                    return Err(self.err(format!(
                        "accessor {i} reads past the end of buffer view {}",
                        view.index()
                    )));
                }
                let mut out = Vec::with_capacity(total);
                for k in 0..count {
                    let at = acc.offset() + k * stride;
                    out.extend_from_slice(&bytes[at..at + elem]);
                }
                out
            }
            None if total <= MAX_ZERO_BYTES => vec![0; total],
            None => return Err(self.err(format!("accessor {i} has no data and {count} elements"))),
        };
        if let Some(sparse) = acc.sparse() {
            let n = sparse.count();
            let (ind, val) = (sparse.indices(), sparse.values());
            let isize_ = ind.index_type().size();
            let slice = |view, offset: usize, len: Option<usize>| -> Result<Vec<u8>, MeshError> {
                let bytes = self.view(&view)?;
                len.and_then(|l| bytes.get(offset..offset.checked_add(l)?))
                    .map(<[u8]>::to_vec)
                    .ok_or_else(|| {
                        self.err(format!(
                            "accessor {i}: sparse data reads past its buffer view"
                        ))
                    })
            };
            let indices = slice(ind.view(), ind.offset(), n.checked_mul(isize_))?;
            let values = slice(val.view(), val.offset(), n.checked_mul(elem))?;
            for (k, value) in values.chunks_exact(elem).enumerate() {
                let at = decode_uint(&indices[k * isize_..(k + 1) * isize_]) as usize;
                let dst = at.checked_mul(elem).and_then(|s| out.get_mut(s..s + elem));
                let Some(dst) = dst else {
                    return Err(self.err(format!(
                        "accessor {i}: sparse index {at} is past its {count} elements"
                    )));
                };
                dst.copy_from_slice(value);
            }
        }
        Ok(out)
    }

    /// The source of image `image` (glTF 2.0 "Images": a buffer view, or a URI, `data:` or
    /// relative),
    /// read once into `cache`. Files are named, not read: decoding is the caller's business.
    fn image(
        &self,
        image: &::gltf::image::Image,
        dir: &Path,
        cache: &mut [Option<TextureSource>],
    ) -> Result<TextureSource, MeshError> {
        let i = image.index();
        if let Some(Some(done)) = cache.get(i) {
            return Ok(done.clone());
        }
        let label = image
            .name()
            .map_or_else(|| format!("image {i}"), |n| format!("image {i} \"{n}\""));
        let embedded = |bytes: &[u8], mime: Option<&str>| TextureSource::Embedded {
            bytes: bytes.into(),
            mime: mime.map(str::to_owned),
            label: label.clone(),
        };
        let source = match image.source() {
            ::gltf::image::Source::View { view, mime_type } => {
                embedded(self.view(&view)?, Some(mime_type))
            }
            ::gltf::image::Source::Uri { uri, mime_type } if uri.starts_with("data:") => {
                let bytes = fetch(uri, dir).map_err(|m| self.err(format!("{label}: {m}")))?;
                // A data URI carries its own type: `data:image/png;base64,...`.
                let declared = uri[5..].split([';', ',']).next().filter(|t| !t.is_empty());
                embedded(&bytes, mime_type.or(declared))
            }
            ::gltf::image::Source::Uri { uri, .. } => {
                if uri.contains("://") {
                    return Err(
                        self.err(format!("{label}: URI `{uri}` is not a relative file path"))
                    );
                }
                let name = percent_decode(uri)
                    .ok_or_else(|| self.err(format!("{label}: URI `{uri}` has a bad %-escape")))?;
                TextureSource::File(dir.join(name))
            }
        };
        if let Some(slot) = cache.get_mut(i) {
            *slot = Some(source.clone());
        }
        Ok(source)
    }

    /// A float attribute of `N` components (normalised integers as the spec maps them).
    fn floats<const N: usize>(
        &self,
        acc: &Accessor,
        what: &str,
    ) -> Result<Vec<[f32; N]>, MeshError> {
        if acc.dimensions().multiplicity() != N {
            return Err(self.err(format!(
                "{what} accessor {} has {:?} elements, expected {N} components",
                acc.index(),
                acc.dimensions()
            )));
        }
        let (ty, normalized) = (acc.data_type(), acc.normalized());
        if ty == DataType::U32 {
            return Err(self.err(format!(
                "{what} accessor {} has 32-bit integer components",
                acc.index()
            )));
        }
        let bytes = self.packed(acc)?;
        let comp = ty.size();
        let mut out = Vec::with_capacity(acc.count());
        for elem in bytes.chunks_exact(comp * N) {
            out.push(std::array::from_fn(|c| {
                decode_float(&elem[c * comp..(c + 1) * comp], ty, normalized)
            }));
        }
        Ok(out)
    }

    /// An index accessor: unsigned scalars of 8, 16 or 32 bits.
    fn indices(&self, acc: &Accessor) -> Result<Vec<u32>, MeshError> {
        let ty = acc.data_type();
        if acc.dimensions() != Dimensions::Scalar
            || !matches!(ty, DataType::U8 | DataType::U16 | DataType::U32)
        {
            let msg = format!(
                "index accessor {} is {:?} {:?}, expected unsigned scalars",
                acc.index(),
                acc.dimensions(),
                ty
            );
            return Err(self.err(msg));
        }
        Ok(self
            .packed(acc)?
            .chunks_exact(ty.size())
            .map(decode_uint)
            .collect())
    }

    /// One primitive as [`MeshData`]; `None` for points and lines.
    fn primitive(
        &self,
        prim: &::gltf::Primitive,
        name: String,
    ) -> Result<Option<MeshData>, MeshError> {
        let mode = prim.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            return Ok(None);
        }
        let Some(pos) = prim.get(&Semantic::Positions) else {
            return Err(self.err(format!("mesh `{name}` has no POSITION attribute")));
        };
        let positions: Vec<Vec3A> = self
            .floats::<3>(&pos, "POSITION")?
            .into_iter()
            .map(Vec3A::from_array)
            .collect();
        let corners = match prim.indices() {
            Some(acc) => self.indices(&acc)?,
            None => {
                let n = u32::try_from(positions.len())
                    .map_err(|_| self.err(format!("mesh `{name}` has too many vertices")))?;
                (0..n).collect()
            }
        };
        let indices = triangles(&corners, mode).ok_or_else(|| {
            self.err(format!(
                "mesh `{name}`: {} indices do not make whole triangles",
                corners.len()
            ))
        })?;
        let normals = match prim.get(&Semantic::Normals) {
            Some(acc) => Some(
                self.floats::<3>(&acc, "NORMAL")?
                    .into_iter()
                    .map(Vec3A::from_array)
                    .collect(),
            ),
            None => None,
        };
        // The uv set the base-colour texture reads (its `textureInfo.texCoord`), else the first.
        let set = prim
            .material()
            .pbr_metallic_roughness()
            .base_color_texture()
            .map_or(0, |t| t.tex_coord());
        let uv_acc = prim
            .get(&Semantic::TexCoords(set))
            .or_else(|| prim.get(&Semantic::TexCoords(0)));
        let uvs = match uv_acc {
            Some(acc) => Some(
                self.floats::<2>(&acc, "TEXCOORD")?
                    .into_iter()
                    .map(Vec2::from_array)
                    .collect(),
            ),
            None => None,
        };
        Ok(Some(MeshData {
            name,
            positions,
            indices,
            normals,
            uvs,
            material: prim.material().index(),
        }))
    }
}

/// Triangles from a primitive's index list (§3.7.2.1 topology), `None` when a
/// `TRIANGLES` list is not a multiple of three.
fn triangles(c: &[u32], mode: Mode) -> Option<Vec<[u32; 3]>> {
    match mode {
        Mode::Triangles => c
            .len()
            .is_multiple_of(3)
            .then(|| c.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()),
        // Every other strip triangle swaps its first two corners to keep the winding.
        Mode::TriangleStrip => Some(
            (0..c.len().saturating_sub(2))
                .map(|i| {
                    if i % 2 == 0 {
                        [c[i], c[i + 1], c[i + 2]]
                    } else {
                        [c[i + 1], c[i], c[i + 2]]
                    }
                })
                .collect(),
        ),
        Mode::TriangleFan => Some(
            (1..c.len().saturating_sub(1))
                .map(|i| [c[0], c[i], c[i + 1]])
                .collect(),
        ),
        _ => None,
    }
}

/// A little-endian unsigned integer of 1, 2 or 4 bytes.
#[inline]
fn decode_uint(b: &[u8]) -> u32 {
    match *b {
        [x] => x.into(),
        [a, b] => u16::from_le_bytes([a, b]).into(),
        [a, b, c, d] => u32::from_le_bytes([a, b, c, d]),
        _ => 0,
    }
}

/// One component as f32; normalised integers by the spec's `max(c / (2^(n−1) − 1), −1)`
/// (signed) and `c / (2^n − 1)` (unsigned).
#[inline]
fn decode_float(b: &[u8], ty: DataType, normalized: bool) -> f32 {
    let (value, scale) = match (ty, b) {
        (DataType::F32, &[a, b, c, d]) => return f32::from_le_bytes([a, b, c, d]),
        (DataType::I8, &[a]) => (f32::from(a as i8), 127.0),
        (DataType::U8, &[a]) => (f32::from(a), 255.0),
        (DataType::I16, &[a, b]) => (f32::from(i16::from_le_bytes([a, b])), 32767.0),
        (DataType::U16, &[a, b]) => (f32::from(u16::from_le_bytes([a, b])), 65535.0),
        _ => return f32::NAN,
    };
    if normalized {
        (value / scale).max(-1.0)
    } else {
        value
    }
}

/// A buffer URI: a base64 `data:` URI or a path relative to the glTF file.
fn fetch(uri: &str, dir: &Path) -> Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest.split_once(',').ok_or("data URI without a comma")?;
        if !header.ends_with(";base64") {
            return Err(format!("data URI `data:{header},…` is not base64"));
        }
        return base64(payload).ok_or_else(|| "data URI holds invalid base64".into());
    }
    if uri.contains("://") {
        return Err(format!("URI `{uri}` is not a relative file path"));
    }
    let path =
        dir.join(percent_decode(uri).ok_or_else(|| format!("URI `{uri}` has a bad %-escape"))?);
    std::fs::read(&path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))
}

/// RFC 3986 percent-decoding of a relative URI.
fn percent_decode(s: &str) -> Option<String> {
    let mut out = Vec::with_capacity(s.len());
    let mut bytes = s.bytes();
    while let Some(b) = bytes.next() {
        if b == b'%' {
            let hex = [bytes.next()?, bytes.next()?];
            out.push(u8::from_str_radix(std::str::from_utf8(&hex).ok()?, 16).ok()?);
        } else {
            out.push(b);
        }
    }
    String::from_utf8(out).ok()
}

/// Standard base64 (RFC 4648 §4), padding optional, whitespace not allowed.
fn base64(s: &str) -> Option<Vec<u8>> {
    let s = s.trim_end_matches('=');
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let (mut acc, mut bits) = (0u32, 0u32);
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        };
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    // A lone trailing character carries fewer than 8 bits: not valid base64.
    (bits < 6).then_some(out)
}

/// A glTF material's metallic-roughness parameters as the file states them (the `gltf`
/// crate fills the specification's defaults for omitted properties).
fn material(m: &::gltf::Material, texture: Option<TextureRef>) -> SurfaceMaterial {
    let pbr = m.pbr_metallic_roughness();
    SurfaceMaterial::Gltf(GltfMaterial {
        name: material_name(m.name(), m.index().unwrap_or(0)),
        base_color_factor: pbr.base_color_factor(),
        metallic_factor: pbr.metallic_factor(),
        roughness_factor: pbr.roughness_factor(),
        emissive_factor: m.emissive_factor(),
        base_color_texture: texture,
    })
}

/// Walks the scene's node trees, placing meshes and cameras in world space.
fn flatten(
    doc: &Document,
    by_mesh: &[Vec<usize>],
    out: &mut LoadedFile,
    file: &str,
) -> Result<(), MeshError> {
    let roots: Vec<Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            // No scene: every node that is no other node's child is a root.
            let mut child = vec![false; doc.nodes().len()];
            doc.nodes()
                .flat_map(|n| n.children())
                .for_each(|c| child[c.index()] = true);
            doc.nodes().filter(|n| !child[n.index()]).collect()
        }
    };
    // glTF node graphs are disjoint trees; a node reached twice means a cycle or a shared
    // child, both invalid, and both would make the walk loop or blow up.
    let mut seen = vec![false; doc.nodes().len()];
    let mut stack: Vec<(Node, Transform)> = roots
        .into_iter()
        .rev()
        .map(|n| (n, Transform::IDENTITY))
        .collect();
    while let Some((node, parent)) = stack.pop() {
        let i = node.index();
        if std::mem::replace(&mut seen[i], true) {
            return Err(load_error(
                file,
                format!("node {i} is reached twice: the node graph is not a tree"),
            ));
        }
        let m = node.transform().matrix();
        let rows = std::array::from_fn(|k| m[k % 4][k / 4]);
        let local = match Transform::try_from_rows(rows) {
            Ok(t) => t,
            // A zero scale hides the subtree: nothing in it can be hit.
            Err(TransformError::Singular) => continue,
            Err(e) => return Err(load_error(file, format!("node {i}: bad transform: {e}"))),
        };
        let world = parent.then_after(&local);
        if let Some(mesh) = node.mesh() {
            out.instances
                .extend(by_mesh[mesh.index()].iter().map(|&mesh| MeshInstance {
                    mesh,
                    transform: world,
                }));
        }
        if let Some(camera) = node.camera() {
            let projection = match camera.projection() {
                ::gltf::camera::Projection::Perspective(p) => CameraProjection::Perspective {
                    yfov: p.yfov(),
                    aspect_ratio: p.aspect_ratio(),
                    znear: p.znear(),
                    zfar: p.zfar(),
                },
                ::gltf::camera::Projection::Orthographic(o) => CameraProjection::Orthographic {
                    xmag: o.xmag(),
                    ymag: o.ymag(),
                    znear: o.znear(),
                    zfar: o.zfar(),
                },
            };
            out.cameras.push(LoadedCamera {
                name: camera.name().map(str::to_owned),
                transform: world,
                projection,
            });
        }
        if let Some(light) = node.light() {
            use ::gltf::khr_lights_punctual::Kind;
            let kind = match light.kind() {
                Kind::Directional => PunctualKind::Directional,
                Kind::Point => PunctualKind::Point,
                Kind::Spot {
                    inner_cone_angle,
                    outer_cone_angle,
                } => PunctualKind::Spot {
                    inner_cone_angle,
                    outer_cone_angle,
                },
            };
            out.lights.push(PunctualLight {
                name: light.name().map(str::to_owned),
                transform: world,
                color: light.color(),
                intensity: light.intensity(),
                range: light.range(),
                kind,
            });
        }
        // Reversed onto the stack, so children are visited in file order (a pre-order walk:
        // the "first camera" is the first one the node tree lists).
        let children: Vec<Node> = node.children().collect();
        stack.extend(children.into_iter().rev().map(|c| (c, world)));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_rfc4648_vectors() {
        for (enc, dec) in [
            ("", ""),
            ("Zg==", "f"),
            ("Zm8=", "fo"),
            ("Zm9v", "foo"),
            ("Zm9vYmFy", "foobar"),
            ("Zm9vYg", "foob"),
        ] {
            assert_eq!(base64(enc).as_deref(), Some(dec.as_bytes()), "{enc}");
        }
        assert_eq!(base64("Zm9v!"), None);
        assert_eq!(base64("Z"), None);
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("a%20b.bin").as_deref(), Some("a b.bin"));
        assert_eq!(percent_decode("a%2"), None);
        assert_eq!(percent_decode("a%zz"), None);
    }

    #[test]
    fn strips_and_fans_keep_winding() {
        let c = [0, 1, 2, 3, 4];
        assert_eq!(
            triangles(&c, Mode::TriangleStrip).unwrap(),
            vec![[0, 1, 2], [2, 1, 3], [2, 3, 4]]
        );
        assert_eq!(
            triangles(&c, Mode::TriangleFan).unwrap(),
            vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]
        );
        assert_eq!(triangles(&c, Mode::Triangles), None);
        assert!(triangles(&c[..2], Mode::TriangleStrip).unwrap().is_empty());
    }

    #[test]
    fn normalised_components_follow_the_spec() {
        assert_eq!(decode_float(&[0x81], DataType::I8, true), -1.0);
        assert_eq!(decode_float(&[0x80], DataType::I8, true), -1.0);
        assert_eq!(decode_float(&[255], DataType::U8, true), 1.0);
        assert_eq!(decode_float(&[255, 255], DataType::U16, true), 1.0);
        assert_eq!(decode_float(&[7, 0], DataType::I16, false), 7.0);
        assert_eq!(
            decode_float(&1.5f32.to_le_bytes(), DataType::F32, false),
            1.5
        );
    }

    #[test]
    fn glb_container_is_checked() {
        assert!(split_glb(b"glTF\x02\0\0\0").is_err());
        let mut glb = b"glTF\x02\0\0\0\x18\0\0\0".to_vec();
        glb.extend_from_slice(&4u32.to_le_bytes());
        glb.extend_from_slice(&CHUNK_JSON.to_le_bytes());
        glb.extend_from_slice(b"{}  ");
        let (json, bin) = split_glb(&glb).unwrap();
        assert_eq!((json, bin), (&b"{}  "[..], None));
        glb[12] = 200; // The chunk now claims more bytes than exist.
        assert!(split_glb(&glb).unwrap_err().contains("past the end"));
        glb[8] = 0xff; // The header claims more bytes than exist.
        assert!(split_glb(&glb).unwrap_err().contains("truncated"));
    }
}
