//! Checking a [`SceneDesc`] and compiling it into a [`raycast_render::World`].

use crate::desc::{
    BoundsDesc, CameraKind, CurveName, GroupDesc, IntegratorName, LightKind, ObjectDesc, SceneDesc,
    ShapeKind, V3,
};
use crate::error::Source;
use crate::geometry::{Component, Geometry, Object, Placed};
use crate::{SceneError, shapes};
use glam::{Vec3, Vec3A};
use raycast_core::{Aabb, Accuracy, Intersect, Transform};
use raycast_render::{
    Camera, CameraError, Curve, Integrator, Light, Material, Phong, RenderSettings, ToneMap, World,
};
use raycast_render::{Filter, ObjectId};
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Film settings from `[film]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmSettings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// PNG tone map.
    pub tone: ToneMap,
    /// Pixel filter, from `[render] filter`.
    pub filter: Filter,
}

/// What one `[[object]]` became, for `raycast info`.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectInfo {
    /// The `shape` key.
    pub kind: &'static str,
    /// World-space bounds ([`Aabb::INFINITE`] for planes).
    pub bounds: Aabb,
}

/// A compiled scene: the world to render, its film settings and a summary of its objects.
#[derive(Debug)]
pub struct Scene {
    /// What the renderer needs.
    pub world: World<Geometry>,
    /// Image size, samples and tone map.
    pub film: FilmSettings,
    /// One entry per object, in file order (the `object_id` order).
    pub objects: Vec<ObjectInfo>,
    /// Mesh files loaded (each once, however many objects use it), with their triangle counts.
    pub mesh_files: Vec<(PathBuf, usize)>,
    /// What each part of the compiled scene costs: the top level first, then mesh files,
    /// fluids and CSG trees in the order they were built.
    pub components: Vec<Component>,
    /// The crate features this scene needs (`shapes`, `mesh`, `obj`, `gltf`, `csg`,
    /// `fluid`, `exr`).
    pub features: std::collections::BTreeSet<&'static str>,
    /// Each CSG node's count of queries it could not answer, by key path.
    csg_counters: Vec<(String, crate::features::CsgCounter)>,
    /// The frame the scene's frame patterns (a fluid's `particles = "f_{:04}.bgeo"`) were
    /// read at; `None` when it has none (see [`crate::frames`]).
    pub frame: Option<u64>,
}

/// What a caller sets over a scene file: variables (`key=value` pairs, as `-D` gives
/// them; they win over the file's `[vars]`) and the speed/accuracy preset (in place of the
/// file's `[render] accuracy`; objects with their own `accuracy` keep it), and the frame
/// of a sequence.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// Variables by name, as text (`"0.5"`, `"[1, 0, 0]"`, `"\"red\""`).
    pub vars: Vec<(String, String)>,
    /// The whole scene's preset, over `[render] accuracy`.
    pub accuracy: Option<Accuracy>,
    /// The frame number the scene's frame patterns expand to ([`crate::frames`]); `None`
    /// reads frame 0.
    pub frame: Option<u64>,
}

/// The largest accepted image edge.
pub const MAX_SIZE: u32 = 16_384;
/// The largest accepted sample count.
pub const MAX_SPP: u32 = 65_536;

impl Scene {
    /// Reads and compiles the scene file at `path`, TOML or (when its name ends in `.json`)
    /// JSON; mesh paths are relative to its folder.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        Self::load_with(path, &Overrides::default())
    }

    /// [`Scene::load`] with what the command line sets over the file (`-D` variables and
    /// `--accuracy`).
    pub fn load_with(path: &Path, over: &Overrides) -> Result<Self, SceneError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|error| SceneError::Io {
            file: file.clone(),
            error,
        })?;
        let base = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
        Self::parse_with(&text, &file, &base, over)
    }

    /// Compiles scene `text`; `file` names it in errors (and a name ending in `.json` reads
    /// the text as the JSON form) and mesh paths are relative to `base`.
    pub fn parse(text: &str, file: &str, base: &Path) -> Result<Self, SceneError> {
        Self::parse_with(text, file, base, &Overrides::default())
    }

    /// [`Scene::parse`] with `over` set over the text (see [`Scene::load_with`]).
    pub fn parse_with(
        text: &str,
        file: &str,
        base: &Path,
        over: &Overrides,
    ) -> Result<Self, SceneError> {
        let json = (crate::json::is_json(file))
            .then(|| crate::json::to_toml(text, file))
            .transpose()?;
        let written = json
            .as_ref()
            .map_or_else(|| Source::new(file, text), |t| t.source(file, text));
        let substituted = crate::vars::substitute(&written, &over.vars)?;
        let src = match &substituted {
            None => written,
            Some((text, shifts)) => Source {
                text,
                shifts,
                ..written
            },
        };
        let desc: SceneDesc = toml::from_str(src.text).map_err(|e| src.toml_error(&e))?;
        Compiler {
            src,
            base,
            meshes: HashMap::new(),
            textures: Vec::new(),
            texture_ids: HashMap::new(),
            csg_counters: Vec::new(),
            components: Vec::new(),
            features: Default::default(),
            accuracy: Accuracy::default(),
            frame: over.frame.unwrap_or(0),
            sequence: false,
        }
        .scene(&desc, over.accuracy)
    }

    /// The CSG trees that could not answer some queries since the scene was built (a ray
    /// crossed more than [`raycast_core::MAX_CROSSINGS`] boundaries of one tree, so the
    /// crossing list could not be completed and the query reported a miss), as `(key path,
    /// count)`. A renderer's caller checks this after a frame: a non-empty list means the
    /// image is wrong where those rays went.
    #[must_use]
    pub fn incomplete_csg_rays(&self) -> Vec<(String, u64)> {
        self.csg_counters
            .iter()
            .map(|(k, c)| (k.clone(), c.get()))
            .filter(|(_, n)| *n > 0)
            .collect()
    }

    /// Render settings for this scene's film (all cores, default tiles).
    #[must_use]
    pub fn render_settings(&self) -> RenderSettings {
        RenderSettings {
            width: self.film.width,
            height: self.film.height,
            spp: self.film.spp,
            filter: self.film.filter,
            ..Default::default()
        }
    }
}

/// What placing groups reads: the groups, their names, and the scene's named materials.
struct GroupScope<'d> {
    descs: &'d [Spanned<GroupDesc>],
    by_name: HashMap<&'d str, usize>,
    names: HashMap<&'d str, u32>,
    materials: Vec<Material>,
}

/// A group placement being built: its members with their first primitive ids, the
/// materials by primitive, the groups being expanded (to find cycles) and those seen.
struct Placement {
    members: Vec<(Object, u32)>,
    parts: shapes::Parts,
    next_prim: u32,
    stack: Vec<usize>,
    seen: Vec<bool>,
}

impl Placement {
    fn new(groups: usize) -> Self {
        Self {
            members: Vec::new(),
            parts: Vec::new(),
            next_prim: 0,
            stack: Vec::new(),
            seen: vec![false; groups],
        }
    }
}

pub(crate) struct Compiler<'a> {
    pub src: Source<'a>,
    pub base: &'a Path,
    /// Mesh files already loaded, by resolved path and accuracy: instances share them.
    pub meshes: HashMap<(PathBuf, Accuracy), shapes::SharedMesh>,
    /// Textures loaded by materials, in `World::textures` order.
    pub textures: Vec<raycast_render::Texture>,
    /// Where each image already loaded sits in `textures`.
    pub texture_ids: HashMap<crate::texture::TextureKey, u32>,
    /// The CSG nodes built, by key path, with their incomplete-query counts.
    pub csg_counters: Vec<(String, crate::features::CsgCounter)>,
    /// What the parts built so far cost, in build order.
    pub components: Vec<Component>,
    /// The crate features the scene needs.
    pub features: std::collections::BTreeSet<&'static str>,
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

impl<'a> Compiler<'a> {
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

    /// A finite number or vector.
    pub fn finite<T: Finite>(&self, v: &Spanned<T>, key: &str) -> Result<T::Out, SceneError> {
        v.get_ref()
            .finite()
            .ok_or_else(|| self.err(v.span(), key, "must be finite (no nan or inf)"))
    }

    /// A finite, non-negative colour.
    pub(crate) fn colour(&self, v: &Spanned<V3>, key: &str) -> Result<Vec3, SceneError> {
        let c: Vec3 = self.finite(v, key)?.into();
        if c.min_element() < 0.0 {
            return Err(self.err(v.span(), key, "must not be negative"));
        }
        Ok(c)
    }

    fn scene(mut self, d: &SceneDesc, accuracy: Option<Accuracy>) -> Result<Scene, SceneError> {
        self.accuracy = match (accuracy, &d.render.accuracy) {
            (Some(a), _) => a,
            (None, None) => Accuracy::default(),
            (None, Some(a)) => Accuracy::from_name(a.get_ref()).ok_or_else(|| {
                self.err(
                    a.span(),
                    "render.accuracy",
                    format!(
                        "unknown accuracy \"{}\" (use \"fast\", \"robust\", \"exact\")",
                        a.get_ref()
                    ),
                )
            })?,
        };
        let camera = self.camera(&d.camera)?;
        let film = self.film(d)?;
        let (mut materials, names) = self.materials(d)?;
        let lights = d
            .light
            .iter()
            .enumerate()
            .map(|(k, l)| self.light(k, l))
            .collect::<Result<Vec<_>, _>>()?;
        let scope = GroupScope {
            descs: &d.group,
            by_name: self.groups(d)?,
            names: names.clone(),
            materials: materials.clone(),
        };
        let mut entries = Vec::with_capacity(d.object.len());
        let mut object_materials = Vec::with_capacity(d.object.len());
        let mut prim_materials = Vec::with_capacity(d.object.len());
        let mut objects = Vec::with_capacity(d.object.len());
        let mut expanded = vec![false; d.group.len()];
        for (k, o) in d.object.iter().enumerate() {
            let at = format!("object[{k}]");
            let id = ObjectId(k as u32);
            let (parts, bounds) = if o.get_ref().instance.is_some() {
                let mut placement = Placement::new(d.group.len());
                self.place_group(&at, o, None, &scope, &mut placement)?;
                for (e, seen) in expanded.iter_mut().zip(&placement.seen) {
                    *e |= *seen;
                }
                let bounds =
                    (placement.members.iter()).fold(Aabb::EMPTY, |b, (m, _)| b.union(m.bounds()));
                entries.extend(placement.members.into_iter().map(|(object, first)| Placed {
                    id,
                    first_prim: Some(first),
                    object,
                }));
                (placement.parts, bounds)
            } else {
                let (object, parts) = self.object(&at, o, None)?;
                let bounds = object.bounds();
                entries.push(Placed {
                    id,
                    first_prim: None,
                    object,
                });
                (parts, bounds)
            };
            let material = match &o.get_ref().material {
                None => u32::MAX,
                Some(m) => self.material_index(&names, m, &format!("{at}.material"))?,
            };
            // A mesh object without a `material` key takes its file's materials, part by
            // part; parts the file leaves bare get the default. A placed group's members
            // bring theirs the same way.
            prim_materials.push(if o.get_ref().material.is_none() {
                parts
                    .into_iter()
                    .map(|(first, m)| {
                        // Equal materials share one entry (a group placed many times brings
                        // its members' materials each time).
                        let index = m.map_or(u32::MAX, |m| {
                            materials.iter().position(|x| *x == m).unwrap_or_else(|| {
                                materials.push(m);
                                materials.len() - 1
                            }) as u32
                        });
                        (first, index)
                    })
                    .collect()
            } else {
                Vec::new()
            });
            objects.push(ObjectInfo {
                kind: o.get_ref().kind_name(),
                bounds,
            });
            object_materials.push(material);
        }
        // Groups no object places are still checked, so their mistakes do not wait.
        for g in (0..d.group.len()).filter(|&g| !expanded[g]) {
            self.expand_group(g, None, &scope, &mut Placement::new(d.group.len()))?;
        }
        let r = &d.render;
        let background = r
            .background
            .as_ref()
            .map_or(Ok(Vec3::ZERO), |c| self.colour(c, "render.background"))?;
        let ambient = r
            .ambient
            .as_ref()
            .map_or(Ok(Vec3::splat(0.1)), |c| self.colour(c, "render.ambient"))?;
        let integrator = r.integrator.map(|i| match i {
            IntegratorName::Phong => Integrator::Phong,
            IntegratorName::Normals => Integrator::Normals,
            IntegratorName::Cast => Integrator::Cast,
            IntegratorName::Whitted => Integrator::Whitted,
            IntegratorName::Path => Integrator::Path,
        });
        let geometry = Geometry::from_entries(entries);
        let mut components = vec![geometry.component()];
        components.append(&mut self.components);
        let mut world = World::new(camera, geometry);
        world.path = self.path_settings(r)?;
        world.environment = self.environment(d)?;
        if (d.environment.as_ref()).is_some_and(|e| e.get_ref().map.is_some()) {
            self.features.insert("exr");
        }
        world.area_lights = self.area_lights(d, &materials, &object_materials, &prim_materials)?;
        world.textures = std::mem::take(&mut self.textures);
        world.materials = materials;
        world.object_materials = object_materials;
        world.prim_materials = prim_materials;
        world.lights = lights;
        world.background = background;
        world.ambient = ambient;
        world.integrator = integrator.unwrap_or(if world.is_phong_only() {
            Integrator::Phong
        } else {
            Integrator::Path
        });
        let mut mesh_files: Vec<(PathBuf, usize)> = self
            .meshes
            .iter()
            .map(|((path, _), m)| (path.clone(), m.triangle_count()))
            .collect();
        mesh_files.sort();
        Ok(Scene {
            world,
            film,
            objects,
            mesh_files,
            components,
            features: std::mem::take(&mut self.features),
            csg_counters: std::mem::take(&mut self.csg_counters),
            frame: self.sequence.then_some(self.frame),
        })
    }

    /// The index of the material named by `m` (at key `key`), or an error listing the known
    /// names.
    fn material_index(
        &self,
        names: &HashMap<&str, u32>,
        m: &Spanned<String>,
        key: &str,
    ) -> Result<u32, SceneError> {
        names.get(m.get_ref().as_str()).copied().ok_or_else(|| {
            let mut known: Vec<&str> = names.keys().copied().collect();
            known.sort_unstable();
            let known = if known.is_empty() {
                "none are defined".to_owned()
            } else {
                known.join(", ")
            };
            self.err(
                m.span(),
                key,
                format!("no material named \"{}\" (known: {known})", m.get_ref()),
            )
        })
    }

    /// The groups by name; a name given twice is an error at its second place.
    fn groups<'d>(&self, d: &'d SceneDesc) -> Result<HashMap<&'d str, usize>, SceneError> {
        let mut by_name = HashMap::new();
        for (g, group) in d.group.iter().enumerate() {
            let name = &group.get_ref().name;
            if by_name.insert(name.get_ref().as_str(), g).is_some() {
                return Err(self.err(
                    name.span(),
                    format!("group[{g}].name"),
                    format!("a group named \"{}\" is defined twice", name.get_ref()),
                ));
            }
        }
        Ok(by_name)
    }

    /// Places the group that object `o` (at key path `at`, with `instance = "name"`)
    /// names, after `outer`, into `out`.
    fn place_group(
        &mut self,
        at: &str,
        o: &Spanned<ObjectDesc>,
        outer: Option<Transform>,
        scope: &GroupScope<'_>,
        out: &mut Placement,
    ) -> Result<(), SceneError> {
        let d = o.get_ref();
        let Some(name) = &d.instance else {
            unreachable!("called for instances only")
        };
        // An instance has a transform and nothing else.
        let others = [
            ("shape", d.shape.as_ref().map(Spanned::span)),
            ("csg", d.csg.as_ref().map(Spanned::span)),
            ("material", d.material.as_ref().map(Spanned::span)),
            ("accuracy", d.accuracy.as_ref().map(Spanned::span)),
        ];
        let extra = (others.into_iter())
            .filter_map(|(k, sp)| sp.map(|sp| (k, sp)))
            .chain(d.present_keys())
            .chain(d.csg_keys())
            .next();
        if let Some((key, span)) = extra {
            return Err(self.err(
                span,
                format!("{at}.{key}"),
                "not a key of an instance (it takes `instance` and `transform`; the group's \
                 objects carry their own shapes and materials)",
            ));
        }
        let Some(&g) = scope.by_name.get(name.get_ref().as_str()) else {
            let mut known: Vec<&str> = scope.by_name.keys().copied().collect();
            known.sort_unstable();
            let known = if known.is_empty() {
                "none are defined".to_owned()
            } else {
                known.join(", ")
            };
            return Err(self.err(
                name.span(),
                format!("{at}.instance"),
                format!("no group named \"{}\" (known: {known})", name.get_ref()),
            ));
        };
        if out.stack.contains(&g) {
            let mut cycle: Vec<&str> = (out.stack.iter())
                .skip_while(|&&s| s != g)
                .map(|&s| scope.descs[s].get_ref().name.get_ref().as_str())
                .collect();
            cycle.push(name.get_ref());
            return Err(self.err(
                name.span(),
                format!("{at}.instance"),
                format!("groups place each other in a cycle: {}", cycle.join(" → ")),
            ));
        }
        let own = self.transform(at, d)?;
        let transform = match (outer, own) {
            (Some(a), Some(b)) => Some(a * b),
            (a, b) => a.or(b),
        };
        self.expand_group(g, transform, scope, out)
    }

    /// Builds group `g`'s objects placed by `transform` into `out` (their transforms
    /// composed with it once, here), numbering their primitives on from `out`'s.
    fn expand_group(
        &mut self,
        g: usize,
        transform: Option<Transform>,
        scope: &GroupScope<'_>,
        out: &mut Placement,
    ) -> Result<(), SceneError> {
        out.stack.push(g);
        out.seen[g] = true;
        for (m, member) in scope.descs[g].get_ref().objects.iter().enumerate() {
            let at = format!("group[{g}].objects[{m}]");
            if member.get_ref().instance.is_some() {
                self.place_group(&at, member, transform, scope, out)?;
                continue;
            }
            let (object, file_parts) = self.object(&at, member, transform)?;
            let first = out.next_prim;
            match &member.get_ref().material {
                Some(name) => {
                    let i = self.material_index(&scope.names, name, &format!("{at}.material"))?;
                    out.parts
                        .push((first, scope.materials.get(i as usize).copied()));
                }
                None if file_parts.is_empty() => out.parts.push((first, None)),
                None => (out.parts).extend(file_parts.into_iter().map(|(p, m)| (first + p, m))),
            }
            out.next_prim = first.saturating_add(object.prim_count());
            out.members.push((object, first));
        }
        out.stack.pop();
        Ok(())
    }

    fn camera(&self, c: &Spanned<crate::desc::CameraDesc>) -> Result<Camera, SceneError> {
        let d = c.get_ref();
        let eye = self.finite(&d.eye, "camera.eye")?;
        let look_at = self.finite(&d.look_at, "camera.look_at")?;
        let up =
            d.up.as_ref()
                .map_or(Ok(Vec3A::Y), |u| self.finite(u, "camera.up"))?;
        let fov_y = d
            .fov_y
            .as_ref()
            .map_or(Ok(40.0), |f| self.finite(f, "camera.fov_y"))?;
        let height = d
            .height
            .as_ref()
            .map(|h| self.finite(h, "camera.height"))
            .transpose()?;
        let cam = match d.kind {
            CameraKind::Perspective => Camera::perspective(eye, look_at, up, fov_y),
            CameraKind::Orthographic => {
                let h = height.ok_or_else(|| {
                    self.err(
                        c.span(),
                        "camera.height",
                        "missing: orthographic cameras need it",
                    )
                })?;
                Camera::orthographic(eye, look_at, up, h)
            }
        };
        cam.map_err(|e| {
            let (span, key, problem) = match e {
                CameraError::NoViewDirection => (
                    d.look_at.span(),
                    "camera.look_at",
                    "equals `eye`: no view direction".to_owned(),
                ),
                CameraError::UpParallel => (
                    d.up.as_ref().map_or(c.span(), Spanned::span),
                    "camera.up",
                    "is zero or parallel to the view direction".to_owned(),
                ),
                CameraError::FieldOfView(f) => (
                    d.fov_y.as_ref().map_or(c.span(), Spanned::span),
                    "camera.fov_y",
                    format!("must lie in (0, 180) degrees (got {f})"),
                ),
                CameraError::Height(h) => (
                    d.height.as_ref().map_or(c.span(), Spanned::span),
                    "camera.height",
                    format!("must be > 0 (got {h})"),
                ),
                CameraError::NotFinite(name) => {
                    (c.span(), "camera", format!("`{name}` must be finite"))
                }
            };
            self.err(span, key, problem)
        })
    }

    fn film(&self, d: &SceneDesc) -> Result<FilmSettings, SceneError> {
        let f = &d.film;
        let count = |v: &Option<Spanned<u32>>, key: &str, default: u32, max: u32| match v {
            None => Ok(default),
            Some(n) if (1..=max).contains(n.get_ref()) => Ok(*n.get_ref()),
            Some(n) => Err(self.err(
                n.span(),
                key,
                format!("must lie in 1..={max} (got {})", n.get_ref()),
            )),
        };
        let exposure = f
            .exposure
            .as_ref()
            .map_or(Ok(0.0), |e| self.finite(e, "film.exposure"))?;
        let curve = match f.tonemap {
            CurveName::Aces => Curve::Aces,
            CurveName::Reinhard => Curve::Reinhard,
        };
        Ok(FilmSettings {
            width: count(&f.width, "film.width", 640, MAX_SIZE)?,
            height: count(&f.height, "film.height", 480, MAX_SIZE)?,
            spp: count(&f.spp, "film.spp", 1, MAX_SPP)?,
            tone: ToneMap { exposure, curve },
            filter: d.render.filter.into(),
        })
    }

    fn materials<'d>(
        &mut self,
        d: &'d SceneDesc,
    ) -> Result<(Vec<Material>, HashMap<&'d str, u32>), SceneError> {
        let mut names = HashMap::new();
        let mut out = Vec::with_capacity(d.material.len());
        for (k, m) in d.material.iter().enumerate() {
            let key = |name: &str| format!("material[{k}].{name}");
            let span = m.span();
            let m = m.get_ref();
            let name = m.name.get_ref().as_str();
            if names.insert(name, out.len() as u32).is_some() {
                return Err(self.err(
                    m.name.span(),
                    key("name"),
                    format!("material \"{name}\" is defined twice"),
                ));
            }
            if m.kind != crate::desc::MaterialKind::Phong {
                out.push(self.light_material(k, m, span)?);
                continue;
            }
            self.only_keys(k, m)?;
            let diffuse_key = m.diffuse.as_ref().ok_or_else(|| {
                self.err(span, key("diffuse"), "missing: phong materials need it")
            })?;
            let diffuse = self.colour(diffuse_key, &key("diffuse"))?;
            let ambient = m
                .ambient
                .as_ref()
                .map_or(Ok(diffuse), |c| self.colour(c, &key("ambient")))?;
            let specular = m
                .specular
                .as_ref()
                .map_or(Ok(Vec3::ZERO), |c| self.colour(c, &key("specular")))?;
            let shininess = match &m.shininess {
                None => 32.0,
                Some(s) => {
                    let v = self.finite(s, &key("shininess"))?;
                    if v < 0.0 {
                        return Err(self.err(
                            s.span(),
                            key("shininess"),
                            format!("must be ≥ 0 (got {v})"),
                        ));
                    }
                    v
                }
            };
            let phong = Phong::new(ambient, diffuse, specular, shininess)
                .map_err(|e| self.err(diffuse_key.span(), key("diffuse"), e.to_string()))?;
            out.push(Material::Phong(phong));
        }
        Ok((out, names))
    }

    fn light(&self, k: usize, l: &Spanned<crate::desc::LightDesc>) -> Result<Light, SceneError> {
        let key = |name: &str| format!("light[{k}].{name}");
        let d = l.get_ref();
        let intensity = self.colour(&d.intensity, &key("intensity"))?;
        if d.kind == LightKind::Spot {
            return self.spot_light(k, l);
        }
        if let Some(v) = d.cone_deg.as_ref().or(d.falloff_deg.as_ref()) {
            return Err(self.err(
                v.span(),
                format!("light[{k}]"),
                "`cone_deg` and `falloff_deg` are keys of spot lights",
            ));
        }
        let (need, forbid, name) = match d.kind {
            LightKind::Point | LightKind::Spot => {
                (&d.position, &d.direction, ("position", "direction"))
            }
            LightKind::Directional => (&d.direction, &d.position, ("direction", "position")),
        };
        let kind = if d.kind == LightKind::Point {
            "point"
        } else {
            "directional"
        };
        if let Some(f) = forbid {
            return Err(self.err(f.span(), key(name.1), format!("not a key of {kind} lights")));
        }
        let v = need.as_ref().ok_or_else(|| {
            self.err(
                l.span(),
                key(name.0),
                format!("missing: {kind} lights need it"),
            )
        })?;
        let v3 = self.finite(v, &key(name.0))?;
        match d.kind {
            LightKind::Point | LightKind::Spot => Light::point(v3, intensity),
            LightKind::Directional => Light::directional(v3, intensity),
        }
        .map_err(|e| self.err(v.span(), key(name.0), e.problem()))
    }

    /// The transform of the object at key path `at`, if it has one.
    pub(crate) fn transform(
        &self,
        at: &str,
        o: &ObjectDesc,
    ) -> Result<Option<Transform>, SceneError> {
        let Some(t) = &o.transform else {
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
        let get = |v: &Option<Spanned<V3>>, name: &str, default: Vec3A| {
            v.as_ref()
                .map_or(Ok(default), |v| self.finite(v, &key(name)))
        };
        let translate = get(&d.translate, "translate", Vec3A::ZERO)?;
        let rotate = get(&d.rotate_deg, "rotate_deg", Vec3A::ZERO)?;
        let scale = get(&d.scale, "scale", Vec3A::ONE)?;
        Transform::try_from_srt(scale.into(), rotate.into(), translate.into())
            .map(Some)
            .map_err(|e| {
                let span = d.scale.as_ref().map_or(t.span(), Spanned::span);
                self.err_from(span, key("scale"), "", e)
            })
    }

    /// Builds the object at key path `at` (`object[2]`, or a CSG operand such as
    /// `object[0].left`), placed by its own transform after `outer` (the transforms of the
    /// CSG nodes above it, composed).
    pub(crate) fn object(
        &mut self,
        at: &str,
        o: &Spanned<ObjectDesc>,
        outer: Option<Transform>,
    ) -> Result<(Object, shapes::Parts), SceneError> {
        let d = o.get_ref();
        let own = self.transform(at, d)?;
        let transform = match (outer, own) {
            (Some(a), Some(b)) => Some(a * b),
            (a, b) => a.or(b),
        };
        let kind = match (&d.shape, &d.csg) {
            (Some(kind), None) => *kind.get_ref(),
            (None, Some(op)) => {
                self.features.insert("csg");
                let (tree, parts) = crate::features::csg(self, at, o, op, transform)?;
                return Ok((Object::Other(tree), parts));
            }
            (Some(_), Some(op)) => {
                return Err(self.err(
                    op.span(),
                    format!("{at}.csg"),
                    "an object has either `shape` or `csg`, not both",
                ));
            }
            (None, None) => {
                return Err(self.err(
                    o.span(),
                    format!("{at}.shape"),
                    "missing: an object needs `shape` (or `csg` for a CSG tree)",
                ));
            }
        };
        if let Some((name, span)) = d.csg_keys().into_iter().next() {
            return Err(self.err(
                span,
                format!("{at}.{name}"),
                format!(
                    "not a key of shape `{}` (a key of `csg` nodes)",
                    kind.name()
                ),
            ));
        }
        // Keys of other shapes are errors, not silently ignored.
        for (name, span) in d.present_keys() {
            if !kind.keys().contains(&name) {
                return Err(self.err(
                    span,
                    format!("{at}.{name}"),
                    format!(
                        "not a key of shape `{}` (its keys: {})",
                        kind.name(),
                        kind.keys().join(", ")
                    ),
                ));
            }
        }
        let accuracy = match &d.accuracy {
            None => self.accuracy,
            Some(a) => match (a.get_ref().as_str(), kind) {
                ("watertight", ShapeKind::Mesh) => Accuracy::Robust,
                (name, _) => Accuracy::from_name(name).ok_or_else(|| {
                    let extra = if kind == ShapeKind::Mesh { ", \"watertight\"" } else { "" };
                    self.err(
                        a.span(),
                        format!("{at}.accuracy"),
                        format!("unknown accuracy \"{name}\" (use \"fast\", \"robust\", \"exact\"{extra})"),
                    )
                })?,
            },
        };
        self.features.insert(match kind {
            ShapeKind::Mesh => "mesh",
            ShapeKind::Fluid => "fluid",
            _ => "shapes",
        });
        shapes::build(self, at, o, kind, accuracy, transform)
    }

    /// The value of a required key, or an error at the object.
    pub fn required<'o, T>(
        &self,
        at: &str,
        o: &Spanned<ObjectDesc>,
        v: &'o Option<Spanned<T>>,
        name: &str,
    ) -> Result<&'o Spanned<T>, SceneError> {
        v.as_ref().ok_or_else(|| {
            let kind = o.get_ref().kind_name();
            self.err(
                o.span(),
                format!("{at}.{name}"),
                format!("missing: shape `{kind}` needs it"),
            )
        })
    }

    /// A checked `bounds = { min, max }`.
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

    /// Resolves `path` against the scene's folder.
    pub fn resolve(&self, path: &str) -> PathBuf {
        self.base.join(path)
    }
}
