//! Mitsuba 3 scene files (`.xml`, Mitsuba 3 documentation, "File format"), read with
//! `roxmltree` into the spanned value tree a TOML scene is read into (`crate::tree`), with
//! every node's bytes at the XML element or attribute it came from; the tree is then
//! decoded and compiled as a TOML file's is, so later checks point into the XML too.
//!
//! This module reads the file: `<scene version>`, `<default>` and `$name` substitution in
//! attribute values, `<include>` (the included file's bytes are appended to one joined
//! text whose parts name their files, `crate::error::FilePart`: each file's bytes are one
//! run, as every include is appended after all the text read so far), `<ref id>`, and each plugin
//! element as a [`Plugin`] of properties and nested plugins. `plugins.rs` translates the
//! plugins into the scene's tables. What this reader does not support is an error naming
//! the element and saying so.

mod plugins;
#[cfg(test)]
mod tests;

use crate::SceneError;
use crate::error::{FilePart, Source};
use crate::tree::{Entry, Node, Value};
use glam::{DMat4, DVec3};
use std::borrow::Cow;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Whether `file` names a Mitsuba XML scene (`.xml`, case-insensitive).
pub(crate) fn is_xml(file: &str) -> bool {
    Path::new(file)
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("xml"))
}

/// A scene file read: the joined text of it and its includes, where each file starts, the
/// `$name` references substituted, and the scene's tree.
pub(crate) struct Xml {
    pub text: String,
    pub parts: Vec<FilePart>,
    pub references: Vec<Range<usize>>,
    pub root: Node<'static>,
}

/// An error found while reading, located in the joined text.
#[derive(Debug)]
pub(crate) struct ReadError {
    span: Range<usize>,
    key: String,
    problem: String,
}

type Result<T> = std::result::Result<T, ReadError>;

fn fail<T>(span: Range<usize>, key: impl Into<String>, problem: impl Into<String>) -> Result<T> {
    Err(ReadError {
        span,
        key: key.into(),
        problem: problem.into(),
    })
}

/// How deep `<include>` may nest (a file including itself is caught by this).
const MAX_INCLUDE_DEPTH: usize = 16;

/// Reads the Mitsuba scene `text` of file `file` (its includes relative to `base`, the
/// folder of `file`); `vars` (`-D name=value`) win over the file's `<default>`s.
pub(crate) fn read(
    text: &str,
    file: &str,
    base: &Path,
    vars: &[(String, String)],
) -> std::result::Result<Xml, SceneError> {
    let mut r = Reader {
        text: text.to_owned(),
        parts: vec![FilePart {
            start: 0,
            file: file.to_owned(),
        }],
        references: Vec::new(),
        base: base.to_path_buf(),
        params: vars.iter().cloned().collect(),
        fixed: vars.iter().map(|(k, _)| k.clone()).collect(),
        out: plugins::Out::default(),
    };
    let result = r
        .file(0, Path::new(""), 0)
        .and_then(|span| r.out.finish(span));
    match result {
        Ok(root) => {
            let mut references = std::mem::take(&mut r.references);
            references.sort_by_key(|x| x.start);
            Ok(Xml {
                text: r.text,
                parts: r.parts,
                references,
                root,
            })
        }
        Err(ReadError { span, key, problem }) => {
            r.references.sort_by_key(|x| x.start);
            let source = Source {
                file,
                text: &r.text,
                references: &r.references,
                parts: &r.parts,
            };
            Err(source.invalid(span, key, problem))
        }
    }
}

/// The reader: the joined text so far and what the scene's elements declared.
struct Reader {
    /// The scene file's folder.
    base: PathBuf,
    text: String,
    parts: Vec<FilePart>,
    references: Vec<Range<usize>>,
    /// `$name` values: `<default>`s and the caller's variables.
    params: HashMap<String, String>,
    /// The caller's variable names, which `<default>` does not replace.
    fixed: std::collections::HashSet<String>,
    out: plugins::Out,
}

/// A property's value.
#[derive(Clone, Debug)]
pub(crate) enum Pv {
    Float(f64),
    Int(i64),
    Bool(bool),
    Str(String),
    /// `<rgb>`, or `<spectrum>` of one value.
    Rgb([f64; 3]),
    /// `<point>` or `<vector>`.
    Vec3([f64; 3]),
    Transform(DMat4),
}

impl Pv {
    fn tag(&self) -> &'static str {
        match self {
            Self::Float(_) => "float",
            Self::Int(_) => "integer",
            Self::Bool(_) => "boolean",
            Self::Str(_) => "string",
            Self::Rgb(_) => "rgb",
            Self::Vec3(_) => "point",
            Self::Transform(_) => "transform",
        }
    }
}

/// `<float name="radius" value="2"/>` and its kin.
#[derive(Clone, Debug)]
pub(crate) struct Prop {
    pub name: String,
    /// The `name` attribute's value.
    pub name_span: Range<usize>,
    /// The `value` attribute's value (the element, for a transform or a point given by
    /// `x`, `y`, `z`).
    pub span: Range<usize>,
    pub value: Pv,
}

/// A nested plugin or a reference to a declared one.
#[derive(Clone, Debug)]
pub(crate) enum Child {
    Plugin(Plugin),
    Ref {
        id: String,
        span: Range<usize>,
        /// Its `name` attribute (the parameter it fills), if any.
        name: Option<String>,
    },
}

impl Child {
    pub fn span(&self) -> Range<usize> {
        match self {
            Self::Plugin(p) => p.span.clone(),
            Self::Ref { span, .. } => span.clone(),
        }
    }

    /// The parameter this child fills (`<texture name="reflectance">`).
    pub fn name(&self) -> Option<&str> {
        match self {
            Self::Plugin(p) => p.name.as_deref(),
            Self::Ref { name, .. } => name.as_deref(),
        }
    }
}

/// A plugin element: `<shape type="sphere" id="ball">` with its properties and children.
#[derive(Clone, Debug)]
pub(crate) struct Plugin {
    /// `shape`, `bsdf`, `emitter`, …
    pub tag: String,
    pub ty: String,
    pub ty_span: Range<usize>,
    pub id: Option<String>,
    pub name: Option<String>,
    /// The start tag's bytes (errors about the element point here).
    pub span: Range<usize>,
    pub props: Vec<Prop>,
    pub children: Vec<Child>,
}

impl Plugin {
    /// `<shape type="sphere">`, for messages.
    pub fn label(&self) -> String {
        format!("<{} type=\"{}\">", self.tag, self.ty)
    }

    /// A [`ReadError`] about this plugin's element.
    pub fn error<T>(&self, problem: impl Into<String>) -> Result<T> {
        fail(self.span.clone(), self.tag.clone(), problem)
    }
}

/// Plugin element names.
const PLUGIN_TAGS: &[&str] = &[
    "bsdf",
    "emitter",
    "film",
    "integrator",
    "medium",
    "phase",
    "rfilter",
    "sampler",
    "sensor",
    "shape",
    "texture",
    "volume",
];

/// Property element names.
const PROPERTY_TAGS: &[&str] = &[
    "float",
    "integer",
    "boolean",
    "string",
    "rgb",
    "spectrum",
    "point",
    "vector",
    "transform",
];

impl Reader {
    /// The bytes of `range` in the file whose text starts at `offset`.
    fn at(offset: usize, range: Range<usize>) -> Range<usize> {
        offset + range.start..offset + range.end
    }

    /// Reads the file whose text is at `offset..` of the joined text, in folder `dir`
    /// (relative to the scene file's); returns the root element's bytes.
    fn file(&mut self, offset: usize, dir: &Path, depth: usize) -> Result<Range<usize>> {
        let own = self.text[offset..].to_owned();
        let doc = roxmltree::Document::parse(&own).map_err(|e| {
            let pos = e.pos();
            let local = byte_of(&own, pos.row as usize, pos.col as usize);
            ReadError {
                span: offset + local..offset + local,
                key: "xml".to_owned(),
                problem: format!("not well-formed XML: {e}"),
            }
        })?;
        let root = doc.root_element();
        let span = Self::at(offset, root.range());
        if root.tag_name().name() != "scene" {
            return fail(
                span,
                root.tag_name().name(),
                format!(
                    "the root element is <{}>, a Mitsuba scene's is <scene>",
                    root.tag_name().name()
                ),
            );
        }
        self.attributes(root, offset, &["version"])?;
        match root.attribute_node("version") {
            None => {
                return fail(
                    span,
                    "scene.version",
                    "missing: <scene> needs `version` (\"3.0.0\")",
                );
            }
            Some(a) => {
                let v = a.value();
                if !(v.starts_with("2.") || v.starts_with("3.")) {
                    return fail(
                        Self::at(offset, a.range_value()),
                        "scene.version",
                        format!(
                            "version \"{v}\" is unsupported: raycast reads Mitsuba 2 and 3 \
                             scenes (\"2.x\" or \"3.x\"; older versions name parameters \
                             differently)"
                        ),
                    );
                }
            }
        }
        for child in root.children().filter(roxmltree::Node::is_element) {
            let tag = child.tag_name().name();
            let here = Self::at(offset, start_tag(child));
            match tag {
                "default" => {
                    self.attributes(child, offset, &["name", "value"])?;
                    let name = self.required(child, offset, "name")?;
                    let value = self.required(child, offset, "value")?;
                    if !self.fixed.contains(&name.0) {
                        self.params.insert(name.0, value.0);
                    }
                }
                "include" => {
                    self.attributes(child, offset, &["filename"])?;
                    let (name, span) = self.required(child, offset, "filename")?;
                    if depth + 1 >= MAX_INCLUDE_DEPTH {
                        return fail(
                            span,
                            "include.filename",
                            format!(
                                "includes nest deeper than {MAX_INCLUDE_DEPTH} files (does \
                                 \"{name}\" include itself?)"
                            ),
                        );
                    }
                    let path = dir.join(&name);
                    let text =
                        std::fs::read_to_string(self.base.join(&path)).map_err(|e| ReadError {
                            span: span.clone(),
                            key: "include.filename".to_owned(),
                            problem: format!("cannot read {}: {e}", path.display()),
                        })?;
                    let start = self.text.len();
                    self.text.push_str(&text);
                    self.parts.push(FilePart {
                        start,
                        file: self.base.join(&path).display().to_string(),
                    });
                    let sub = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
                    self.file(start, &sub, depth + 1)?;
                }
                t if PLUGIN_TAGS.contains(&t) => {
                    let plugin = self.plugin(child, offset, dir)?;
                    self.out.top(plugin)?;
                }
                "ref" => {
                    return fail(
                        here,
                        "ref",
                        "a <ref> at the top of the scene places nothing: reference a \
                         declared element from inside a shape or BSDF",
                    );
                }
                t if PROPERTY_TAGS.contains(&t) => {
                    return fail(
                        here,
                        t,
                        format!(
                            "<{t}> at the top of the scene is unsupported (a scene has no parameters)"
                        ),
                    );
                }
                t => {
                    return fail(
                        here,
                        t,
                        format!(
                            "element <{t}> is unsupported (raycast reads {})",
                            plugins::TOP_LEVEL
                        ),
                    );
                }
            }
        }
        Ok(span)
    }

    /// Rejects attributes of `node` other than `allowed`.
    fn attributes(&self, node: roxmltree::Node, offset: usize, allowed: &[&str]) -> Result<()> {
        let tag = node.tag_name().name();
        for a in node.attributes() {
            if !allowed.contains(&a.name()) {
                let takes = if allowed.is_empty() {
                    "none".to_owned()
                } else {
                    allowed.join(", ")
                };
                return fail(
                    Self::at(offset, a.range()),
                    format!("{tag}.{}", a.name()),
                    format!(
                        "unknown attribute `{}` of <{tag}> (its attributes: {takes}){}",
                        a.name(),
                        crate::tree::did_you_mean(a.name(), allowed)
                    ),
                );
            }
        }
        Ok(())
    }

    /// Attribute `name` of `node`, with `$name`s substituted, and its value's bytes.
    fn attr(
        &mut self,
        node: roxmltree::Node,
        offset: usize,
        name: &str,
    ) -> Result<Option<(String, Range<usize>)>> {
        let Some(a) = node.attribute_node(name) else {
            return Ok(None);
        };
        let span = Self::at(offset, a.range_value());
        let raw = a.value();
        let plain = self.text.get(span.clone()) == Some(raw);
        let mut out = String::with_capacity(raw.len());
        let mut rest = raw;
        let mut at = 0;
        while let Some(k) = rest.find('$') {
            out.push_str(&rest[..k]);
            let after = &rest[k + 1..];
            let len = after
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(after.len());
            let here = if plain {
                span.start + at + k..span.start + at + k + 1 + len
            } else {
                span.clone()
            };
            if len == 0 {
                return fail(
                    here,
                    format!("{}.{name}", node.tag_name().name()),
                    "`$` must be followed by a parameter name",
                );
            }
            let key = &after[..len];
            let Some(value) = self.params.get(key) else {
                let mut known: Vec<&str> = self.params.keys().map(String::as_str).collect();
                known.sort_unstable();
                return fail(
                    here,
                    format!("{}.{name}", node.tag_name().name()),
                    format!(
                        "undefined parameter `${key}` (define it with <default name=\"{key}\" \
                         value=\"…\"/> or `-D {key}=…`){}",
                        crate::tree::did_you_mean(key, &known)
                    ),
                );
            };
            out.push_str(value);
            if plain {
                self.references.push(here);
            }
            at += k + 1 + len;
            rest = &after[len..];
        }
        out.push_str(rest);
        Ok(Some((out, span)))
    }

    /// A required attribute.
    fn required(
        &mut self,
        node: roxmltree::Node,
        offset: usize,
        name: &str,
    ) -> Result<(String, Range<usize>)> {
        let tag = node.tag_name().name();
        self.attr(node, offset, name)?.map_or_else(
            || {
                fail(
                    Self::at(offset, start_tag(node)),
                    format!("{tag}.{name}"),
                    format!("missing: <{tag}> needs `{name}`"),
                )
            },
            Ok,
        )
    }

    /// A plugin element and everything inside it.
    fn plugin(&mut self, node: roxmltree::Node, offset: usize, dir: &Path) -> Result<Plugin> {
        let tag = node.tag_name().name().to_owned();
        let span = Self::at(offset, start_tag(node));
        self.attributes(node, offset, &["type", "id", "name"])?;
        let (ty, ty_span) = self.required(node, offset, "type")?;
        let id = self.attr(node, offset, "id")?.map(|a| a.0);
        let name = self.attr(node, offset, "name")?.map(|a| a.0);
        let mut plugin = Plugin {
            tag,
            ty,
            ty_span,
            id,
            name,
            span,
            props: Vec::new(),
            children: Vec::new(),
        };
        for child in node.children().filter(roxmltree::Node::is_element) {
            let t = child.tag_name().name();
            let here = Self::at(offset, start_tag(child));
            if PLUGIN_TAGS.contains(&t) {
                let p = self.plugin(child, offset, dir)?;
                plugin.children.push(Child::Plugin(p));
            } else if t == "ref" {
                self.attributes(child, offset, &["id", "name"])?;
                let (id, _) = self.required(child, offset, "id")?;
                let name = self.attr(child, offset, "name")?.map(|a| a.0);
                plugin.children.push(Child::Ref {
                    id,
                    span: here,
                    name,
                });
            } else if PROPERTY_TAGS.contains(&t) {
                let prop = self.property(child, offset)?;
                if plugin.props.iter().any(|p| p.name == prop.name) {
                    return fail(
                        prop.name_span,
                        format!("{}.{}", plugin.tag, prop.name),
                        format!("parameter `{}` is given twice", prop.name),
                    );
                }
                plugin.props.push(prop);
            } else {
                return fail(
                    here,
                    t,
                    format!("element <{t}> is unsupported inside {}", plugin.label()),
                );
            }
        }
        // Paths inside an included file are relative to that file.
        plugin.rebase_files(dir);
        Ok(plugin)
    }

    /// A property element.
    fn property(&mut self, node: roxmltree::Node, offset: usize) -> Result<Prop> {
        let tag = node.tag_name().name();
        let elem = Self::at(offset, start_tag(node));
        let key = |n: &str| format!("{tag}.{n}");
        let value = match tag {
            "float" | "integer" | "boolean" | "string" | "rgb" | "spectrum" => {
                self.attributes(node, offset, &["name", "value"])?;
                None
            }
            "point" | "vector" => {
                self.attributes(node, offset, &["name", "value", "x", "y", "z"])?;
                Some(Pv::Vec3(self.xyz(node, offset, 0.0)?))
            }
            "transform" => {
                self.attributes(node, offset, &["name"])?;
                Some(Pv::Transform(self.transform(node, offset)?))
            }
            _ => unreachable!("property tags are listed in PROPERTY_TAGS"),
        };
        let (name, name_span) = self.required(node, offset, "name")?;
        if let Some(value) = value {
            let span = self
                .attr(node, offset, "value")?
                .map_or(elem.clone(), |(_, s)| s);
            return Ok(Prop {
                name,
                name_span,
                span,
                value,
            });
        }
        let (text, span) = self.required(node, offset, "value")?;
        let bad = |what: &str| {
            fail(
                span.clone(),
                key(&name),
                format!("\"{text}\" is not {what}"),
            )
        };
        let value = match tag {
            "float" => match number(&text) {
                Some(x) => Pv::Float(x),
                None => return bad("a number"),
            },
            "integer" => match text.trim().parse::<i64>() {
                Ok(i) => Pv::Int(i),
                Err(_) => return bad("a whole number"),
            },
            "boolean" => match text.trim() {
                "true" => Pv::Bool(true),
                "false" => Pv::Bool(false),
                _ => return bad("`true` or `false`"),
            },
            "string" => Pv::Str(text.clone()),
            _ => match numbers(&text).as_deref() {
                Some(&[v]) => Pv::Rgb([v; 3]),
                Some(&[r, g, b]) if tag == "rgb" => Pv::Rgb([r, g, b]),
                _ if tag == "spectrum" => {
                    return fail(
                        span,
                        key(&name),
                        format!(
                            "spectrum \"{text}\" is unsupported: raycast renders in RGB and \
                             reads a spectrum of one value (a grey)"
                        ),
                    );
                }
                _ => return bad("one number or three (\"r, g, b\")"),
            },
        };
        Ok(Prop {
            name,
            name_span,
            span,
            value,
        })
    }

    /// `x`, `y`, `z` attributes (each `default` when absent) or `value="x, y, z"`.
    fn xyz(&mut self, node: roxmltree::Node, offset: usize, default: f64) -> Result<[f64; 3]> {
        let tag = node.tag_name().name().to_owned();
        if let Some((text, span)) = self.attr(node, offset, "value")? {
            return match numbers(&text).as_deref() {
                Some(&[x, y, z]) => Ok([x, y, z]),
                _ => fail(
                    span,
                    format!("{tag}.value"),
                    format!("\"{text}\" is not three numbers (\"x, y, z\")"),
                ),
            };
        }
        let mut out = [default; 3];
        for (k, axis) in ["x", "y", "z"].into_iter().enumerate() {
            if let Some((text, span)) = self.attr(node, offset, axis)? {
                out[k] = number(&text).map_or_else(
                    || {
                        fail(
                            span,
                            format!("{tag}.{axis}"),
                            format!("\"{text}\" is not a number"),
                        )
                    },
                    Ok,
                )?;
            }
        }
        Ok(out)
    }

    /// A `<transform>`: its operations composed in the order written, each applied after
    /// those before it (Mitsuba 3 documentation, "Transformations").
    fn transform(&mut self, node: roxmltree::Node, offset: usize) -> Result<DMat4> {
        let mut m = DMat4::IDENTITY;
        for op in node.children().filter(roxmltree::Node::is_element) {
            let t = op.tag_name().name();
            let here = Self::at(offset, start_tag(op));
            let step = match t {
                "translate" => {
                    self.attributes(op, offset, &["value", "x", "y", "z"])?;
                    DMat4::from_translation(DVec3::from(self.xyz(op, offset, 0.0)?))
                }
                "scale" => {
                    self.attributes(op, offset, &["value", "x", "y", "z"])?;
                    let s = match self.attr(op, offset, "value")? {
                        Some((text, span)) => match numbers(&text).as_deref() {
                            Some(&[v]) => [v; 3],
                            Some(&[x, y, z]) => [x, y, z],
                            _ => {
                                return fail(
                                    span,
                                    "scale.value",
                                    format!("\"{text}\" is not one number or three"),
                                );
                            }
                        },
                        None => self.xyz(op, offset, 1.0)?,
                    };
                    DMat4::from_scale(DVec3::from(s))
                }
                "rotate" => {
                    self.attributes(op, offset, &["value", "x", "y", "z", "angle"])?;
                    let axis = DVec3::from(self.xyz(op, offset, 0.0)?);
                    let (text, span) = self.required(op, offset, "angle")?;
                    let Some(angle) = number(&text) else {
                        return fail(span, "rotate.angle", format!("\"{text}\" is not a number"));
                    };
                    let Some(axis) = axis.try_normalize() else {
                        return fail(here, "rotate", "the rotation axis is zero");
                    };
                    DMat4::from_axis_angle(axis, angle.to_radians())
                }
                "matrix" => {
                    self.attributes(op, offset, &["value"])?;
                    let (text, span) = self.required(op, offset, "value")?;
                    match numbers(&text).as_deref() {
                        Some(v) if v.len() == 16 => {
                            DMat4::from_cols_array(&std::array::from_fn(|k| v[k])).transpose()
                        }
                        Some(v) if v.len() == 9 => {
                            let r = |i: usize, j: usize| v[3 * i + j];
                            DMat4::from_cols_array(&[
                                r(0, 0),
                                r(1, 0),
                                r(2, 0),
                                0.0,
                                r(0, 1),
                                r(1, 1),
                                r(2, 1),
                                0.0,
                                r(0, 2),
                                r(1, 2),
                                r(2, 2),
                                0.0,
                                0.0,
                                0.0,
                                0.0,
                                1.0,
                            ])
                        }
                        _ => {
                            return fail(
                                span,
                                "matrix.value",
                                format!(
                                    "\"{text}\" is not 16 numbers (a 4×4 matrix, row by row) \
                                     or 9 (3×3)"
                                ),
                            );
                        }
                    }
                }
                "lookat" => {
                    self.attributes(op, offset, &["origin", "target", "up"])?;
                    let point = |r: &mut Self, name: &str| -> Result<Option<DVec3>> {
                        match r.attr(op, offset, name)? {
                            None => Ok(None),
                            Some((text, span)) => match numbers(&text).as_deref() {
                                Some(&[x, y, z]) => Ok(Some(DVec3::new(x, y, z))),
                                _ => fail(
                                    span,
                                    format!("lookat.{name}"),
                                    format!("\"{text}\" is not three numbers (\"x, y, z\")"),
                                ),
                            },
                        }
                    };
                    let need = |v: Option<DVec3>, name: &str| {
                        v.map_or_else(
                            || {
                                fail(
                                    here.clone(),
                                    format!("lookat.{name}"),
                                    format!("missing: <lookat> needs `{name}`"),
                                )
                            },
                            Ok,
                        )
                    };
                    let origin = need(point(self, "origin")?, "origin")?;
                    let target = need(point(self, "target")?, "target")?;
                    let up = point(self, "up")?;
                    look_at(origin, target, up).ok_or_else(|| ReadError {
                        span: here.clone(),
                        key: "lookat".to_owned(),
                        problem: "`origin` equals `target`, or `up` is parallel to the view"
                            .to_owned(),
                    })?
                }
                t => {
                    return fail(
                        here,
                        t,
                        format!(
                            "<{t}> inside <transform> is unsupported (raycast reads translate, \
                             rotate, scale, matrix, lookat)"
                        ),
                    );
                }
            };
            m = step * m;
        }
        Ok(m)
    }
}

impl Plugin {
    /// Makes the `filename` parameters of this plugin relative to the scene's folder when
    /// the element sits in a file in folder `dir` (relative to the scene's folder).
    fn rebase_files(&mut self, dir: &Path) {
        if dir.as_os_str().is_empty() {
            return;
        }
        for p in &mut self.props {
            if let (true, Pv::Str(s)) = (p.name == "filename", &mut p.value)
                && Path::new(s.as_str()).is_relative()
            {
                *s = dir.join(&*s).to_string_lossy().into_owned();
            }
        }
    }
}

/// Mitsuba's `look_at`: the frame whose `+z` looks from `origin` to `target`, `+y` is `up`
/// made orthogonal and `+x` = `up × dir` (to the left of the image); without `up`, any
/// orthogonal one.
fn look_at(origin: DVec3, target: DVec3, up: Option<DVec3>) -> Option<DMat4> {
    let dir = (target - origin).try_normalize()?;
    let up = up.unwrap_or_else(|| dir.any_orthonormal_vector());
    let left = up.cross(dir).try_normalize()?;
    let new_up = dir.cross(left);
    Some(DMat4::from_cols(
        left.extend(0.0),
        new_up.extend(0.0),
        dir.extend(0.0),
        origin.extend(1.0),
    ))
}

/// The start tag of an element (`<shape type="sphere">`), where errors about it point.
fn start_tag(node: roxmltree::Node) -> Range<usize> {
    let r = node.range();
    let end = node
        .first_child()
        .map_or(r.end, |c| c.range().start)
        .max(r.start);
    r.start..end
}

/// A number as Mitsuba writes them (finite).
fn number(text: &str) -> Option<f64> {
    text.trim().parse::<f64>().ok().filter(|x| x.is_finite())
}

/// Numbers separated by commas and/or white space.
fn numbers(text: &str) -> Option<Vec<f64>> {
    text.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|w| !w.is_empty())
        .map(number)
        .collect()
}

/// The byte offset of 1-based `row`, `col` (characters) in `text`.
fn byte_of(text: &str, row: usize, col: usize) -> usize {
    let line_start: usize = text
        .split_inclusive('\n')
        .take(row.saturating_sub(1))
        .map(str::len)
        .sum();
    let line = &text[line_start.min(text.len())..];
    line_start
        + line
            .char_indices()
            .nth(col.saturating_sub(1))
            .map_or(line.len(), |(k, _)| k)
}

// The value tree the plugins are written into.

pub(crate) fn node(span: Range<usize>, value: Value<'static>) -> Node<'static> {
    Node { span, value }
}

pub(crate) fn float(x: f64, span: Range<usize>) -> Node<'static> {
    node(span, Value::Float(x))
}

pub(crate) fn string(s: impl Into<String>, span: Range<usize>) -> Node<'static> {
    node(span, Value::Str(Cow::Owned(s.into())))
}

pub(crate) fn vec3(v: [f64; 3], span: Range<usize>) -> Node<'static> {
    node(
        span.clone(),
        Value::Array(v.iter().map(|&x| float(x, span.clone())).collect()),
    )
}

/// A table under construction.
#[derive(Clone, Debug, Default)]
pub(crate) struct Table {
    pub span: Range<usize>,
    pub entries: Vec<Entry<'static>>,
}

impl Table {
    pub fn new(span: Range<usize>) -> Self {
        Self {
            span,
            entries: Vec::new(),
        }
    }

    /// Sets `key` (its bytes `key_span`) to `value`, replacing an earlier one.
    pub fn put(&mut self, key: &str, key_span: Range<usize>, value: Node<'static>) {
        self.entries.retain(|e| e.key != key);
        self.entries.push(Entry {
            key: Cow::Owned(key.to_owned()),
            key_span,
            value,
        });
    }

    pub fn into_node(self) -> Node<'static> {
        node(self.span, Value::Table(self.entries))
    }
}
