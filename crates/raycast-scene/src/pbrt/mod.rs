//! pbrt-v4 scene files (`.pbrt`), translated into the spanned value tree (`crate::tree`) a
//! TOML scene is read into, so the same decode and compile check them and every later
//! error (`must be > 0`, unknown material, missing mesh file) is located `FILE:LINE:COL` in
//! the pbrt file the bytes came from. The supported subset is the table in the crate docs
//! ("pbrt-v4 files"); anything else is an error naming the directive or parameter.
//!
//! The parser is this module's own tokenizer ([`lex`]) and parameter-list reader
//! ([`params`]), not the `pbrt4` crate (0.2.0): that crate's tokens and errors carry no
//! position (its `Error` variants are bare, so no error could be located at a directive or
//! parameter), its tokenizer steps one byte per character (so a multi-byte UTF-8
//! character in a comment or string slices a `str` mid-character), its tokenizer prints
//! every token to standard error (`dbg!` in `Tokenizer::token`), and it was last changed in
//! May 2023. pbrt-v4's syntax is small (pbrt-v4 file format documentation, "Scene file
//! syntax"): strings, numbers, brackets, comments and `"type name" [values]` lists.
//!
//! `Include` and `Import` read the named file (relative to the main file's folder, as
//! pbrt-v4 resolves every relative path) in place (an import on a copy of the graphics
//! state); its text is
//! appended to the joined text the spans index, and `crate::error::FilePart`s tell the
//! error locator which file a byte came from.

mod lex;
mod lights;
mod params;
mod surfaces;

use crate::SceneError;
use crate::error::{FilePart, Source};
use crate::tree::{Entry, Node, Value};
use glam::{DMat4, DVec3, DVec4};
use lex::{Tok, Token};
use params::{Fail, Params, Spectrum};
use std::borrow::Cow;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A pbrt file read: the joined text of it and its includes, and where each file starts
/// in it (the tree's spans index this text).
pub(crate) struct Read {
    pub text: String,
    pub parts: Vec<FilePart>,
}

/// Whether `file` is read as a pbrt-v4 file (by its `.pbrt` extension).
pub(crate) fn is_pbrt(file: &str) -> bool {
    Path::new(file)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("pbrt"))
}

/// Translates the pbrt file `text` (named `file`; relative paths from `base`) into the
/// scene's tree.
pub(crate) fn read(
    text: &str,
    file: &str,
    base: &Path,
) -> Result<(Read, Node<'static>), SceneError> {
    let mut t = Tr::new(base, text, file);
    let result = t.file(text.len()).and_then(|()| t.finish());
    match result {
        Ok(root) => Ok((
            Read {
                text: t.all,
                parts: t.parts,
            },
            root,
        )),
        Err((at, problem)) => {
            let src = Source {
                parts: &t.parts,
                ..Source::new(file, &t.all)
            };
            Err(src.syntax(at, problem))
        }
    }
}

/// A material reference of the graphics state.
#[derive(Clone, Debug)]
enum MatRef {
    /// pbrt's default: `diffuse` with reflectance 0.5.
    Default,
    /// A material table's name, and the bytes naming it.
    Name(String, Range<usize>),
    /// `interface`: no surface.
    Interface,
}

/// pbrt's graphics state (pbrt-v4 `BasicSceneBuilder::GraphicsState`, the parts read here).
#[derive(Clone, Debug)]
struct Gfx {
    ctm: DMat4,
    /// What the transform is, when it is a plain view (so the camera keeps the file's
    /// own numbers).
    view: View,
    material: MatRef,
    /// The emissive material of `AreaLightSource`, its directive's bytes, and whether it
    /// emits from both sides.
    area: Option<(String, Range<usize>, bool)>,
    reverse: bool,
}

/// What the current transform is, when it is a plain view.
#[derive(Clone, Copy, Debug)]
enum View {
    /// `Scale -1 1 1` alone (the usual preface that unmirrors pbrt's image).
    Unmirror,
    /// `LookAt` with these numbers, alone (`true`: the image mirrored, as pbrt's is) or
    /// after `Unmirror` (`false`).
    LookAt([f64; 9], bool),
    /// Anything else.
    Other,
}

/// A pushed graphics state: what pushed it and where.
struct Pushed {
    gfx: Gfx,
    by: &'static str,
    at: usize,
}

/// An `ObjectBegin` block being read.
struct Group {
    name: String,
    span: Range<usize>,
    objects: Vec<Node<'static>>,
}

/// A table being built.
struct Tab {
    span: Range<usize>,
    entries: Vec<Entry<'static>>,
}

impl Tab {
    fn new(span: Range<usize>) -> Self {
        Self {
            span,
            entries: Vec::new(),
        }
    }

    fn put(&mut self, key: &str, key_span: Range<usize>, value: Node<'static>) {
        self.entries.push(Entry {
            key: Cow::Owned(key.to_owned()),
            key_span,
            value,
        });
    }

    fn node(self) -> Node<'static> {
        Node {
            span: self.span,
            value: Value::Table(self.entries),
        }
    }
}

fn node(span: Range<usize>, value: Value<'static>) -> Node<'static> {
    Node { span, value }
}

fn num(x: f64, span: Range<usize>) -> Node<'static> {
    node(span, Value::Float(x))
}

fn int(i: i64, span: Range<usize>) -> Node<'static> {
    node(span, Value::Int(i))
}

fn text(s: &str, span: Range<usize>) -> Node<'static> {
    node(span, Value::Str(Cow::Owned(s.to_owned())))
}

fn nums(xs: &[f64], span: Range<usize>) -> Node<'static> {
    let items = xs.iter().map(|&x| num(x, span.clone())).collect();
    node(span, Value::Array(items))
}

/// Whole numbers (checked by the caller) as rows of `per` integers.
fn int_rows(xs: &[f64], per: usize, span: Range<usize>) -> Node<'static> {
    let row = |c: &[f64]| {
        let items = c.iter().map(|&x| int(x as i64, span.clone())).collect();
        node(span.clone(), Value::Array(items))
    };
    node(
        span.clone(),
        Value::Array(xs.chunks(per).map(row).collect()),
    )
}

fn rows(xs: &[f64], per: usize, span: Range<usize>) -> Node<'static> {
    let items = xs.chunks(per).map(|c| nums(c, span.clone())).collect();
    node(span, Value::Array(items))
}

/// pbrt-v4's `LookAt` (`src/pbrt/util/transform.cpp`): the camera-from-world transform of
/// a camera at `e` looking at `l`, whose camera space has `x = normalize(up × dir)`.
fn look_at(v: [f64; 9]) -> Option<DMat4> {
    let (e, l, up) = (
        DVec3::new(v[0], v[1], v[2]),
        DVec3::new(v[3], v[4], v[5]),
        DVec3::new(v[6], v[7], v[8]),
    );
    let dir = (l - e).try_normalize()?;
    let right = up.try_normalize()?.cross(dir).try_normalize()?;
    let new_up = dir.cross(right);
    let world_from_camera = DMat4::from_cols(
        right.extend(0.0),
        new_up.extend(0.0),
        dir.extend(0.0),
        e.extend(1.0),
    );
    Some(world_from_camera.inverse())
}

/// The translator's state while the files are read.
struct Tr<'b> {
    base: &'b Path,
    /// The joined text of every file read.
    all: String,
    parts: Vec<FilePart>,
    /// The files being read, outermost first (an include cycle is an error).
    reading: Vec<PathBuf>,
    gfx: Gfx,
    pushed: Vec<Pushed>,
    named_cs: HashMap<String, DMat4>,
    world: bool,
    camera: Option<Camera>,
    film: Option<(Params, Range<usize>)>,
    spp: Option<(i64, Range<usize>)>,
    depth: Option<(i64, Range<usize>)>,
    filter: Option<(&'static str, Range<usize>)>,
    materials: Vec<Node<'static>>,
    /// Named materials: whether each is `interface`.
    named: HashMap<String, bool>,
    default_material: bool,
    textures: HashMap<String, (String, Range<usize>)>,
    lights: Vec<Node<'static>>,
    environment: Option<Node<'static>>,
    objects: Vec<Node<'static>>,
    groups: Vec<Node<'static>>,
    group: Option<Group>,
    /// Anonymous materials so far (their names are `#1`, `#2`, …).
    anonymous: usize,
}

/// `Camera "perspective"` as read.
struct Camera {
    eye: [f64; 3],
    look_at: [f64; 3],
    up: [f64; 3],
    mirror: bool,
    fov: (f64, Range<usize>),
    span: Range<usize>,
}

impl<'b> Tr<'b> {
    fn new(base: &'b Path, text: &str, file: &str) -> Self {
        Self {
            base,
            all: text.to_owned(),
            parts: vec![FilePart {
                start: 0,
                file: file.to_owned(),
            }],
            reading: vec![PathBuf::from(file)],
            gfx: Gfx {
                ctm: DMat4::IDENTITY,
                view: View::Other,
                material: MatRef::Default,
                area: None,
                reverse: false,
            },
            pushed: Vec::new(),
            named_cs: HashMap::new(),
            world: false,
            camera: None,
            film: None,
            spp: None,
            depth: None,
            filter: None,
            materials: Vec::new(),
            named: HashMap::new(),
            default_material: false,
            textures: HashMap::new(),
            lights: Vec::new(),
            environment: None,
            objects: Vec::new(),
            groups: Vec::new(),
            group: None,
            anonymous: 0,
        }
    }

    /// Reads the file whose text ends at byte `end` of the joined text (it starts at the
    /// last part's start).
    fn file(&mut self, end: usize) -> Result<(), Fail> {
        let start = self.parts.last().map_or(0, |p| p.start);
        let toks = lex::lex(&self.all[start..end], start)?;
        let mut i = 0;
        while i < toks.len() {
            let t = &toks[i];
            let name = match &t.tok {
                Tok::Bare(w) if !t.is_value() => w.clone(),
                _ => return Err((t.span.start, "expected a directive here".to_owned())),
            };
            let mut j = i + 1;
            while j < toks.len() && toks[j].is_value() {
                j += 1;
            }
            self.directive(&name, t.span.clone(), &toks[i + 1..j])?;
            i = j;
        }
        Ok(())
    }

    /// The numbers of a transform directive: exactly `n`, bare or in one bracket.
    fn numbers(what: &str, at: &Range<usize>, args: &[Token], n: usize) -> Result<Vec<f64>, Fail> {
        let inner = match args {
            [
                Token { tok: Tok::Open, .. },
                rest @ ..,
                Token {
                    tok: Tok::Close, ..
                },
            ] => rest,
            _ => args,
        };
        let mut out = Vec::new();
        for a in inner {
            match &a.tok {
                Tok::Bare(w) => out.push(
                    w.parse::<f64>()
                        .map_err(|_| (a.span.start, format!("{what}: `{w}` is not a number")))?,
                ),
                _ => return Err((a.span.start, format!("{what}: expected a number here"))),
            }
        }
        if out.len() != n {
            return Err((
                at.start,
                format!("{what} takes {n} numbers (got {})", out.len()),
            ));
        }
        Ok(out)
    }

    /// The leading string of a directive (`Shape "sphere"`) and its parameters.
    fn named_params(
        what: &str,
        at: &Range<usize>,
        args: &[Token],
    ) -> Result<(String, Range<usize>, Params), Fail> {
        match args.first() {
            Some(Token {
                tok: Tok::Str(s),
                span,
            }) => {
                let p = Params::parse(format!("`{} \"{s}\"`", what.trim_matches('`')), &args[1..])?;
                Ok((s.clone(), span.clone(), p))
            }
            _ => Err((at.start, format!("{what}: expected its type as a string"))),
        }
    }

    /// The one string a directive takes (`Include "file"`).
    fn one_string(
        what: &str,
        at: &Range<usize>,
        args: &[Token],
    ) -> Result<(String, Range<usize>), Fail> {
        match args {
            [
                Token {
                    tok: Tok::Str(s),
                    span,
                },
            ] => Ok((s.clone(), span.clone())),
            _ => Err((at.start, format!("{what} takes one string"))),
        }
    }

    fn no_args(what: &str, args: &[Token]) -> Result<(), Fail> {
        match args.first() {
            None => Ok(()),
            Some(a) => Err((a.span.start, format!("{what} takes no arguments"))),
        }
    }

    fn in_world(&self, what: &str, at: &Range<usize>) -> Result<(), Fail> {
        if self.world {
            Ok(())
        } else {
            Err((
                at.start,
                format!("{what} before `WorldBegin` (it describes the world)"),
            ))
        }
    }

    fn before_world(&self, what: &str, at: &Range<usize>) -> Result<(), Fail> {
        if self.world {
            Err((
                at.start,
                format!("{what} after `WorldBegin` (it is a rendering option)"),
            ))
        } else {
            Ok(())
        }
    }

    /// `ctm ← ctm · m`, which ends a plain `LookAt`.
    fn concat(&mut self, m: DMat4) {
        self.gfx.ctm *= m;
        self.gfx.view = View::Other;
    }

    fn directive(&mut self, name: &str, at: Range<usize>, args: &[Token]) -> Result<(), Fail> {
        let what = format!("`{name}`");
        match name {
            "Translate" => {
                let v = Self::numbers(&what, &at, args, 3)?;
                self.concat(DMat4::from_translation(DVec3::new(v[0], v[1], v[2])));
            }
            "Scale" => {
                let v = Self::numbers(&what, &at, args, 3)?;
                let unmirror = self.gfx.ctm == DMat4::IDENTITY && v == [-1.0, 1.0, 1.0];
                self.concat(DMat4::from_scale(DVec3::new(v[0], v[1], v[2])));
                if unmirror {
                    self.gfx.view = View::Unmirror;
                }
            }
            "Rotate" => {
                let v = Self::numbers(&what, &at, args, 4)?;
                let axis = DVec3::new(v[1], v[2], v[3])
                    .try_normalize()
                    .ok_or((at.start, "`Rotate`: the axis is zero".to_owned()))?;
                self.concat(DMat4::from_axis_angle(axis, v[0].to_radians()));
            }
            "LookAt" => {
                let v: [f64; 9] = Self::numbers(&what, &at, args, 9)?
                    .try_into()
                    .unwrap_or([0.0; 9]);
                let m = look_at(v).ok_or((
                    at.start,
                    "`LookAt`: the eye equals the target, or `up` is zero or parallel to the \
                     view direction"
                        .to_owned(),
                ))?;
                let view = match self.gfx.view {
                    _ if self.gfx.ctm == DMat4::IDENTITY => View::LookAt(v, true),
                    View::Unmirror => View::LookAt(v, false),
                    _ => View::Other,
                };
                self.concat(m);
                self.gfx.view = view;
            }
            "Transform" | "ConcatTransform" => {
                let v = Self::numbers(&what, &at, args, 16)?;
                let m = DMat4::from_cols_array(&v.try_into().unwrap_or([0.0; 16]));
                if name == "Transform" {
                    self.gfx.ctm = DMat4::IDENTITY;
                }
                self.concat(m);
            }
            "Identity" => {
                Self::no_args(&what, args)?;
                self.gfx.ctm = DMat4::IDENTITY;
                self.gfx.view = View::Other;
            }
            "CoordinateSystem" => {
                let (n, _) = Self::one_string(&what, &at, args)?;
                self.named_cs.insert(n, self.gfx.ctm);
            }
            "CoordSysTransform" => {
                let (n, span) = Self::one_string(&what, &at, args)?;
                let m = *self.named_cs.get(&n).ok_or((
                    span.start,
                    format!("`CoordSysTransform`: no coordinate system \"{n}\" is defined"),
                ))?;
                self.gfx.ctm = m;
                self.gfx.view = View::Other;
            }
            "ReverseOrientation" => {
                Self::no_args(&what, args)?;
                self.gfx.reverse = !self.gfx.reverse;
            }
            "AttributeBegin" | "TransformBegin" => {
                Self::no_args(&what, args)?;
                let by = if name == "AttributeBegin" {
                    "AttributeBegin"
                } else {
                    "TransformBegin"
                };
                self.pushed.push(Pushed {
                    gfx: self.gfx.clone(),
                    by,
                    at: at.start,
                });
            }
            "AttributeEnd" | "TransformEnd" => {
                Self::no_args(&what, args)?;
                let begin = if name == "AttributeEnd" {
                    "AttributeBegin"
                } else {
                    "TransformBegin"
                };
                match self.pushed.pop() {
                    Some(p) if p.by == begin => {
                        if name == "AttributeEnd" {
                            self.gfx = p.gfx;
                        } else {
                            self.gfx.ctm = p.gfx.ctm;
                            self.gfx.view = p.gfx.view;
                        }
                    }
                    Some(p) => {
                        return Err((at.start, format!("{what} closes a `{}`", p.by)));
                    }
                    None => {
                        return Err((at.start, format!("{what} without a `{begin}` before it")));
                    }
                }
            }
            "Camera" => self.camera(&at, args)?,
            "Film" => {
                self.before_world(&what, &at)?;
                let (kind, span, p) = Self::named_params(&what, &at, args)?;
                if kind != "rgb" {
                    return Err((
                        span.start,
                        format!("`Film \"{kind}\"` is unsupported (the supported film: \"rgb\")"),
                    ));
                }
                self.film = Some((p, at.clone()));
            }
            "Sampler" => {
                self.before_world(&what, &at)?;
                let (kind, span, p) = Self::named_params(&what, &at, args)?;
                const SAMPLERS: &[&str] = &[
                    "zsobol",
                    "halton",
                    "independent",
                    "paddedsobol",
                    "pmj02bn",
                    "sobol",
                    "stratified",
                ];
                if !SAMPLERS.contains(&kind.as_str()) {
                    return Err((span.start, format!("`Sampler \"{kind}\"` is unsupported")));
                }
                p.ignore("seed");
                p.ignore("randomization");
                let spp = if kind == "stratified" {
                    p.ignore("jitter");
                    let x = p.int("xsamples")?.map_or(4, |v| v.0);
                    let y = p.int("ysamples")?.map_or(4, |v| v.0);
                    (x.saturating_mul(y), at.clone())
                } else {
                    p.int("pixelsamples")?
                        .map_or((16, at.clone()), |(n, q)| (n, q.span.clone()))
                };
                p.finish()?;
                self.spp = Some(spp);
            }
            "Integrator" => {
                self.before_world(&what, &at)?;
                let (kind, span, p) = Self::named_params(&what, &at, args)?;
                if kind != "path" && kind != "volpath" {
                    return Err((
                        span.start,
                        format!(
                            "`Integrator \"{kind}\"` is unsupported (the supported: \"path\", \"volpath\")"
                        ),
                    ));
                }
                let depth = p
                    .int("maxdepth")?
                    .map_or((5, at.clone()), |(n, q)| (n, q.span.clone()));
                if let Some((true, q)) = p.bool("regularize")? {
                    return Err((
                        q.decl.start,
                        format!("{}: `regularize` true is unsupported", p.what),
                    ));
                }
                p.ignore("lightsampler");
                p.finish()?;
                self.depth = Some(depth);
            }
            "PixelFilter" => {
                self.before_world(&what, &at)?;
                let (kind, span, p) = Self::named_params(&what, &at, args)?;
                let name = match kind.as_str() {
                    "box" => {
                        for k in ["xradius", "yradius"] {
                            if let Some((r, q)) = p.float(k)?
                                && r != 0.5
                            {
                                return Err((
                                    q.decl.start,
                                    format!("{}: only the radius 0.5 is supported", p.what),
                                ));
                            }
                        }
                        "box"
                    }
                    "gaussian" => {
                        for (k, d) in [("xradius", 1.5), ("yradius", 1.5), ("sigma", 0.5)] {
                            if let Some((r, q)) = p.float(k)?
                                && r != d
                            {
                                return Err((
                                    q.decl.start,
                                    format!("{}: only `{k}` {d} is supported", p.what),
                                ));
                            }
                        }
                        "gaussian"
                    }
                    _ => {
                        return Err((
                            span.start,
                            format!(
                                "`PixelFilter \"{kind}\"` is unsupported (the supported: \"box\", \"gaussian\")"
                            ),
                        ));
                    }
                };
                p.finish()?;
                self.filter = Some((name, at.clone()));
            }
            "ColorSpace" => {
                let (n, span) = Self::one_string(&what, &at, args)?;
                if n != "srgb" {
                    return Err((
                        span.start,
                        format!("`ColorSpace \"{n}\"` is unsupported (colours are linear sRGB)"),
                    ));
                }
            }
            "Accelerator" => {
                // The acceleration structure does not change the image; raycast builds its own.
                Self::named_params(&what, &at, args)?;
            }
            "WorldBegin" => {
                Self::no_args(&what, args)?;
                if self.world {
                    return Err((at.start, "`WorldBegin` given twice".to_owned()));
                }
                self.world = true;
                self.gfx.ctm = DMat4::IDENTITY;
                self.gfx.view = View::Other;
                self.named_cs.insert("world".to_owned(), DMat4::IDENTITY);
            }
            "Shape" => {
                self.in_world(&what, &at)?;
                let (kind, span, p) = Self::named_params(&what, &at, args)?;
                self.shape(&kind, span, &at, &p)?;
            }
            "Material" => {
                self.in_world(&what, &at)?;
                let (kind, span, p) = Self::named_params(&what, &at, args)?;
                self.anonymous += 1;
                let name = format!("#{}", self.anonymous);
                self.gfx.material = match self.material(&name, &kind, span, &at, &p)? {
                    false => MatRef::Name(name, at.clone()),
                    true => MatRef::Interface,
                };
            }
            "MakeNamedMaterial" => {
                self.in_world(&what, &at)?;
                let (name, span, p) = Self::named_params(&what, &at, args)?;
                if self.named.contains_key(&name) {
                    return Err((
                        span.start,
                        format!("`MakeNamedMaterial`: \"{name}\" is defined twice"),
                    ));
                }
                let (kind, q) = p.string("type")?.ok_or((
                    at.start,
                    format!("`MakeNamedMaterial \"{name}\"`: missing its `string type`"),
                ))?;
                let ks = q.span.clone();
                let p = Params {
                    what: format!("material \"{name}\" (`{kind}`)"),
                    ..p
                };
                let interface = self.material(&name, &kind, ks, &at, &p)?;
                self.named.insert(name, interface);
            }
            "NamedMaterial" => {
                self.in_world(&what, &at)?;
                let (name, span) = Self::one_string(&what, &at, args)?;
                self.gfx.material = match self.named.get(&name) {
                    Some(true) => MatRef::Interface,
                    // Unknown names are the compile's error, at these bytes.
                    _ => MatRef::Name(name, span),
                };
            }
            "Texture" => self.texture(&at, args)?,
            "LightSource" => {
                self.in_world(&what, &at)?;
                let (kind, span, p) = Self::named_params(&what, &at, args)?;
                self.light(&kind, span, &at, &p)?;
            }
            "AreaLightSource" => {
                self.in_world(&what, &at)?;
                let (kind, span, p) = Self::named_params(&what, &at, args)?;
                if kind != "diffuse" {
                    return Err((
                        span.start,
                        format!(
                            "`AreaLightSource \"{kind}\"` is unsupported (the supported: \"diffuse\")"
                        ),
                    ));
                }
                let l = Self::rgb(&p, "L", [1.0; 3])?;
                let scale = p.float("scale")?.map_or(1.0, |v| v.0);
                let two_sided = p.bool("twosided")?.filter(|(b, _)| *b).map(|(_, q)| q);
                p.finish()?;
                self.anonymous += 1;
                let name = format!("#{}", self.anonymous);
                let mut m = Tab::new(at.clone());
                m.put("name", at.clone(), text(&name, at.clone()));
                m.put("kind", span.clone(), text("emissive", span.clone()));
                let ls = p.get("L").map_or(at.clone(), |q| q.span.clone());
                m.put("radiance", ls.clone(), nums(&l.map(|c| c * scale), ls));
                if let Some(q) = two_sided {
                    let vs = q.span.clone();
                    m.put("two_sided", q.decl.clone(), node(vs, Value::Bool(true)));
                }
                self.materials.push(m.node());
                self.gfx.area = Some((name, at.clone(), two_sided.is_some()));
            }
            "ObjectBegin" => {
                self.in_world(&what, &at)?;
                let (name, span) = Self::one_string(&what, &at, args)?;
                if let Some(g) = &self.group {
                    return Err((
                        at.start,
                        format!("`ObjectBegin` inside `ObjectBegin \"{}\"`", g.name),
                    ));
                }
                self.pushed.push(Pushed {
                    gfx: self.gfx.clone(),
                    by: "ObjectBegin",
                    at: at.start,
                });
                self.group = Some(Group {
                    name,
                    span,
                    objects: Vec::new(),
                });
            }
            "ObjectEnd" => {
                Self::no_args(&what, args)?;
                let Some(g) = self.group.take() else {
                    return Err((
                        at.start,
                        "`ObjectEnd` without an `ObjectBegin` before it".to_owned(),
                    ));
                };
                match self.pushed.pop() {
                    Some(p) if p.by == "ObjectBegin" => self.gfx = p.gfx,
                    Some(p) => return Err((at.start, format!("`ObjectEnd` closes a `{}`", p.by))),
                    None => {
                        return Err((
                            at.start,
                            "`ObjectEnd` without an `ObjectBegin` before it".to_owned(),
                        ));
                    }
                }
                let mut t = Tab::new(g.span.clone());
                t.put("name", g.span.clone(), text(&g.name, g.span.clone()));
                t.put(
                    "objects",
                    g.span.clone(),
                    node(g.span, Value::Array(g.objects)),
                );
                self.groups.push(t.node());
            }
            "ObjectInstance" => {
                self.in_world(&what, &at)?;
                let (name, span) = Self::one_string(&what, &at, args)?;
                if self.group.is_some() {
                    return Err((
                        at.start,
                        "`ObjectInstance` inside an `ObjectBegin` block is unsupported".to_owned(),
                    ));
                }
                let mut t = Tab::new(at.clone());
                t.put("instance", span.clone(), text(&name, span));
                self.transform(&mut t, self.gfx.ctm, &at);
                self.objects.push(t.node());
            }
            "Include" => {
                let (name, span) = Self::one_string(&what, &at, args)?;
                self.include(&name, span)?;
            }
            "Import" => {
                // pbrt-v4 parses an import with a copy of the graphics state and merges
                // only its definitions back (`BasicSceneBuilder::CopyForImport`).
                self.in_world(&what, &at)?;
                let (name, span) = Self::one_string(&what, &at, args)?;
                let (gfx, depth) = (self.gfx.clone(), self.pushed.len());
                self.include(&name, span)?;
                if let Some(p) = self.pushed.get(depth) {
                    return Err((
                        p.at,
                        format!("`{}` is never closed in the imported file", p.by),
                    ));
                }
                self.gfx = gfx;
            }
            "WorldEnd" => {
                return Err((
                    at.start,
                    "`WorldEnd` is pbrt-v3's (pbrt-v4 files end without it)".to_owned(),
                ));
            }
            "Attribute" | "MakeNamedMedium" | "MediumInterface" | "Option" | "TransformTimes"
            | "ActiveTransform" => {
                return Err((at.start, format!("{what} is unsupported")));
            }
            _ => return Err((at.start, format!("unknown directive {what}"))),
        }
        Ok(())
    }

    /// Reads an included file in place.
    fn include(&mut self, name: &str, span: Range<usize>) -> Result<(), Fail> {
        if name.ends_with(".gz") {
            return Err((
                span.start,
                format!("\"{name}\": compressed includes are unsupported"),
            ));
        }
        let path = self.base.join(name);
        if self.reading.contains(&path) {
            return Err((span.start, format!("\"{name}\" includes itself")));
        }
        let body = std::fs::read_to_string(&path).map_err(|e| {
            (
                span.start,
                format!("cannot read \"{}\": {e}", path.display()),
            )
        })?;
        let start = self.all.len();
        self.all.push_str(&body);
        let end = self.all.len();
        let file = path.display().to_string();
        self.parts.push(FilePart { start, file });
        self.reading.push(path);
        self.file(end)?;
        self.reading.pop();
        Ok(())
    }

    /// `Camera "perspective"`.
    fn camera(&mut self, at: &Range<usize>, args: &[Token]) -> Result<(), Fail> {
        self.before_world("`Camera`", at)?;
        let (kind, span, p) = Self::named_params("`Camera`", at, args)?;
        if kind != "perspective" {
            return Err((
                span.start,
                format!(
                    "`Camera \"{kind}\"` is unsupported (the supported camera: \"perspective\")"
                ),
            ));
        }
        let fov = p
            .float("fov")?
            .map_or((90.0, at.clone()), |(f, q)| (f, q.span.clone()));
        if let Some((r, q)) = p.float("lensradius")?
            && r != 0.0
        {
            return Err((
                q.decl.start,
                format!("{}: a lens (`lensradius` > 0) is unsupported", p.what),
            ));
        }
        p.ignore("focaldistance");
        p.finish()?;
        let ctm = self.gfx.ctm;
        self.named_cs.insert("camera".to_owned(), ctm.inverse());
        let cam = match self.gfx.view {
            View::LookAt(v, mirror) => Camera {
                eye: [v[0], v[1], v[2]],
                look_at: [v[3], v[4], v[5]],
                up: [v[6], v[7], v[8]],
                mirror,
                fov,
                span: at.clone(),
            },
            _ => {
                let w = ctm.inverse();
                let eye = w.transform_point3(DVec3::ZERO);
                let [x, y, z] = [DVec3::X, DVec3::Y, DVec3::Z].map(|a| w.transform_vector3(a));
                let len = z.length();
                let rigid = w.is_finite()
                    && len > 0.0
                    && [x, y]
                        .iter()
                        .all(|a| (a.length() - len).abs() <= 1e-6 * len)
                    && x.dot(y).abs() + y.dot(z).abs() + z.dot(x).abs() <= 1e-6 * len * len;
                if !rigid {
                    return Err((at.start, "`Camera`: a camera transform that scales unevenly or shears is unsupported".to_owned()));
                }
                Camera {
                    eye: eye.to_array(),
                    look_at: (eye + z / len).to_array(),
                    up: (y / len).to_array(),
                    // raycast's image x axis is view × up; pbrt's is camera space's x.
                    mirror: x.dot(z.cross(y)) < 0.0,
                    fov,
                    span: at.clone(),
                }
            }
        };
        self.camera = Some(cam);
        Ok(())
    }

    /// The scene's tree, once every file is read.
    fn finish(&mut self) -> Result<Node<'static>, Fail> {
        let end = self.parts.get(1).map_or(self.all.len(), |p| p.start);
        if let Some(p) = self.pushed.last() {
            return Err((p.at, format!("`{}` is never closed", p.by)));
        }
        if !self.world {
            return Err((
                end,
                "no `WorldBegin`: the file describes no world".to_owned(),
            ));
        }
        let whole = 0..end;
        let mut root = Tab::new(whole.clone());
        let (mut width, mut height) = ((1280, whole.clone()), (720, whole.clone()));
        if let Some((p, _)) = &self.film {
            if let Some((w, q)) = p.int("xresolution")? {
                width = (w, q.span.clone());
            }
            if let Some((h, q)) = p.int("yresolution")? {
                height = (h, q.span.clone());
            }
            // The output file is the command line's.
            p.ignore("filename");
            p.ignore("diagonal");
            p.ignore("savefp16");
            p.finish()?;
        }
        let cam = self.camera.take().unwrap_or(Camera {
            eye: [0.0; 3],
            look_at: [0.0, 0.0, 1.0],
            up: [0.0, 1.0, 0.0],
            mirror: true,
            fov: (90.0, whole.clone()),
            span: whole.clone(),
        });
        let mut c = Tab::new(cam.span.clone());
        let cs = cam.span.clone();
        c.put("eye", cs.clone(), nums(&cam.eye, cs.clone()));
        c.put("look_at", cs.clone(), nums(&cam.look_at, cs.clone()));
        c.put("up", cs.clone(), nums(&cam.up, cs.clone()));
        // pbrt's `fov` spans the shorter image axis (pbrt-v4 `PerspectiveCamera::Create`).
        let aspect = width.0 as f64 / height.0 as f64;
        let fov_y = if aspect >= 1.0 || !aspect.is_finite() {
            cam.fov.0
        } else {
            2.0 * ((cam.fov.0.to_radians() / 2.0).tan() / aspect)
                .atan()
                .to_degrees()
        };
        c.put("fov_y", cam.fov.1.clone(), num(fov_y, cam.fov.1));
        if cam.mirror {
            c.put("mirror_x", cs.clone(), node(cs, Value::Bool(true)));
        }
        root.put("camera", whole.clone(), c.node());
        let mut f = Tab::new(whole.clone());
        f.put("width", width.1.clone(), int(width.0, width.1));
        f.put("height", height.1.clone(), int(height.0, height.1));
        let spp = self.spp.take().unwrap_or((16, whole.clone()));
        f.put("spp", spp.1.clone(), int(spp.0, spp.1));
        root.put("film", whole.clone(), f.node());
        let mut r = Tab::new(whole.clone());
        r.put("integrator", whole.clone(), text("path", whole.clone()));
        // pbrt's `maxdepth` counts bounces (0: emitters seen directly); Mitsuba's and
        // raycast's `max_depth` count path segments (1: emitters seen directly).
        let depth = self.depth.take().unwrap_or((5, whole.clone()));
        r.put(
            "max_depth",
            depth.1.clone(),
            int(depth.0.saturating_add(1), depth.1),
        );
        let filter = self.filter.take().unwrap_or(("gaussian", whole.clone()));
        r.put("filter", filter.1.clone(), text(filter.0, filter.1));
        root.put("render", whole.clone(), r.node());
        let list = |items: Vec<Node<'static>>| node(0..end, Value::Array(items));
        if !self.lights.is_empty() {
            root.put(
                "light",
                whole.clone(),
                list(std::mem::take(&mut self.lights)),
            );
        }
        if !self.materials.is_empty() {
            root.put(
                "material",
                whole.clone(),
                list(std::mem::take(&mut self.materials)),
            );
        }
        if let Some(e) = self.environment.take() {
            root.put("environment", whole.clone(), e);
        }
        root.put(
            "object",
            whole.clone(),
            list(std::mem::take(&mut self.objects)),
        );
        if !self.groups.is_empty() {
            root.put("group", whole, list(std::mem::take(&mut self.groups)));
        }
        Ok(root.node())
    }
}

#[cfg(test)]
mod tests;
