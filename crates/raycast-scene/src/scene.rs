//! The public face of the compiler: [`Scene`] (read a file, compile it) and what it
//! carries; [`compile`] runs the sections in order, each in its own module.

use crate::SceneError;
use crate::ctx::Ctx;
use crate::desc::SceneDesc;
use crate::error::Source;
use crate::film::FilmSettings;
use crate::geometry::{Component, Geometry};
use crate::objects::ObjectInfo;
use crate::tree::{Node, Value};
use glam::Vec3;
use raycast_core::Accuracy;
use raycast_render::{MaterialId, RenderSettings, World};
use std::path::{Path, PathBuf};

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

impl Scene {
    /// Reads and compiles the scene file at `path`, TOML, JSON (when its name ends in
    /// `.json`), Mitsuba 3 XML (`.xml`) or pbrt-v4 (`.pbrt`, see the crate docs); mesh paths
    /// are relative to its folder.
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
    /// the text as the JSON form, one ending in `.xml` as a Mitsuba 3 scene, in `.pbrt` as
    /// pbrt-v4) and mesh and included paths are relative to `base`.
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
        if crate::mitsuba::is_xml(file) {
            let xml = crate::mitsuba::read(text, file, base, &over.vars)?;
            let src = Source {
                references: &xml.references,
                parts: &xml.parts,
                ..Source::new(file, &xml.text)
            };
            let desc = SceneDesc::decode(&xml.root).map_err(|e| src.de_error(e))?;
            return compile(
                Ctx::new(src, base, over.frame.unwrap_or(0)),
                &desc,
                over.accuracy,
            );
        }
        let (pbrt, pbrt_root) = match crate::pbrt::is_pbrt(file) {
            true => crate::pbrt::read(text, file, base).map(|(r, n)| (Some(r), Some(n)))?,
            false => (None, None),
        };
        let (text, parts) = pbrt
            .as_ref()
            .map_or((text, &[][..]), |r| (&r.text, &r.parts));
        let mut src = Source {
            parts,
            ..Source::new(file, text)
        };
        let mut root = if let Some(root) = pbrt_root {
            root
        } else if crate::json::is_json(file) {
            crate::json::parse(text).map_err(|e| src.de_error(e))?
        } else {
            let parsed = toml::de::DeTable::parse(text).map_err(|e| src.toml_error(&e))?;
            let span = parsed.span();
            let entries = Node::entries(parsed.into_inner()).map_err(|e| src.de_error(e))?;
            Node {
                span,
                value: Value::Table(entries),
            }
        };
        let references = crate::vars::substitute(&mut root, src.text, &over.vars)
            .map_err(|e| src.de_error(e))?;
        src.references = &references;
        let desc = SceneDesc::decode(&root).map_err(|e| src.de_error(e))?;
        compile(
            Ctx::new(src, base, over.frame.unwrap_or(0)),
            &desc,
            over.accuracy,
        )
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

/// Checks the description `d` and compiles it; `accuracy` is the caller's preset over
/// `[render] accuracy`.
fn compile(
    mut cx: Ctx<'_>,
    d: &SceneDesc<'_>,
    accuracy: Option<Accuracy>,
) -> Result<Scene, SceneError> {
    cx.accuracy = match (accuracy, &d.render.accuracy) {
        (Some(a), _) => a,
        (None, None) => Accuracy::default(),
        (None, Some(a)) => Accuracy::from_name(a.get_ref()).ok_or_else(|| {
            cx.err(
                a.span(),
                "render.accuracy",
                format!(
                    "unknown accuracy \"{}\" (use \"fast\", \"robust\", \"exact\")",
                    a.get_ref()
                ),
            )
        })?,
    };
    let camera = crate::camera::camera(&cx, &d.camera)?;
    let film = crate::film::film(&cx, d)?;
    let integrator = crate::film::integrator(&cx, &d.render)?;
    let (mut materials, names) = crate::materials::materials(&mut cx, &d.material)?;
    let lights = (d.light.iter().enumerate())
        .map(|(k, l)| crate::lights::light(&cx, k, l))
        .collect::<Result<Vec<_>, _>>()?;
    let objects = crate::objects::objects(&mut cx, d, &names, &mut materials)?;
    let r = &d.render;
    let background = r
        .background
        .as_ref()
        .map_or(Ok(Vec3::ZERO), |c| cx.colour(c, "render.background"))?;
    let ambient = r
        .ambient
        .as_ref()
        .map_or(Ok(Vec3::splat(0.1)), |c| cx.colour(c, "render.ambient"))?;
    let mut b = crate::WorldBuilder::new(camera);
    let ids: Vec<MaterialId> = materials.into_iter().map(|m| b.material(m)).collect();
    let id = |m: u32| ids.get(m as usize).copied().unwrap_or(MaterialId::DEFAULT);
    for t in std::mem::take(&mut cx.textures) {
        b.texture(t);
    }
    for o in objects.objects {
        let parts = o.parts.iter().map(|&(first, m)| (first, id(m))).collect();
        b.add(o.members, id(o.material), parts);
    }
    for l in lights {
        b.light(l);
    }
    b.path(crate::film::path_settings(&cx, r)?)
        .background(background)
        .ambient(ambient);
    if let Some(e) = crate::lights::environment(&cx, d)? {
        b.environment(e);
    }
    if (d.environment.as_ref()).is_some_and(|e| e.get_ref().map.is_some()) {
        cx.features.insert("exr");
    }
    if let Some(i) = integrator {
        b.integrator(i);
    }
    let world = b.build();
    let mut components = vec![world.geometry.component()];
    components.append(&mut cx.components);
    let mut mesh_files: Vec<(PathBuf, usize)> = cx
        .meshes
        .iter()
        .map(|((path, ..), m)| (path.clone(), m.triangle_count()))
        .collect();
    mesh_files.sort();
    Ok(Scene {
        world,
        film,
        objects: objects.info,
        mesh_files,
        components,
        features: std::mem::take(&mut cx.features),
        csg_counters: std::mem::take(&mut cx.csg_counters),
        frame: cx.sequence.then_some(cx.frame),
    })
}
