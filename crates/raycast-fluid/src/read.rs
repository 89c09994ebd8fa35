//! Particle readers: legacy VTK (ASCII or binary big-endian, as SPlisHSPlasH writes it),
//! BGEO (gzip-compressed Houdini `BgeoV`, as Partio writes it), PLY (ASCII and both binary
//! byte orders) and plain `x y z` text. Only positions are read; every other attribute is
//! skipped. A truncated or malformed file is a [`ReadError`] naming the file and the byte
//! offset (binary data, counted in the decompressed stream for BGEO) or the line (text).
//!
//! Formats as documented by their writers: VTK's "File Formats for VTK Version 4.2" (legacy
//! format), Partio's `readBGEO` (Walt Disney Animation Studios, `src/lib/io/BGEO.cpp`), and
//! Greg Turk's PLY description (`http://paulbourke.net/dataformats/ply/`).

use crate::ReadError;
use glam::Vec3;
use std::io::Read as _;
use std::path::Path;

/// The particle file formats [`read_particles`] understands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Legacy VTK, ASCII or binary (big-endian), any dataset with a `POINTS` section.
    Vtk,
    /// Houdini BGEO version 5, gzip-compressed or not.
    Bgeo,
    /// PLY, ASCII or binary, with a `vertex` element holding `x`, `y`, `z`.
    Ply,
    /// One particle a line, `x y z` (further columns ignored, `#` starts a comment).
    Xyz,
}

impl Format {
    /// The format a file's name and first bytes announce: the magic number wins, then the
    /// extension; anything else is read as `x y z` text.
    #[must_use]
    pub fn detect(path: &Path, bytes: &[u8]) -> Self {
        if bytes.starts_with(b"# vtk") {
            return Self::Vtk;
        }
        if bytes.starts_with(b"ply") {
            return Self::Ply;
        }
        if bytes.starts_with(&[0x1f, 0x8b]) || bytes.starts_with(b"Bgeo") {
            return Self::Bgeo;
        }
        match path.extension().and_then(|e| e.to_str()) {
            Some("vtk") => Self::Vtk,
            Some("bgeo") => Self::Bgeo,
            Some("ply") => Self::Ply,
            _ => Self::Xyz,
        }
    }
}

/// Reads the particle positions of a file in any [`Format`].
///
/// # Errors
/// [`ReadError`] when the file cannot be read or is truncated or malformed.
pub fn read_particles(path: impl AsRef<Path>) -> Result<Vec<Vec3>, ReadError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| ReadError::Io {
        file: path.display().to_string(),
        why: e.to_string(),
    })?;
    parse_particles(
        &path.display().to_string(),
        Format::detect(path, &bytes),
        &bytes,
    )
}

/// Parses particle positions from the bytes of a file named `file` (used in errors).
///
/// # Errors
/// [`ReadError`] when the data are truncated or malformed.
pub fn parse_particles(file: &str, format: Format, bytes: &[u8]) -> Result<Vec<Vec3>, ReadError> {
    match format {
        Format::Vtk => parse_vtk(file, bytes),
        Format::Bgeo => parse_bgeo(file, bytes),
        Format::Ply => parse_ply(file, bytes),
        Format::Xyz => parse_xyz(file, bytes),
    }
}

/// A cursor over bytes that reports failures at its offset.
struct Cursor<'a> {
    file: &'a str,
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn new(file: &'a str, bytes: &'a [u8]) -> Self {
        Self {
            file,
            bytes,
            pos: 0,
        }
    }

    fn err(&self, why: impl Into<String>) -> ReadError {
        ReadError::At {
            file: self.file.to_owned(),
            offset: self.pos,
            why: why.into(),
        }
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], ReadError> {
        match self.pos.checked_add(n) {
            Some(end) if end <= self.bytes.len() => {
                let s = &self.bytes[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            _ => Err(self.err(format!("truncated: {what} needs {n} more bytes"))),
        }
    }

    fn be_u16(&mut self, what: &str) -> Result<u16, ReadError> {
        let b = self.take(2, what)?;
        Ok(u16::from_be_bytes([b[0], b[1]]))
    }

    fn be_i32(&mut self, what: &str) -> Result<i32, ReadError> {
        let b = self.take(4, what)?;
        Ok(i32::from_be_bytes([b[0], b[1], b[2], b[3]]))
    }

    /// A count: a non-negative i32.
    fn count(&mut self, what: &str) -> Result<usize, ReadError> {
        let at = self.pos;
        let n = self.be_i32(what)?;
        usize::try_from(n).map_err(|_| ReadError::At {
            file: self.file.to_owned(),
            offset: at,
            why: format!("negative {what} {n}"),
        })
    }

    /// One text line without its end (`\n` or `\r\n`), or an error at the end of the data.
    fn line(&mut self, what: &str) -> Result<&'a str, ReadError> {
        if self.pos >= self.bytes.len() {
            return Err(self.err(format!("truncated: expected {what}")));
        }
        let rest = &self.bytes[self.pos..];
        let n = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        let line = &rest[..n];
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        let s = std::str::from_utf8(line).map_err(|_| self.err(format!("{what} is not text")))?;
        self.pos += (n + 1).min(rest.len());
        Ok(s)
    }

    /// The next line that is not blank, trimmed.
    fn content_line(&mut self, what: &str) -> Result<&'a str, ReadError> {
        loop {
            let l = self.line(what)?.trim();
            if !l.is_empty() {
                return Ok(l);
            }
        }
    }
}

/// A point checked to be finite.
fn finite_point(c: &Cursor<'_>, p: [f64; 3]) -> Result<Vec3, ReadError> {
    let v = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
    if v.is_finite() {
        Ok(v)
    } else {
        Err(c.err(format!("particle position {p:?} is not finite in f32")))
    }
}

/// Legacy VTK: four header lines, then the `POINTS n type` section of any dataset.
fn parse_vtk(file: &str, bytes: &[u8]) -> Result<Vec<Vec3>, ReadError> {
    let mut c = Cursor::new(file, bytes);
    let magic = c.line("the VTK version line")?;
    if !magic.starts_with("# vtk DataFile") {
        c.pos = 0;
        return Err(c.err("not a legacy VTK file (no `# vtk DataFile` line)"));
    }
    c.line("the VTK title line")?;
    let mode_at = c.pos;
    let binary = match c
        .content_line("ASCII or BINARY")?
        .to_ascii_uppercase()
        .as_str()
    {
        "ASCII" => false,
        "BINARY" => true,
        other => {
            c.pos = mode_at;
            return Err(c.err(format!("expected ASCII or BINARY, found `{other}`")));
        }
    };
    // Skip to the POINTS section (DATASET and any lines before it).
    let (n, ty) = loop {
        let at = c.pos;
        let l = c.content_line("a POINTS section")?;
        let mut w = l.split_whitespace();
        if w.next().is_some_and(|k| k.eq_ignore_ascii_case("POINTS")) {
            let n = w.next().and_then(|s| s.parse::<usize>().ok());
            let ty = w.next().map(str::to_ascii_lowercase);
            match (n, ty) {
                (Some(n), Some(ty)) => break (n, ty),
                _ => {
                    c.pos = at;
                    return Err(c.err(format!("malformed POINTS line `{l}`")));
                }
            }
        }
    };
    let size = match ty.as_str() {
        "float" => 4,
        "double" => 8,
        other => return Err(c.err(format!("unsupported POINTS type `{other}`"))),
    };
    let mut out = Vec::with_capacity(n.min(bytes.len() / 3));
    if binary {
        for _ in 0..n {
            let at = c.pos;
            let b = c.take(3 * size, "a point")?;
            let p: [f64; 3] = std::array::from_fn(|i| {
                let s = &b[i * size..(i + 1) * size];
                if size == 4 {
                    f64::from(f32::from_be_bytes([s[0], s[1], s[2], s[3]]))
                } else {
                    f64::from_be_bytes([s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7]])
                }
            });
            let save = c.pos;
            c.pos = at;
            out.push(finite_point(&c, p)?);
            c.pos = save;
        }
    } else {
        let mut vals = Vec::with_capacity(3 * n.min(bytes.len()));
        while vals.len() < 3 * n {
            let at = c.pos;
            let l = c.line("point coordinates")?;
            for w in l.split_whitespace() {
                let v = w.parse::<f64>().map_err(|_| ReadError::At {
                    file: file.to_owned(),
                    offset: at,
                    why: format!("`{w}` is not a number"),
                })?;
                vals.push(v);
            }
        }
        for p in vals.chunks_exact(3).take(n) {
            out.push(finite_point(&c, [p[0], p[1], p[2]])?);
        }
    }
    Ok(out)
}

/// BGEO version 5 (Partio's layout): `Bgeo`, `V`, then big-endian i32s (version, points,
/// primitives, point groups, primitive groups, point/vertex/primitive/detail attribute
/// counts), point attribute definitions, then per point `x y z w` and its attributes, all
/// 32-bit words.
fn parse_bgeo(file: &str, bytes: &[u8]) -> Result<Vec<Vec3>, ReadError> {
    let data;
    let bytes = if bytes.starts_with(&[0x1f, 0x8b]) {
        let mut d = Vec::new();
        flate2::read::GzDecoder::new(bytes)
            .read_to_end(&mut d)
            .map_err(|e| ReadError::At {
                file: file.to_owned(),
                offset: d.len(),
                why: format!("gzip stream broken: {e} (offset in the decompressed data)"),
            })?;
        data = d;
        &data[..]
    } else {
        bytes
    };
    let mut c = Cursor::new(file, bytes);
    if c.take(5, "the BGEO magic")? != b"BgeoV" {
        c.pos = 0;
        return Err(c.err("not a BGEO file (no `BgeoV` magic)"));
    }
    let at = c.pos;
    let version = c.be_i32("the version")?;
    if version != 5 {
        c.pos = at;
        return Err(c.err(format!("BGEO version {version}; only version 5 is read")));
    }
    let n_points = c.count("point count")?;
    let _prims = c.count("primitive count")?;
    let _point_groups = c.count("point group count")?;
    let _prim_groups = c.count("primitive group count")?;
    let n_attr = c.count("point attribute count")?;
    let _vertex_attr = c.count("vertex attribute count")?;
    let _prim_attr = c.count("primitive attribute count")?;
    let _detail_attr = c.count("detail attribute count")?;
    // Point attribute definitions: name, size in words, type, defaults.
    let mut words = 4usize;
    for _ in 0..n_attr {
        let len = usize::from(c.be_u16("attribute name length")?);
        c.take(len, "attribute name")?;
        let size = usize::from(c.be_u16("attribute size")?);
        let at = c.pos;
        match c.be_i32("attribute type")? {
            // float, int, vector: `size` default words.
            0 | 1 | 5 => {
                c.take(4 * size, "attribute defaults")?;
            }
            // index (string table): a count, then length-prefixed strings.
            4 => {
                let n = c.count("index attribute string count")?;
                for _ in 0..n {
                    let l = usize::from(c.be_u16("index string length")?);
                    c.take(l, "index string")?;
                }
            }
            t => {
                c.pos = at;
                return Err(c.err(format!("unknown BGEO attribute type {t}")));
            }
        }
        words += size;
    }
    let stride = words * 4;
    let mut out = Vec::with_capacity(n_points.min(bytes.len() / stride.max(1)));
    for _ in 0..n_points {
        let at = c.pos;
        let b = c.take(stride, "a point")?;
        let p: [f64; 3] = std::array::from_fn(|i| {
            f64::from(f32::from_be_bytes([
                b[4 * i],
                b[4 * i + 1],
                b[4 * i + 2],
                b[4 * i + 3],
            ]))
        });
        let save = c.pos;
        c.pos = at;
        out.push(finite_point(&c, p)?);
        c.pos = save;
    }
    Ok(out)
}

/// A PLY scalar type: its size in bytes.
fn ply_size(ty: &str) -> Option<usize> {
    Some(match ty {
        "char" | "uchar" | "int8" | "uint8" => 1,
        "short" | "ushort" | "int16" | "uint16" => 2,
        "int" | "uint" | "float" | "int32" | "uint32" | "float32" => 4,
        "double" | "float64" => 8,
        _ => return None,
    })
}

/// One binary PLY scalar as f64.
fn ply_value(ty: &str, b: &[u8], big: bool) -> f64 {
    macro_rules! get {
        ($t:ty, $n:literal) => {{
            let mut a = [0u8; $n];
            a.copy_from_slice(&b[..$n]);
            if big {
                <$t>::from_be_bytes(a) as f64
            } else {
                <$t>::from_le_bytes(a) as f64
            }
        }};
    }
    match ty {
        "char" | "int8" => get!(i8, 1),
        "uchar" | "uint8" => get!(u8, 1),
        "short" | "int16" => get!(i16, 2),
        "ushort" | "uint16" => get!(u16, 2),
        "int" | "int32" => get!(i32, 4),
        "uint" | "uint32" => get!(u32, 4),
        "float" | "float32" => get!(f32, 4),
        _ => get!(f64, 8),
    }
}

/// A PLY property: scalar `ty`, or a list with count type `count` of `ty`.
struct PlyProp {
    name: String,
    ty: String,
    count: Option<String>,
}

/// PLY: a header of elements and properties up to `end_header`, then the elements in
/// order; positions are the `x`, `y`, `z` properties of the `vertex` element.
fn parse_ply(file: &str, bytes: &[u8]) -> Result<Vec<Vec3>, ReadError> {
    let mut c = Cursor::new(file, bytes);
    let mut line_no = 1;
    let line_err = |line: usize, why: String| ReadError::Line {
        file: file.to_owned(),
        line,
        why,
    };
    if c.line("the `ply` magic")?.trim() != "ply" {
        return Err(line_err(1, "not a PLY file (no `ply` line)".into()));
    }
    let mut format = None;
    let mut elements: Vec<(String, usize, Vec<PlyProp>)> = Vec::new();
    loop {
        line_no += 1;
        let l = c.line("`end_header`")?.trim();
        let w: Vec<&str> = l.split_whitespace().collect();
        match w.as_slice() {
            ["end_header"] => break,
            ["format", f, _] => format = Some((*f).to_owned()),
            ["comment", ..] | ["obj_info", ..] | [] => {}
            ["element", name, n] => {
                let n = n
                    .parse()
                    .map_err(|_| line_err(line_no, format!("bad element count `{n}`")))?;
                elements.push(((*name).to_owned(), n, Vec::new()));
            }
            ["property", "list", count, ty, name] => {
                if ply_size(count).is_none() || ply_size(ty).is_none() {
                    return Err(line_err(line_no, format!("unknown PLY type in `{l}`")));
                }
                let Some(e) = elements.last_mut() else {
                    return Err(line_err(line_no, "property before any element".into()));
                };
                e.2.push(PlyProp {
                    name: (*name).to_owned(),
                    ty: (*ty).to_owned(),
                    count: Some((*count).to_owned()),
                });
            }
            ["property", ty, name] => {
                if ply_size(ty).is_none() {
                    return Err(line_err(line_no, format!("unknown PLY type `{ty}`")));
                }
                let Some(e) = elements.last_mut() else {
                    return Err(line_err(line_no, "property before any element".into()));
                };
                e.2.push(PlyProp {
                    name: (*name).to_owned(),
                    ty: (*ty).to_owned(),
                    count: None,
                });
            }
            _ => return Err(line_err(line_no, format!("unexpected header line `{l}`"))),
        }
    }
    let big = match format.as_deref() {
        Some("ascii") => None,
        Some("binary_little_endian") => Some(false),
        Some("binary_big_endian") => Some(true),
        other => {
            return Err(line_err(
                line_no,
                format!("unknown or missing PLY format {other:?}"),
            ));
        }
    };
    let Some(vi) = elements.iter().position(|e| e.0 == "vertex") else {
        return Err(line_err(line_no, "no `vertex` element".into()));
    };
    let col = |name: &str| elements[vi].2.iter().position(|p| p.name == name);
    let (Some(ix), Some(iy), Some(iz)) = (col("x"), col("y"), col("z")) else {
        return Err(line_err(
            line_no,
            "the vertex element lacks x, y or z".into(),
        ));
    };
    let mut out = Vec::new();
    for (ei, (_, n, props)) in elements.iter().enumerate().take(vi + 1) {
        let keep = ei == vi;
        if keep {
            out.reserve((*n).min(bytes.len()));
        }
        for _ in 0..*n {
            let mut p = [0.0; 3];
            match big {
                None => {
                    line_no += 1;
                    let l = c.line("an element line")?;
                    let mut w = l.split_whitespace();
                    let mut next = |what: &str| -> Result<f64, ReadError> {
                        let s = w
                            .next()
                            .ok_or_else(|| line_err(line_no, format!("missing {what}")))?;
                        s.parse::<f64>()
                            .map_err(|_| line_err(line_no, format!("`{s}` is not a number")))
                    };
                    for (k, prop) in props.iter().enumerate() {
                        let v = if prop.count.is_some() {
                            let m = next("a list count")?;
                            for _ in 0..(m.max(0.0) as usize) {
                                next("a list item")?;
                            }
                            0.0
                        } else {
                            next(&prop.name)?
                        };
                        for (slot, i) in [ix, iy, iz].into_iter().enumerate() {
                            if k == i {
                                p[slot] = v;
                            }
                        }
                    }
                    if keep {
                        let v = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
                        if !v.is_finite() {
                            return Err(line_err(line_no, format!("position {p:?} not finite")));
                        }
                        out.push(v);
                    }
                }
                Some(big) => {
                    let at = c.pos;
                    for (k, prop) in props.iter().enumerate() {
                        if let Some(ct) = &prop.count {
                            let b = c.take(ply_size(ct).unwrap_or(1), "a list count")?;
                            let m = ply_value(ct, b, big);
                            if !(m >= 0.0) {
                                return Err(c.err(format!("negative list count {m}")));
                            }
                            c.take(m as usize * ply_size(&prop.ty).unwrap_or(1), "a list")?;
                        } else {
                            let b = c.take(ply_size(&prop.ty).unwrap_or(1), &prop.name)?;
                            let v = ply_value(&prop.ty, b, big);
                            for (slot, i) in [ix, iy, iz].into_iter().enumerate() {
                                if k == i {
                                    p[slot] = v;
                                }
                            }
                        }
                    }
                    if keep {
                        let save = c.pos;
                        c.pos = at;
                        out.push(finite_point(&c, p)?);
                        c.pos = save;
                    }
                }
            }
        }
    }
    Ok(out)
}

/// `x y z` text: one particle a line; blank lines and `#` comments skipped.
fn parse_xyz(file: &str, bytes: &[u8]) -> Result<Vec<Vec3>, ReadError> {
    let text = std::str::from_utf8(bytes).map_err(|e| ReadError::At {
        file: file.to_owned(),
        offset: e.valid_up_to(),
        why: "not UTF-8 text".into(),
    })?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.split('#').next().unwrap_or("").trim();
        if l.is_empty() {
            continue;
        }
        let err = |why: String| ReadError::Line {
            file: file.to_owned(),
            line: i + 1,
            why,
        };
        let mut w = l
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|s| !s.is_empty());
        let mut p = [0.0f64; 3];
        for (k, v) in p.iter_mut().enumerate() {
            let s = w
                .next()
                .ok_or_else(|| err(format!("expected 3 coordinates, found {k}")))?;
            *v = s
                .parse()
                .map_err(|_| err(format!("`{s}` is not a number")))?;
        }
        let v = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
        if !v.is_finite() {
            return Err(err(format!("position {p:?} is not finite in f32")));
        }
        out.push(v);
    }
    Ok(out)
}
