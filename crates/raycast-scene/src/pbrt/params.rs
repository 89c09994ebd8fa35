//! A directive's parameter list, `"type name" value` or `"type name" [ values ]` (pbrt-v4
//! file format, "Parameter lists"), read from its tokens, and the typed reads the
//! translator makes of it: each read checks the declared type and the number of values,
//! and a parameter no read took is an error naming it ([`Params::finish`]).

use super::lex::{Tok, Token};
use std::cell::Cell;
use std::ops::Range;

/// A reader error: the byte it is at and the problem.
pub(super) type Fail = (usize, String);

/// One value of a parameter.
#[derive(Clone, Debug)]
pub(super) enum PVal {
    Num(f64),
    Str(String),
    Bool(bool),
}

/// One parameter.
#[derive(Debug)]
pub(super) struct Param {
    /// The declared type, aliases resolved (`point` is `point3`, `color` is `rgb`, …).
    pub ty: String,
    pub name: String,
    /// The bytes of `"type name"`.
    pub decl: Range<usize>,
    pub values: Vec<(PVal, Range<usize>)>,
    /// The bytes of the values (brackets included).
    pub span: Range<usize>,
    used: Cell<bool>,
}

/// A spectrum-valued parameter, as the translator takes it.
#[derive(Clone, Debug)]
pub(super) enum Spectrum {
    Rgb([f64; 3]),
    /// A named spectrum (`"metal-Au-eta"`).
    Named(String),
}

/// A directive's parameters and what it is called in messages (`Shape "sphere"`).
pub(super) struct Params {
    pub what: String,
    pub list: Vec<Param>,
}

/// pbrt-v4's names for one type.
fn canonical(ty: &str) -> &str {
    match ty {
        "point" => "point3",
        "vector" => "vector3",
        "normal" | "normal3" => "normal",
        "color" => "rgb",
        t => t,
    }
}

const TYPES: &[&str] = &[
    "integer",
    "float",
    "point2",
    "vector2",
    "point3",
    "vector3",
    "normal",
    "spectrum",
    "rgb",
    "blackbody",
    "bool",
    "string",
    "texture",
];

impl Params {
    /// Reads the parameter list `toks` of directive `what`.
    pub fn parse(what: String, toks: &[Token]) -> Result<Self, Fail> {
        let mut list: Vec<Param> = Vec::new();
        let mut i = 0;
        while i < toks.len() {
            let t = &toks[i];
            let Tok::Str(decl) = &t.tok else {
                return Err((
                    t.span.start,
                    format!("{what}: expected a parameter `\"type name\"` here"),
                ));
            };
            let words: Vec<&str> = decl.split_whitespace().collect();
            let [ty, name] = words[..] else {
                return Err((
                    t.span.start,
                    format!("{what}: a parameter is declared `\"type name\"` (got \"{decl}\")"),
                ));
            };
            let ty = canonical(ty);
            if !TYPES.contains(&ty) {
                return Err((
                    t.span.start,
                    format!("{what}: parameter `{name}`: unknown type `{ty}`"),
                ));
            }
            if list.iter().any(|p| p.name == name) {
                return Err((
                    t.span.start,
                    format!("{what}: parameter `{name}` given twice"),
                ));
            }
            i += 1;
            let value = |t: &Token| -> Result<(PVal, Range<usize>), Fail> {
                let v = match &t.tok {
                    Tok::Str(s) => PVal::Str(s.clone()),
                    Tok::Bare(w) if w == "true" => PVal::Bool(true),
                    Tok::Bare(w) if w == "false" => PVal::Bool(false),
                    Tok::Bare(w) => PVal::Num(w.parse().map_err(|_| {
                        (
                            t.span.start,
                            format!("{what}: parameter `{name}`: `{w}` is not a number"),
                        )
                    })?),
                    Tok::Open | Tok::Close => {
                        return Err((
                            t.span.start,
                            format!("{what}: parameter `{name}`: unexpected bracket"),
                        ));
                    }
                };
                Ok((v, t.span.clone()))
            };
            let Some(first) = toks.get(i) else {
                return Err((
                    t.span.start,
                    format!("{what}: parameter `{name}` has no value"),
                ));
            };
            let (values, span) = if first.tok == Tok::Open {
                let start = first.span.start;
                i += 1;
                let mut values = Vec::new();
                loop {
                    let Some(v) = toks.get(i) else {
                        return Err((
                            start,
                            format!("{what}: parameter `{name}`: `[` never closed"),
                        ));
                    };
                    i += 1;
                    if v.tok == Tok::Close {
                        break (values, start..v.span.end);
                    }
                    values.push(value(v)?);
                }
            } else {
                i += 1;
                (vec![value(first)?], first.span.clone())
            };
            list.push(Param {
                ty: ty.to_owned(),
                name: name.to_owned(),
                decl: t.span.clone(),
                values,
                span,
                used: Cell::new(false),
            });
        }
        Ok(Self { what, list })
    }

    /// The parameter `name`, marked read.
    pub fn get(&self, name: &str) -> Option<&Param> {
        let p = self.list.iter().find(|p| p.name == name)?;
        p.used.set(true);
        Some(p)
    }

    /// `name` as one of the types `tys` (its declared type when it is).
    fn typed(&self, name: &str, tys: &[&str]) -> Result<Option<&Param>, Fail> {
        let Some(p) = self.get(name) else {
            return Ok(None);
        };
        if !tys.contains(&p.ty.as_str()) {
            let want = tys
                .iter()
                .map(|t| format!("`{t}`"))
                .collect::<Vec<_>>()
                .join(" or ");
            return Err((
                p.decl.start,
                format!(
                    "{}: parameter `{name}` is declared `{}`, expected {want}",
                    self.what, p.ty
                ),
            ));
        }
        Ok(Some(p))
    }

    /// The numbers of `name` (of type `ty`), `n` of them (`0`: any multiple of `per`).
    pub fn nums(
        &self,
        name: &str,
        ty: &str,
        n: usize,
        per: usize,
    ) -> Result<Option<(Vec<f64>, &Param)>, Fail> {
        let Some(p) = self.typed(name, &[ty])? else {
            return Ok(None);
        };
        let mut out = Vec::with_capacity(p.values.len());
        for (v, span) in &p.values {
            match v {
                PVal::Num(x) => out.push(*x),
                _ => {
                    return Err((
                        span.start,
                        format!("{}: parameter `{name}` takes numbers", self.what),
                    ));
                }
            }
        }
        let ok = if n == 0 {
            out.len() % per == 0
        } else {
            out.len() == n
        };
        if !ok {
            let want = if n == 0 {
                format!("a multiple of {per}")
            } else {
                n.to_string()
            };
            return Err((
                p.span.start,
                format!(
                    "{}: parameter `{name}` needs {want} values (got {})",
                    self.what,
                    out.len()
                ),
            ));
        }
        Ok(Some((out, p)))
    }

    /// One float.
    pub fn float(&self, name: &str) -> Result<Option<(f64, &Param)>, Fail> {
        Ok(self.nums(name, "float", 1, 1)?.map(|(v, p)| (v[0], p)))
    }

    /// One integer.
    pub fn int(&self, name: &str) -> Result<Option<(i64, &Param)>, Fail> {
        let Some((v, p)) = self.nums(name, "integer", 1, 1)? else {
            return Ok(None);
        };
        if v[0].fract() != 0.0 {
            return Err((
                p.span.start,
                format!("{}: parameter `{name}` is not a whole number", self.what),
            ));
        }
        Ok(Some((v[0] as i64, p)))
    }

    /// Three numbers of type `ty`.
    pub fn three(&self, name: &str, ty: &str) -> Result<Option<([f64; 3], &Param)>, Fail> {
        Ok(self
            .nums(name, ty, 3, 1)?
            .map(|(v, p)| ([v[0], v[1], v[2]], p)))
    }

    /// One string.
    pub fn string(&self, name: &str) -> Result<Option<(String, &Param)>, Fail> {
        self.one_str(name, "string")
    }

    /// One string of type `ty` (`string`, `texture`).
    fn one_str(&self, name: &str, ty: &str) -> Result<Option<(String, &Param)>, Fail> {
        let Some(p) = self.typed(name, &[ty])? else {
            return Ok(None);
        };
        match &p.values[..] {
            [(PVal::Str(s), _)] => Ok(Some((s.clone(), p))),
            _ => Err((
                p.span.start,
                format!("{}: parameter `{name}` takes one string", self.what),
            )),
        }
    }

    /// One boolean (`true`, `false`, or the same quoted).
    pub fn bool(&self, name: &str) -> Result<Option<(bool, &Param)>, Fail> {
        let Some(p) = self.typed(name, &["bool"])? else {
            return Ok(None);
        };
        match &p.values[..] {
            [(PVal::Bool(b), _)] => Ok(Some((*b, p))),
            [(PVal::Str(s), _)] if s == "true" || s == "false" => Ok(Some((s == "true", p))),
            _ => Err((
                p.span.start,
                format!("{}: parameter `{name}` takes `true` or `false`", self.what),
            )),
        }
    }

    /// A spectrum: `rgb` (three numbers), `spectrum` with a named spectrum, or (when
    /// `float_ok`) one `float` as a grey value.
    pub fn spectrum(&self, name: &str, float_ok: bool) -> Result<Option<(Spectrum, &Param)>, Fail> {
        let tys: &[&str] = if float_ok {
            &["rgb", "spectrum", "blackbody", "float"]
        } else {
            &["rgb", "spectrum", "blackbody"]
        };
        let Some(p) = self.typed(name, tys)? else {
            return Ok(None);
        };
        let unsupported = |how: &str| {
            Err((
                p.decl.start,
                format!(
                    "{}: parameter `{name}`: {how} is unsupported (give `rgb`)",
                    self.what
                ),
            ))
        };
        match p.ty.as_str() {
            "blackbody" => unsupported("a `blackbody` spectrum"),
            "spectrum" => match &p.values[..] {
                [(PVal::Str(s), _)] => Ok(Some((Spectrum::Named(s.clone()), p))),
                _ => unsupported("a tabulated spectrum"),
            },
            "float" => Ok(self.float(name)?.map(|(x, p)| (Spectrum::Rgb([x; 3]), p))),
            _ => Ok(self.three(name, "rgb")?.map(|(v, p)| (Spectrum::Rgb(v), p))),
        }
    }

    /// The name of a `texture` parameter, if `name` is one.
    pub fn texture(&self, name: &str) -> Result<Option<(String, &Param)>, Fail> {
        match self.list.iter().find(|p| p.name == name) {
            Some(p) if p.ty == "texture" => self.one_str(name, "texture"),
            _ => Ok(None),
        }
    }

    /// Marks `name` read without reading it (a parameter with no effect here).
    pub fn ignore(&self, name: &str) {
        let _ = self.get(name);
    }

    /// An error at the first parameter no read took: the translator does not support it.
    pub fn finish(&self) -> Result<(), Fail> {
        match self.list.iter().find(|p| !p.used.get()) {
            None => Ok(()),
            Some(p) => Err((
                p.decl.start,
                format!(
                    "{}: parameter `{} {}` is unsupported",
                    self.what, p.ty, p.name
                ),
            )),
        }
    }
}
