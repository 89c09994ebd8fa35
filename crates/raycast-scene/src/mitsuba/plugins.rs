//! Mitsuba 3 plugins as the scene's tables: sensors, films, samplers and filters as
//! `[camera]`, `[film]` and `[render]`; integrators as `[render]`; shapes as `[[object]]`s;
//! BSDFs as `[[material]]`s; emitters as `[[light]]`s, `[environment]` or (an area emitter
//! inside a shape) the shape's emissive material. Each plugin's parameters follow the
//! Mitsuba 3 plugin reference (documentation, "Plugin reference"); a parameter not read
//! here is an error naming it.

use super::{Child, Plugin, Prop, Pv, ReadError, Result, Table, fail, float, node, string, vec3};
use crate::tree::{Node, Value};
use glam::{DMat4, DVec3};
use std::collections::HashMap;
use std::ops::Range;

/// What the reader takes at the top of a scene, for messages.
pub(crate) const TOP_LEVEL: &str = "<default>, <include>, <sensor>, <integrator>, <shape>, \
                                    <bsdf>, <texture> and <emitter>";

/// Mitsuba 3's named indices of refraction (documentation, `dielectric`: "Table of
/// refractive index values").
const IOR: &[(&str, f64)] = &[
    ("vacuum", 1.0),
    ("helium", 1.000036),
    ("hydrogen", 1.000132),
    ("air", 1.000277),
    ("carbon dioxide", 1.00045),
    ("water", 1.3330),
    ("acetone", 1.36),
    ("ethanol", 1.361),
    ("carbon tetrachloride", 1.461),
    ("glycerol", 1.4729),
    ("benzene", 1.501),
    ("silicone oil", 1.52045),
    ("bromine", 1.661),
    ("water ice", 1.31),
    ("fused quartz", 1.458),
    ("pyrex", 1.470),
    ("acrylic glass", 1.49),
    ("polypropylene", 1.49),
    ("bk7", 1.5046),
    ("sodium chloride", 1.544),
    ("amber", 1.55),
    ("pet", 1.5750),
    ("diamond", 2.419),
];

/// The name of the material a shape without a BSDF gets: Mitsuba's default, a one-sided
/// `diffuse` of reflectance 0.5.
const DEFAULT_BSDF: &str = "mitsuba default diffuse";

/// A BSDF as a material table (without `name`), and whether it is two-sided.
#[derive(Clone, Debug)]
pub(crate) struct Bsdf {
    kind: &'static str,
    table: Table,
    two_sided: Option<bool>,
}

/// A texture: the value a material's colour key takes instead of a colour.
#[derive(Clone, Debug)]
enum Texture {
    /// The image's path, for the material's `texture` key.
    Bitmap(Node<'static>),
    /// The table of the material's `checkerboard` key.
    Checker(Node<'static>),
}

/// What an `id` names.
#[derive(Clone, Debug)]
enum Declared {
    Bsdf { name: String, bsdf: Bsdf },
    Texture(Texture),
}

/// The scene's tables as the plugins fill them.
#[derive(Default)]
pub(crate) struct Out {
    camera: Option<Table>,
    film: Table,
    render: Table,
    lights: Vec<Node<'static>>,
    materials: Vec<Node<'static>>,
    objects: Vec<Node<'static>>,
    environment: Option<Table>,
    declared: HashMap<String, Declared>,
    integrator: Option<Range<usize>>,
    default_bsdf: bool,
    anonymous: usize,
}

/// A plugin's properties as the translation reads them: each one read is marked, and
/// [`Params::finish`] rejects the rest.
struct Params<'p> {
    plugin: &'p Plugin,
    used: Vec<bool>,
    children: Vec<bool>,
}

impl<'p> Params<'p> {
    fn new(plugin: &'p Plugin) -> Self {
        Self {
            plugin,
            used: vec![false; plugin.props.len()],
            children: vec![false; plugin.children.len()],
        }
    }

    fn key(&self, name: &str) -> String {
        format!("{}.{name}", self.plugin.tag)
    }

    fn get(&mut self, name: &str) -> Option<&'p Prop> {
        let k = self.plugin.props.iter().position(|p| p.name == name)?;
        self.used[k] = true;
        Some(&self.plugin.props[k])
    }

    fn wrong<T>(&self, p: &Prop, want: &str) -> Result<T> {
        fail(
            p.span.clone(),
            self.key(&p.name),
            format!(
                "parameter `{}` of {} is {}, expected {want}",
                p.name,
                self.plugin.label(),
                match p.value.tag() {
                    "integer" => "an <integer>".to_owned(),
                    t => format!("a <{t}>"),
                }
            ),
        )
    }

    fn float(&mut self, name: &str) -> Result<Option<(f64, Range<usize>)>> {
        let Some(p) = self.get(name) else {
            return Ok(None);
        };
        match p.value {
            Pv::Float(x) => Ok(Some((x, p.span.clone()))),
            Pv::Int(i) => Ok(Some((i as f64, p.span.clone()))),
            _ => self.wrong(p, "a <float>"),
        }
    }

    fn float_or(&mut self, name: &str, default: f64) -> Result<(f64, Range<usize>)> {
        Ok(self
            .float(name)?
            .unwrap_or((default, self.plugin.span.clone())))
    }

    fn int(&mut self, name: &str) -> Result<Option<(i64, Range<usize>)>> {
        let Some(p) = self.get(name) else {
            return Ok(None);
        };
        match p.value {
            Pv::Int(i) => Ok(Some((i, p.span.clone()))),
            _ => self.wrong(p, "an <integer>"),
        }
    }

    fn boolean(&mut self, name: &str) -> Result<Option<(bool, Range<usize>)>> {
        let Some(p) = self.get(name) else {
            return Ok(None);
        };
        match p.value {
            Pv::Bool(b) => Ok(Some((b, p.span.clone()))),
            _ => self.wrong(p, "a <boolean>"),
        }
    }

    fn string(&mut self, name: &str) -> Result<Option<(String, Range<usize>)>> {
        let Some(p) = self.get(name) else {
            return Ok(None);
        };
        match &p.value {
            Pv::Str(s) => Ok(Some((s.clone(), p.span.clone()))),
            _ => self.wrong(p, "a <string>"),
        }
    }

    /// A colour: `<rgb>`, a one-value `<spectrum>`, or a `<float>` grey.
    fn rgb(&mut self, name: &str) -> Result<Option<([f64; 3], Range<usize>)>> {
        let Some(p) = self.get(name) else {
            return Ok(None);
        };
        match p.value {
            Pv::Rgb(c) => Ok(Some((c, p.span.clone()))),
            Pv::Float(x) => Ok(Some(([x; 3], p.span.clone()))),
            Pv::Int(i) => Ok(Some(([i as f64; 3], p.span.clone()))),
            _ => self.wrong(p, "an <rgb>"),
        }
    }

    fn point(&mut self, name: &str) -> Result<Option<(DVec3, Range<usize>)>> {
        let Some(p) = self.get(name) else {
            return Ok(None);
        };
        match p.value {
            Pv::Vec3(v) => Ok(Some((DVec3::from(v), p.span.clone()))),
            _ => self.wrong(p, "a <point> or <vector>"),
        }
    }

    fn transform(&mut self, name: &str) -> Result<Option<(DMat4, Range<usize>)>> {
        let Some(p) = self.get(name) else {
            return Ok(None);
        };
        match p.value {
            Pv::Transform(m) => Ok(Some((m, p.span.clone()))),
            _ => self.wrong(p, "a <transform>"),
        }
    }

    /// The nested children with element name `tag` (or references) not yet taken.
    fn take_children(&mut self, accept: impl Fn(&Child) -> bool) -> Vec<&'p Child> {
        let mut out = Vec::new();
        for (k, c) in self.plugin.children.iter().enumerate() {
            if !self.children[k] && accept(c) {
                self.children[k] = true;
                out.push(c);
            }
        }
        out
    }

    /// Rejects every property and child not read; `takes` lists the parameters this
    /// plugin reads, for the message.
    fn finish(&self, takes: &[&str]) -> Result<()> {
        let label = self.plugin.label();
        if let Some(k) = self.used.iter().position(|u| !u) {
            let p = &self.plugin.props[k];
            return fail(
                p.name_span.clone(),
                self.key(&p.name),
                format!(
                    "parameter `{}` of {label} is unsupported (raycast reads {}){}",
                    p.name,
                    if takes.is_empty() {
                        "none".to_owned()
                    } else {
                        takes.join(", ")
                    },
                    crate::tree::did_you_mean(&p.name, takes)
                ),
            );
        }
        if let Some(k) = self.children.iter().position(|u| !u) {
            let c = &self.plugin.children[k];
            let what = match c {
                Child::Plugin(p) => p.label(),
                Child::Ref { id, .. } => format!("<ref id=\"{id}\">"),
            };
            return fail(
                c.span(),
                self.plugin.tag.clone(),
                format!("{what} inside {label} is unsupported"),
            );
        }
        Ok(())
    }
}

/// A `[[light]]`, `[[material]]` or `[[object]]` table's `key = value`, spanned.
fn put_str(t: &mut Table, key: &str, value: &str, span: &Range<usize>) {
    t.put(key, span.clone(), string(value, span.clone()));
}

fn put_f(t: &mut Table, key: &str, (x, span): (f64, Range<usize>)) {
    t.put(key, span.clone(), float(x, span));
}

fn put_v(t: &mut Table, key: &str, (v, span): ([f64; 3], Range<usize>)) {
    t.put(key, span.clone(), vec3(v, span));
}

fn put_i(t: &mut Table, key: &str, (i, span): (i64, Range<usize>)) {
    t.put(key, span.clone(), node(span, Value::Int(i)));
}

fn put_b(t: &mut Table, key: &str, (b, span): (bool, Range<usize>)) {
    t.put(key, span.clone(), node(span, Value::Bool(b)));
}

/// `{ matrix = [16 numbers, row-major] }`.
fn matrix(m: DMat4, span: &Range<usize>) -> Node<'static> {
    let rows = m.transpose().to_cols_array();
    let mut t = Table::new(span.clone());
    t.put(
        "matrix",
        span.clone(),
        node(
            span.clone(),
            Value::Array(rows.iter().map(|&x| float(x, span.clone())).collect()),
        ),
    );
    t.into_node()
}

/// An index of refraction: a number or one of Mitsuba's names.
fn ior(params: &mut Params<'_>, name: &str, default: &str) -> Result<(f64, Range<usize>)> {
    let Some(p) = params.get(name) else {
        let v = IOR.iter().find(|(n, _)| *n == default).map_or(1.0, |e| e.1);
        return Ok((v, params.plugin.span.clone()));
    };
    match &p.value {
        Pv::Float(x) => Ok((*x, p.span.clone())),
        Pv::Int(i) => Ok((*i as f64, p.span.clone())),
        Pv::Str(s) => {
            let key = s.trim().to_ascii_lowercase();
            match IOR.iter().find(|(n, _)| *n == key) {
                Some((_, v)) => Ok((*v, p.span.clone())),
                None => {
                    let names: Vec<&str> = IOR.iter().map(|e| e.0).collect();
                    fail(
                        p.span.clone(),
                        params.key(name),
                        format!(
                            "unknown index of refraction \"{s}\" ({}){}",
                            crate::tree::one_of(&names),
                            crate::tree::did_you_mean(&key, &names)
                        ),
                    )
                }
            }
        }
        _ => params.wrong(p, "a <float> or a <string> naming a material"),
    }
}

impl Out {
    /// A top-level plugin.
    pub fn top(&mut self, p: Plugin) -> Result<()> {
        match p.tag.as_str() {
            "sensor" => self.sensor(&p),
            "integrator" => {
                if let Some(first) = &self.integrator {
                    let _ = first;
                    return p.error("a second <integrator> is unsupported (a scene has one)");
                }
                self.integrator = Some(p.span.clone());
                let mut render = std::mem::take(&mut self.render);
                let r = integrator(&p, &mut render);
                self.render = render;
                r
            }
            "shape" => self.shape(&p),
            "bsdf" => {
                let bsdf = self.bsdf(&p)?;
                let name = self.material(&p, &bsdf);
                if let Some(id) = &p.id {
                    self.declared
                        .insert(id.clone(), Declared::Bsdf { name, bsdf });
                }
                Ok(())
            }
            "texture" => {
                let Some(id) = p.id.clone() else {
                    return p.error(
                        "a <texture> at the top of the scene needs an `id` (it is used through <ref>)",
                    );
                };
                let t = texture(&p)?;
                self.declared.insert(id, Declared::Texture(t));
                Ok(())
            }
            "emitter" => self.emitter(&p),
            t => p.error(format!(
                "<{t}> at the top of the scene is unsupported (raycast reads {TOP_LEVEL})"
            )),
        }
    }

    /// The scene's root table.
    pub fn finish(&mut self, span: Range<usize>) -> Result<Node<'static>> {
        let Some(camera) = self.camera.take() else {
            return fail(
                span,
                "scene",
                "the scene has no <sensor>: raycast needs a camera",
            );
        };
        let mut root = Table::new(span.clone());
        root.put("camera", camera.span.clone(), camera.into_node());
        let film = std::mem::take(&mut self.film);
        root.put("film", film.span.clone(), film.into_node());
        if self.integrator.is_none() {
            // Mitsuba's default integrator: `path` without a depth limit.
            let mut render = std::mem::take(&mut self.render);
            let p = Plugin {
                tag: "integrator".into(),
                ty: "path".into(),
                ty_span: span.clone(),
                id: None,
                name: None,
                span: span.clone(),
                props: Vec::new(),
                children: Vec::new(),
            };
            integrator(&p, &mut render)?;
            self.render = render;
        }
        let render = std::mem::take(&mut self.render);
        root.put("render", render.span.clone(), render.into_node());
        let list = |items: Vec<Node<'static>>| node(span.clone(), Value::Array(items));
        if self.default_bsdf {
            let mut t = Table::new(span.clone());
            put_str(&mut t, "name", DEFAULT_BSDF, &span);
            put_str(&mut t, "kind", "lambert", &span);
            put_v(&mut t, "diffuse", ([0.5; 3], span.clone()));
            put_b(&mut t, "two_sided", (false, span.clone()));
            self.materials.push(t.into_node());
        }
        root.put(
            "material",
            span.clone(),
            list(std::mem::take(&mut self.materials)),
        );
        root.put(
            "light",
            span.clone(),
            list(std::mem::take(&mut self.lights)),
        );
        root.put(
            "object",
            span.clone(),
            list(std::mem::take(&mut self.objects)),
        );
        if let Some(env) = self.environment.take() {
            root.put("environment", env.span.clone(), env.into_node());
        }
        Ok(root.into_node())
    }

    /// A fresh material name for an element without an `id`.
    fn anonymous(&mut self, p: &Plugin) -> String {
        self.anonymous += 1;
        format!("{}#{}", p.ty, self.anonymous)
    }

    /// Emits `bsdf` as a `[[material]]` named after `p`'s `id` (or a fresh name).
    fn material(&mut self, p: &Plugin, bsdf: &Bsdf) -> String {
        let name = p.id.clone().unwrap_or_else(|| self.anonymous(p));
        self.emit(&name, &p.span, bsdf);
        name
    }

    fn emit(&mut self, name: &str, span: &Range<usize>, bsdf: &Bsdf) {
        let mut t = Table::new(bsdf.table.span.clone());
        put_str(&mut t, "name", name, span);
        put_str(&mut t, "kind", bsdf.kind, span);
        t.entries.extend(bsdf.table.entries.iter().cloned());
        if let Some(two) = bsdf.two_sided
            && crate::materials::takes(bsdf.kind, "two_sided")
        {
            put_b(&mut t, "two_sided", (two, span.clone()));
        }
        self.materials.push(t.into_node());
    }

    /// The BSDF `<bsdf>` or `<ref>` child `c` names.
    fn bsdf_of(&mut self, c: &Child) -> Result<Bsdf> {
        match c {
            Child::Plugin(p) if p.tag == "bsdf" => self.bsdf(p),
            Child::Plugin(p) => p.error(format!("{} is not a BSDF", p.label())),
            Child::Ref { id, span, .. } => match self.declared.get(id) {
                Some(Declared::Bsdf { bsdf, .. }) => Ok(bsdf.clone()),
                Some(_) => fail(span.clone(), "ref.id", format!("\"{id}\" is not a BSDF")),
                None => dangling(id, span),
            },
        }
    }

    /// A `<bsdf>` as a material.
    fn bsdf(&mut self, p: &Plugin) -> Result<Bsdf> {
        let mut q = Params::new(p);
        let mut t = Table::new(p.span.clone());
        let (kind, takes): (&'static str, &[&str]) = match p.ty.as_str() {
            "twosided" => {
                let inner = q.take_children(|c| {
                    matches!(c, Child::Ref { .. })
                        || matches!(c, Child::Plugin(x) if x.tag == "bsdf")
                });
                let [one] = inner.as_slice() else {
                    return p.error(
                        "<bsdf type=\"twosided\"> with other than one nested BSDF is unsupported \
                         (raycast's two-sided materials are the same on both sides)",
                    );
                };
                let mut b = self.bsdf_of(one)?;
                q.finish(&[])?;
                if b.two_sided.is_none() {
                    return p.error(format!(
                        "<bsdf type=\"twosided\"> around a `{}` is unsupported (it is two-sided \
                         already)",
                        b.kind
                    ));
                }
                b.two_sided = Some(true);
                return Ok(b);
            }
            "diffuse" => {
                self.colour(&mut q, &mut t, "reflectance", "diffuse", "texture", 0.5)?;
                ("lambert", &["reflectance"])
            }
            "dielectric" | "thindielectric" | "roughdielectric" => {
                let (int, span) = ior(&mut q, "int_ior", "bk7")?;
                let (ext, _) = ior(&mut q, "ext_ior", "air")?;
                put_f(&mut t, "ior", (int / ext, span));
                if p.ty == "roughdielectric" {
                    roughness(&mut q, &mut t, true)?;
                    let kind = "rough_glass";
                    q.finish(&[
                        "int_ior",
                        "ext_ior",
                        "alpha",
                        "alpha_u",
                        "alpha_v",
                        "distribution",
                        "sample_visible",
                    ])?;
                    return Ok(Bsdf {
                        kind,
                        table: t,
                        two_sided: None,
                    });
                }
                let kind = if p.ty == "dielectric" {
                    "glass"
                } else {
                    "thin_glass"
                };
                q.finish(&["int_ior", "ext_ior"])?;
                return Ok(Bsdf {
                    kind,
                    table: t,
                    two_sided: None,
                });
            }
            "conductor" | "roughconductor" => {
                let metal = q.string("material")?;
                let eta = q.rgb("eta")?;
                let k = q.rgb("k")?;
                match (metal, eta, k) {
                    (Some(m), None, None) => put_str(&mut t, "metal", &m.0, &m.1),
                    (None, None, None) => put_str(&mut t, "metal", "none", &p.span),
                    (None, Some(eta), Some(k)) => {
                        put_v(&mut t, "eta", eta);
                        put_v(&mut t, "k", k);
                    }
                    (Some(m), _, _) => {
                        return fail(
                            m.1,
                            q.key("material"),
                            "give either `material` or `eta` and `k`",
                        );
                    }
                    (None, Some((_, s)), None) | (None, None, Some((_, s))) => {
                        return fail(s, q.key("eta"), "`eta` and `k` go together");
                    }
                }
                if let Some(s) = q.rgb("specular_reflectance")? {
                    put_v(&mut t, "specular", s);
                }
                if p.ty == "roughconductor" {
                    roughness(&mut q, &mut t, true)?;
                    (
                        "rough_conductor",
                        &[
                            "material",
                            "eta",
                            "k",
                            "specular_reflectance",
                            "alpha",
                            "alpha_u",
                            "alpha_v",
                            "distribution",
                            "sample_visible",
                        ],
                    )
                } else {
                    (
                        "conductor",
                        &["material", "eta", "k", "specular_reflectance"],
                    )
                }
            }
            "plastic" | "roughplastic" => {
                self.colour(
                    &mut q,
                    &mut t,
                    "diffuse_reflectance",
                    "diffuse",
                    "texture",
                    0.5,
                )?;
                if let Some(s) = q.rgb("specular_reflectance")? {
                    put_v(&mut t, "specular", s);
                }
                let (int, span) = ior(&mut q, "int_ior", "polypropylene")?;
                let (ext, _) = ior(&mut q, "ext_ior", "air")?;
                put_f(&mut t, "ior", (int / ext, span));
                if let Some(b) = q.boolean("nonlinear")? {
                    put_b(&mut t, "nonlinear", b);
                }
                if p.ty == "roughplastic" {
                    roughness(&mut q, &mut t, false)?;
                    (
                        "rough_plastic",
                        &[
                            "diffuse_reflectance",
                            "specular_reflectance",
                            "int_ior",
                            "ext_ior",
                            "nonlinear",
                            "alpha",
                            "distribution",
                            "sample_visible",
                        ],
                    )
                } else {
                    (
                        "plastic",
                        &[
                            "diffuse_reflectance",
                            "specular_reflectance",
                            "int_ior",
                            "ext_ior",
                            "nonlinear",
                        ],
                    )
                }
            }
            t => {
                return fail(
                    p.ty_span.clone(),
                    "bsdf.type",
                    format!(
                        "BSDF type \"{t}\" is unsupported (raycast reads diffuse, dielectric, \
                         thindielectric, roughdielectric, conductor, roughconductor, plastic, \
                         roughplastic, twosided)"
                    ),
                );
            }
        };
        q.finish(takes)?;
        Ok(Bsdf {
            kind,
            table: t,
            two_sided: Some(false),
        })
    }

    /// A colour parameter `param` (an `<rgb>`, or a nested or referenced texture) as the
    /// material's key `key` or `texture_key`; `default` grey when absent.
    fn colour(
        &mut self,
        q: &mut Params<'_>,
        t: &mut Table,
        param: &str,
        key: &str,
        texture_key: &str,
        default: f64,
    ) -> Result<()> {
        if let Some(c) = q.rgb(param)? {
            put_v(t, key, c);
            return Ok(());
        }
        let nested = q.take_children(|c| c.name() == Some(param));
        match nested.as_slice() {
            [] => {
                put_v(t, key, ([default; 3], q.plugin.span.clone()));
                Ok(())
            }
            [c] => {
                let tex = match c {
                    Child::Plugin(p) if p.tag == "texture" => texture(p)?,
                    Child::Plugin(p) => return p.error(format!("{} is not a texture", p.label())),
                    Child::Ref { id, span, .. } => match self.declared.get(id) {
                        Some(Declared::Texture(tex)) => tex.clone(),
                        Some(_) => {
                            return fail(
                                span.clone(),
                                "ref.id",
                                format!("\"{id}\" is not a texture"),
                            );
                        }
                        None => return dangling(id, span),
                    },
                };
                let (k, n) = match tex {
                    Texture::Bitmap(n) => (texture_key, n),
                    Texture::Checker(n) => ("checkerboard", n),
                };
                t.put(k, n.span.clone(), n);
                Ok(())
            }
            [_, second, ..] => fail(
                second.span(),
                q.key(param),
                format!("parameter `{param}` is given twice"),
            ),
        }
    }

    /// A `<sensor>` with its film and sampler.
    fn sensor(&mut self, p: &Plugin) -> Result<()> {
        if self.camera.is_some() {
            return p.error("a second <sensor> is unsupported (raycast renders one camera)");
        }
        let mut q = Params::new(p);
        // Film first: the field of view's axis needs its aspect ratio.
        let films = q.take_children(|c| matches!(c, Child::Plugin(x) if x.tag == "film"));
        let mut film = Table::new(p.span.clone());
        let (mut w, mut h) = (768, 576);
        let mut render = std::mem::take(&mut self.render);
        render.span = p.span.clone();
        match films.as_slice() {
            [] => put_str(&mut render, "filter", "gaussian", &p.span),
            [Child::Plugin(f)] => {
                (w, h) = self.film(f, &mut film, &mut render)?;
            }
            [_, second, ..] => {
                return fail(second.span(), "film", "a second <film> is unsupported");
            }
            [Child::Ref { span, .. }] => {
                return fail(span.clone(), "ref", "a <ref> to a film is unsupported");
            }
        }
        self.render = render;
        let samplers = q.take_children(|c| matches!(c, Child::Plugin(x) if x.tag == "sampler"));
        match samplers.as_slice() {
            [] => put_i(&mut film, "spp", (4, p.span.clone())),
            [Child::Plugin(s)] => sampler(s, &mut film)?,
            [_, second, ..] => {
                return fail(
                    second.span(),
                    "sampler",
                    "a second <sampler> is unsupported",
                );
            }
            [Child::Ref { span, .. }] => {
                return fail(span.clone(), "ref", "a <ref> to a sampler is unsupported");
            }
        }
        self.film = film;
        let aspect = w as f64 / h as f64;
        let (m, m_span) = q
            .transform("to_world")?
            .unwrap_or((DMat4::IDENTITY, p.span.clone()));
        let eye = m.transform_point3(DVec3::ZERO);
        let dir = m.transform_vector3(DVec3::Z);
        let up = m.transform_vector3(DVec3::Y);
        let left = m.transform_vector3(DVec3::X);
        // Mitsuba's look-at frame (left, up, dir) has a positive determinant.
        let det = left.dot(up.cross(dir));
        if !(det.abs() > 1e-12) {
            return fail(
                m_span,
                "sensor.to_world",
                "is singular: the camera has no frame",
            );
        }
        if det < 0.0 {
            return fail(
                m_span,
                "sensor.to_world",
                "a mirrored camera (`to_world` with a reflection) is unsupported",
            );
        }
        for clip in ["near_clip", "far_clip"] {
            if let Some((v, s)) = q.float(clip)?
                && !(v > 0.0)
            {
                return fail(s, q.key(clip), format!("must be > 0 (got {v})"));
            }
        }
        let mut cam = Table::new(p.span.clone());
        put_v(&mut cam, "eye", (eye.to_array(), m_span.clone()));
        put_v(
            &mut cam,
            "look_at",
            ((eye + dir.normalize()).to_array(), m_span.clone()),
        );
        put_v(&mut cam, "up", (up.to_array(), m_span.clone()));
        match p.ty.as_str() {
            "perspective" => {
                // Mitsuba's rule (`parse_fov`): `fov` along `fov_axis` (default x), or a
                // `focal_length` (default "50mm") on a 36 × 24 mm film, along its diagonal.
                let fov = q.float("fov")?;
                let focal = q.string("focal_length")?;
                let (fov, fov_span, axis) = match (fov, focal) {
                    (Some(_), Some((_, s))) => {
                        return fail(
                            s,
                            q.key("focal_length"),
                            "give either `fov` or `focal_length`",
                        );
                    }
                    (Some((f, s)), None) => (f, s, q.string("fov_axis")?),
                    (None, focal) => {
                        let (text, span) =
                            focal.unwrap_or_else(|| ("50mm".to_owned(), p.span.clone()));
                        let mm = text
                            .strip_suffix("mm")
                            .unwrap_or(&text)
                            .trim()
                            .parse::<f64>()
                            .ok()
                            .filter(|f| *f > 0.0);
                        let Some(mm) = mm else {
                            return fail(
                                span,
                                q.key("focal_length"),
                                format!("\"{text}\" is not a focal length (\"50mm\")"),
                            );
                        };
                        let fov = 2.0
                            * ((36.0f64 * 36.0 + 24.0 * 24.0).sqrt() / (2.0 * mm))
                                .atan()
                                .to_degrees();
                        (fov, span.clone(), Some(("diagonal".to_owned(), span)))
                    }
                };
                let half = (fov.to_radians() / 2.0).tan();
                let tan_y = match axis.as_ref().map_or("x", |a| a.0.as_str()) {
                    "x" => half / aspect,
                    "y" => half,
                    "diagonal" => half / (1.0 + aspect * aspect).sqrt(),
                    "smaller" if w < h => half / aspect,
                    "smaller" => half,
                    "larger" if w > h => half / aspect,
                    "larger" => half,
                    a => {
                        let span = axis.as_ref().map_or(p.span.clone(), |x| x.1.clone());
                        return fail(
                            span,
                            q.key("fov_axis"),
                            format!(
                                "unknown `fov_axis` \"{a}\" (expected one of `x`, `y`, `diagonal`, `smaller`, `larger`)"
                            ),
                        );
                    }
                };
                let fov_y = 2.0 * tan_y.atan().to_degrees();
                put_f(&mut cam, "fov_y", (fov_y, fov_span));
                q.finish(&[
                    "fov",
                    "fov_axis",
                    "focal_length",
                    "to_world",
                    "near_clip",
                    "far_clip",
                ])?;
            }
            "orthographic" => {
                // Mitsuba's orthographic camera sees x ∈ [−1, 1] of its own frame.
                let sx = left.length();
                if (up.length() - sx).abs() > 1e-6 * sx {
                    return fail(
                        m_span,
                        "sensor.to_world",
                        "an orthographic `to_world` that scales x and y differently is unsupported",
                    );
                }
                put_str(&mut cam, "kind", "orthographic", &p.ty_span);
                put_f(&mut cam, "height", (2.0 * sx / aspect, m_span));
                q.finish(&["to_world", "near_clip", "far_clip"])?;
            }
            t => {
                return fail(
                    p.ty_span.clone(),
                    "sensor.type",
                    format!(
                        "sensor type \"{t}\" is unsupported (raycast reads perspective, orthographic)"
                    ),
                );
            }
        }
        self.camera = Some(cam);
        Ok(())
    }

    /// An `hdrfilm` and its `rfilter`: the image size.
    fn film(&mut self, f: &Plugin, film: &mut Table, render: &mut Table) -> Result<(u32, u32)> {
        if f.ty != "hdrfilm" {
            return fail(
                f.ty_span.clone(),
                "film.type",
                format!(
                    "film type \"{}\" is unsupported (raycast reads hdrfilm)",
                    f.ty
                ),
            );
        }
        let mut q = Params::new(f);
        let mut size = [768, 576];
        for (k, key) in ["width", "height"].into_iter().enumerate() {
            if let Some((v, s)) = q.int(key)? {
                put_i(film, key, (v, s));
                size[k] = u32::try_from(v).unwrap_or(0);
            } else {
                put_i(film, key, (i64::from(size[k]), f.span.clone()));
            }
        }
        if size.contains(&0) {
            return f.error("`width` and `height` must be > 0");
        }
        // How the output is stored is the command line's choice (`raycast render -o`).
        for key in ["pixel_format", "component_format", "file_format"] {
            q.string(key)?;
        }
        let filters = q.take_children(|c| matches!(c, Child::Plugin(x) if x.tag == "rfilter"));
        match filters.as_slice() {
            [] => put_str(render, "filter", "gaussian", &f.span),
            [Child::Plugin(r)] => {
                let mut rq = Params::new(r);
                match r.ty.as_str() {
                    "box" => rq.finish(&[])?,
                    "gaussian" => {
                        if let Some((s, span)) = rq.float("stddev")?
                            && s != 0.5
                        {
                            return fail(
                                span,
                                "rfilter.stddev",
                                format!(
                                    "a Gaussian of `stddev` {s} is unsupported (raycast's has 0.5)"
                                ),
                            );
                        }
                        rq.finish(&["stddev"])?;
                    }
                    t => {
                        return fail(
                            r.ty_span.clone(),
                            "rfilter.type",
                            format!(
                                "filter type \"{t}\" is unsupported (raycast reads box, gaussian)"
                            ),
                        );
                    }
                }
                put_str(render, "filter", &r.ty, &r.ty_span);
            }
            [_, second, ..] => {
                return fail(
                    second.span(),
                    "rfilter",
                    "a second <rfilter> is unsupported",
                );
            }
            [Child::Ref { span, .. }] => {
                return fail(span.clone(), "ref", "a <ref> to a filter is unsupported");
            }
        }
        q.finish(&[
            "width",
            "height",
            "pixel_format",
            "component_format",
            "file_format",
        ])?;
        Ok((size[0], size[1]))
    }

    /// A `<shape>` as an object (and its materials).
    fn shape(&mut self, p: &Plugin) -> Result<()> {
        let mut q = Params::new(p);
        let mut o = Table::new(p.span.clone());
        let to_world = q.transform("to_world")?;
        let flip = q.boolean("flip_normals")?;
        let flipped = flip.as_ref().is_some_and(|f| f.0);
        let mut own: Option<DMat4> = None;
        let takes: &[&str] = match p.ty.as_str() {
            "sphere" => {
                put_str(&mut o, "shape", "sphere", &p.ty_span);
                if let Some(c) = q.point("center")? {
                    put_v(&mut o, "center", (c.0.to_array(), c.1));
                }
                put_f(&mut o, "radius", q.float_or("radius", 1.0)?);
                &["center", "radius", "to_world", "flip_normals"]
            }
            "rectangle" => {
                put_str(&mut o, "shape", "quad", &p.ty_span);
                let (u, v) = if flipped {
                    ([0.0, 2.0, 0.0], [2.0, 0.0, 0.0])
                } else {
                    ([2.0, 0.0, 0.0], [0.0, 2.0, 0.0])
                };
                put_v(&mut o, "corner", ([-1.0, -1.0, 0.0], p.span.clone()));
                put_v(&mut o, "edge_u", (u, p.span.clone()));
                put_v(&mut o, "edge_v", (v, p.span.clone()));
                &["to_world", "flip_normals"]
            }
            "cube" => {
                put_str(&mut o, "shape", "cuboid", &p.ty_span);
                put_v(&mut o, "min", ([-1.0; 3], p.span.clone()));
                put_v(&mut o, "max", ([1.0; 3], p.span.clone()));
                &["to_world", "flip_normals"]
            }
            "disk" => {
                put_str(&mut o, "shape", "disk", &p.ty_span);
                put_f(&mut o, "radius", (1.0, p.span.clone()));
                &["to_world", "flip_normals"]
            }
            "cylinder" => {
                put_str(&mut o, "shape", "cylinder", &p.ty_span);
                let p0 = q.point("p0")?.map_or(DVec3::ZERO, |x| x.0);
                let p1 = q.point("p1")?.map_or(DVec3::Z, |x| x.0);
                let axis = p1 - p0;
                let len = axis.length();
                if !(len > 0.0) {
                    return p.error("`p0` equals `p1`: the cylinder has no axis");
                }
                let z = axis / len;
                let x = z.any_orthonormal_vector();
                let y = z.cross(x);
                own = Some(DMat4::from_cols(
                    x.extend(0.0),
                    y.extend(0.0),
                    z.extend(0.0),
                    p0.extend(1.0),
                ));
                put_f(&mut o, "radius", q.float_or("radius", 1.0)?);
                put_f(&mut o, "z_min", (0.0, p.span.clone()));
                put_f(&mut o, "z_max", (len, p.span.clone()));
                &["p0", "p1", "radius", "to_world", "flip_normals"]
            }
            "obj" | "ply" => {
                put_str(&mut o, "shape", "mesh", &p.ty_span);
                let Some((file, span)) = q.string("filename")? else {
                    return p.error(format!("missing: {} needs `filename`", p.label()));
                };
                put_str(&mut o, "path", &file, &span);
                if let Some(b) = flip.clone() {
                    put_b(&mut o, "flip_normals", b);
                }
                // Mitsuba computes vertex normals for a mesh without them unless
                // `face_normals` is set.
                match q.boolean("face_normals")? {
                    Some((true, s)) => put_b(&mut o, "face_normals", (true, s)),
                    Some((false, s)) => put_b(&mut o, "smooth_normals", (true, s)),
                    None => put_b(&mut o, "smooth_normals", (true, p.span.clone())),
                }
                &["filename", "face_normals", "flip_normals", "to_world"]
            }
            t => {
                return fail(
                    p.ty_span.clone(),
                    "shape.type",
                    format!(
                        "shape type \"{t}\" is unsupported (raycast reads sphere, rectangle, cube, disk, cylinder, obj, ply)"
                    ),
                );
            }
        };
        if flipped && !matches!(p.ty.as_str(), "rectangle" | "obj" | "ply") {
            let span = flip.map_or(p.span.clone(), |f| f.1);
            return fail(
                span,
                "shape.flip_normals",
                format!(
                    "`flip_normals` on a {} is unsupported (raycast turns rectangles and meshes over)",
                    p.label()
                ),
            );
        }
        let m = match (to_world.as_ref().map(|t| t.0), own) {
            (Some(a), Some(b)) => Some(a * b),
            (a, b) => a.or(b),
        };
        if let Some(m) = m {
            let span = to_world.as_ref().map_or(p.span.clone(), |t| t.1.clone());
            o.put("transform", span.clone(), matrix(m, &span));
        }
        // The material: an area emitter's, else the BSDF's, else Mitsuba's default.
        let emitters = q.take_children(|c| matches!(c, Child::Plugin(x) if x.tag == "emitter"));
        let bsdfs = q.take_children(|c| match c {
            Child::Plugin(x) => x.tag == "bsdf",
            Child::Ref { id, .. } => {
                matches!(self.declared.get(id), Some(Declared::Bsdf { .. }) | None)
            }
        });
        if let [_, second, ..] = bsdfs.as_slice() {
            return fail(
                second.span(),
                "shape",
                "a second BSDF in one shape is unsupported",
            );
        }
        let material = match (emitters.as_slice(), bsdfs.first()) {
            ([Child::Plugin(e)], _) => {
                if e.ty != "area" {
                    return fail(
                        e.ty_span.clone(),
                        "emitter.type",
                        format!(
                            "a {} inside a shape is unsupported (a shape holds an `area` emitter)",
                            e.label()
                        ),
                    );
                }
                let mut eq = Params::new(e);
                let radiance = eq.rgb("radiance")?.unwrap_or(([1.0; 3], e.span.clone()));
                eq.finish(&["radiance"])?;
                let mut t = Table::new(e.span.clone());
                put_v(&mut t, "radiance", radiance);
                let name = self.anonymous(e);
                self.emit(
                    &name,
                    &e.span,
                    &Bsdf {
                        kind: "emissive",
                        table: t,
                        two_sided: None,
                    },
                );
                name
            }
            ([_, second, ..], _) => {
                return fail(
                    second.span(),
                    "shape",
                    "a second emitter in one shape is unsupported",
                );
            }
            ([Child::Ref { span, .. }], _) => {
                return fail(
                    span.clone(),
                    "shape",
                    "a <ref> to an emitter is unsupported",
                );
            }
            ([], Some(Child::Ref { id, span, .. })) => match self.declared.get(id) {
                Some(Declared::Bsdf { name, .. }) => name.clone(),
                _ => return dangling(id, span),
            },
            ([], Some(Child::Plugin(b))) => {
                let bsdf = self.bsdf(b)?;
                self.material(b, &bsdf)
            }
            ([], None) => {
                self.default_bsdf = true;
                DEFAULT_BSDF.to_owned()
            }
        };
        put_str(&mut o, "material", &material, &p.span);
        q.finish(takes)?;
        self.objects.push(o.into_node());
        Ok(())
    }

    /// A top-level `<emitter>`: a light or the environment.
    fn emitter(&mut self, p: &Plugin) -> Result<()> {
        let mut q = Params::new(p);
        let mut l = Table::new(p.span.clone());
        let to_world = q.transform("to_world")?;
        let m = to_world.as_ref().map_or(DMat4::IDENTITY, |t| t.0);
        let m_span = to_world.as_ref().map_or(p.span.clone(), |t| t.1.clone());
        match p.ty.as_str() {
            "constant" | "envmap" => {
                if self.environment.is_some() {
                    return p.error("a second environment emitter is unsupported");
                }
                let mut env = Table::new(p.span.clone());
                if p.ty == "constant" {
                    if to_world.is_some() {
                        return p.error(
                            "a `to_world` on a constant emitter changes nothing and is unsupported",
                        );
                    }
                    put_v(
                        &mut env,
                        "radiance",
                        q.rgb("radiance")?.unwrap_or(([1.0; 3], p.span.clone())),
                    );
                    q.finish(&["radiance"])?;
                } else {
                    let Some((file, span)) = q.string("filename")? else {
                        return p.error("missing: <emitter type=\"envmap\"> needs `filename`");
                    };
                    put_str(&mut env, "map", &file, &span);
                    if let Some(s) = q.float("scale")? {
                        put_f(&mut env, "scale", s);
                    }
                    // Mitsuba's map puts u = 0 along −z of its frame, raycast's puts the
                    // image centre there: the same map turned half a turn about y.
                    let turn = DMat4::from_rotation_y(std::f64::consts::PI);
                    env.put("transform", m_span.clone(), matrix(m * turn, &m_span));
                    q.finish(&["filename", "scale", "to_world"])?;
                }
                self.environment = Some(env);
                return Ok(());
            }
            "point" => {
                put_str(&mut l, "kind", "point", &p.ty_span);
                let pos = match q.point("position")? {
                    Some((v, s)) => (m.transform_point3(v).to_array(), s),
                    None => (m.transform_point3(DVec3::ZERO).to_array(), m_span),
                };
                put_v(&mut l, "position", pos);
                put_v(
                    &mut l,
                    "intensity",
                    q.rgb("intensity")?.unwrap_or(([1.0; 3], p.span.clone())),
                );
                q.finish(&["position", "intensity", "to_world"])?;
            }
            "directional" => {
                put_str(&mut l, "kind", "directional", &p.ty_span);
                let dir = match q.point("direction")? {
                    Some((v, s)) => (m.transform_vector3(v).to_array(), s),
                    None => (m.transform_vector3(DVec3::Z).to_array(), m_span),
                };
                put_v(&mut l, "direction", dir);
                put_v(
                    &mut l,
                    "intensity",
                    q.rgb("irradiance")?.unwrap_or(([1.0; 3], p.span.clone())),
                );
                q.finish(&["direction", "irradiance", "to_world"])?;
            }
            "spot" => {
                put_str(&mut l, "kind", "spot", &p.ty_span);
                put_v(
                    &mut l,
                    "position",
                    (m.transform_point3(DVec3::ZERO).to_array(), m_span.clone()),
                );
                put_v(
                    &mut l,
                    "direction",
                    (m.transform_vector3(DVec3::Z).to_array(), m_span),
                );
                put_v(
                    &mut l,
                    "intensity",
                    q.rgb("intensity")?.unwrap_or(([1.0; 3], p.span.clone())),
                );
                let (cutoff, cs) = q.float_or("cutoff_angle", 20.0)?;
                let (beam, bs) = q.float_or("beam_width", cutoff * 0.75)?;
                put_f(&mut l, "cone_deg", (cutoff, cs));
                put_f(&mut l, "falloff_deg", (cutoff - beam, bs));
                put_str(&mut l, "falloff", "linear", &p.ty_span);
                q.finish(&["intensity", "cutoff_angle", "beam_width", "to_world"])?;
            }
            "area" => return p.error("an area emitter belongs inside a <shape>"),
            t => {
                return fail(
                    p.ty_span.clone(),
                    "emitter.type",
                    format!(
                        "emitter type \"{t}\" is unsupported (raycast reads area, constant, envmap, point, directional, spot)"
                    ),
                );
            }
        }
        self.lights.push(l.into_node());
        Ok(())
    }
}

/// An `<integrator>` into `[render]`.
fn integrator(p: &Plugin, render: &mut Table) -> Result<()> {
    let mut q = Params::new(p);
    let hide = q.boolean("hide_emitters")?;
    if let Some((true, s)) = hide {
        return fail(
            s,
            q.key("hide_emitters"),
            "`hide_emitters = true` is unsupported",
        );
    }
    match p.ty.as_str() {
        "path" => {
            put_str(render, "integrator", "path", &p.ty_span);
            put_i(
                render,
                "max_depth",
                q.int("max_depth")?.unwrap_or((-1, p.span.clone())),
            );
            put_i(
                render,
                "rr_depth",
                q.int("rr_depth")?.unwrap_or((5, p.span.clone())),
            );
            q.finish(&["max_depth", "rr_depth", "hide_emitters"])
        }
        // One bounce with emitter and BSDF samples under MIS: the path tracer's estimate at
        // depth 2 (emitters seen directly, then direct light).
        "direct" => {
            put_str(render, "integrator", "path", &p.ty_span);
            put_i(render, "max_depth", (2, p.span.clone()));
            q.finish(&["hide_emitters"])
        }
        "aov" => {
            let (list, span) = q.string("aovs")?.unwrap_or_default();
            for item in list.split(',').filter(|s| !s.trim().is_empty()) {
                let kind = item.split(':').nth(1).unwrap_or(item).trim();
                if !matches!(
                    kind,
                    "depth" | "geo_normal" | "shape_index" | "prim_index" | "albedo"
                ) {
                    return fail(
                        span.clone(),
                        q.key("aovs"),
                        format!(
                            "AOV \"{kind}\" is unsupported (raycast has depth, geo_normal, shape_index, prim_index, albedo: `raycast render --aov t,normal,object_id,prim_id,albedo`)"
                        ),
                    );
                }
            }
            let inner = q.take_children(|c| matches!(c, Child::Plugin(x) if x.tag == "integrator"));
            match inner.as_slice() {
                [Child::Plugin(i)] => integrator(i, render)?,
                [] => {
                    put_str(render, "integrator", "path", &p.ty_span);
                    put_i(render, "max_depth", (-1, p.span.clone()));
                    put_i(render, "rr_depth", (5, p.span.clone()));
                }
                _ => return p.error("an <integrator type=\"aov\"> with more than one nested integrator is unsupported"),
            }
            q.finish(&["aovs"])
        }
        t => fail(
            p.ty_span.clone(),
            "integrator.type",
            format!("integrator type \"{t}\" is unsupported (raycast reads path, direct, aov)"),
        ),
    }
}

/// A `<sampler>`: the sample count.
fn sampler(s: &Plugin, film: &mut Table) -> Result<()> {
    let mut q = Params::new(s);
    let (n, span) = q.int("sample_count")?.unwrap_or((4, s.span.clone()));
    let n = match s.ty.as_str() {
        "independent" => n,
        // Mitsuba's stratified sampler takes the next square count.
        "stratified" => {
            let root = (n.max(1) as f64).sqrt().ceil() as i64;
            root * root
        }
        t => {
            return fail(
                s.ty_span.clone(),
                "sampler.type",
                format!(
                    "sampler type \"{t}\" is unsupported (raycast reads independent, stratified)"
                ),
            );
        }
    };
    put_i(film, "spp", (n, span));
    q.finish(&["sample_count"])
}

/// A `<texture>`.
fn texture(p: &Plugin) -> Result<Texture> {
    let mut q = Params::new(p);
    match p.ty.as_str() {
        "bitmap" => {
            let Some((file, span)) = q.string("filename")? else {
                return p.error("missing: <texture type=\"bitmap\"> needs `filename`");
            };
            if let Some((f, s)) = q.string("filter_type")?
                && f != "bilinear"
            {
                return fail(
                    s,
                    q.key("filter_type"),
                    format!("`filter_type` \"{f}\" is unsupported (raycast filters bilinearly)"),
                );
            }
            if let Some((w, s)) = q.string("wrap_mode")?
                && w != "repeat"
            {
                return fail(
                    s,
                    q.key("wrap_mode"),
                    format!("`wrap_mode` \"{w}\" is unsupported (raycast repeats)"),
                );
            }
            q.finish(&["filename", "filter_type", "wrap_mode"])?;
            Ok(Texture::Bitmap(string(file, span)))
        }
        "checkerboard" => {
            let mut c = Table::new(p.span.clone());
            put_v(
                &mut c,
                "color0",
                q.rgb("color0")?.unwrap_or(([0.4; 3], p.span.clone())),
            );
            put_v(
                &mut c,
                "color1",
                q.rgb("color1")?.unwrap_or(([0.2; 3], p.span.clone())),
            );
            if let Some((m, span)) = q.transform("to_uv")? {
                let s = m.x_axis.x;
                let plain = m.x_axis.y == 0.0
                    && m.y_axis.x == 0.0
                    && m.y_axis.y == s
                    && m.w_axis.x == 0.0
                    && m.w_axis.y == 0.0;
                if !plain {
                    return fail(
                        span,
                        q.key("to_uv"),
                        "a `to_uv` other than one scale along both u and v is unsupported",
                    );
                }
                put_f(&mut c, "scale", (s, span));
            }
            q.finish(&["color0", "color1", "to_uv"])?;
            Ok(Texture::Checker(c.into_node()))
        }
        t => fail(
            p.ty_span.clone(),
            "texture.type",
            format!("texture type \"{t}\" is unsupported (raycast reads bitmap, checkerboard)"),
        ),
    }
}

/// `alpha` (or `alpha_u` and `alpha_v` when `anisotropic`) and `distribution`, with
/// Mitsuba's defaults (0.1, `beckmann`).
fn roughness(q: &mut Params<'_>, t: &mut Table, anisotropic: bool) -> Result<()> {
    let span = q.plugin.span.clone();
    let alpha = q.float("alpha")?;
    let (au, av) = if anisotropic {
        (q.float("alpha_u")?, q.float("alpha_v")?)
    } else {
        (None, None)
    };
    match (alpha, au, av) {
        (Some(a), None, None) => put_f(t, "alpha", a),
        (None, Some(u), Some(v)) => {
            put_f(t, "alpha_u", u);
            put_f(t, "alpha_v", v);
        }
        (None, None, None) => put_f(t, "alpha", (0.1, span.clone())),
        (Some((_, s)), _, _) => {
            return fail(
                s,
                q.key("alpha"),
                "give either `alpha` or `alpha_u` and `alpha_v`",
            );
        }
        (None, Some((_, s)), None) | (None, None, Some((_, s))) => {
            return fail(s, q.key("alpha_u"), "`alpha_u` and `alpha_v` go together");
        }
    }
    let (d, ds) = q
        .string("distribution")?
        .unwrap_or(("beckmann".to_owned(), span));
    put_str(t, "distribution", &d, &ds);
    // Visible-normal sampling changes the noise, not the estimate.
    q.boolean("sample_visible")?;
    Ok(())
}

/// A `<ref>` to an id nothing declared.
fn dangling<T>(id: &str, span: &Range<usize>) -> Result<T> {
    Err(ReadError {
        span: span.clone(),
        key: "ref.id".to_owned(),
        problem: format!("no element with id \"{id}\" is declared before this <ref>"),
    })
}
