//! pbrt's surfaces: `Shape` objects (with the emitter's side), `Material` kinds and the
//! `imagemap` textures they read, as scene tables.

use super::*;

/// Which way a shape's surface faces, for an emitter: pbrt's normal of a sphere, disk or
/// cylinder is flipped by `ReverseOrientation` and by a transform that swaps handedness;
/// a triangle's or bilinear patch's (its vertices are placed first) only by
/// `ReverseOrientation` (pbrt-v4 `Triangle::InteractionFromIntersection`, `Sphere`).
#[derive(Clone, Copy, PartialEq)]
enum Facing {
    Quadric,
    Placed,
}

/// The named metals of pbrt-v4's spectra (`metal-X-eta`, `metal-X-k`) that Mitsuba 3's
/// conductor `material` list has, by the same name.
const METALS: &[&str] = &["Ag", "Al", "Au", "Cu", "MgO", "TiO2"];

impl Tr<'_> {
    /// `Texture "name" "spectrum" "imagemap"`, the one kind read (as a lambert texture).
    pub(super) fn texture(&mut self, at: &Range<usize>, args: &[Token]) -> Result<(), Fail> {
        self.in_world("`Texture`", at)?;
        let strs: Vec<(String, Range<usize>)> = args
            .iter()
            .take(3)
            .map_while(|t| match &t.tok {
                Tok::Str(s) => Some((s.clone(), t.span.clone())),
                _ => None,
            })
            .collect();
        let [(name, _), (ty, tys), (class, cs)] = &strs[..] else {
            return Err((
                at.start,
                "`Texture` takes a name, a type and a class".to_owned(),
            ));
        };
        if ty != "spectrum" {
            return Err((
                tys.start,
                format!(
                    "`Texture \"{name}\"`: a \"{ty}\" texture is unsupported (only \"spectrum\" image maps, as diffuse reflectance)"
                ),
            ));
        }
        if class != "imagemap" {
            return Err((
                cs.start,
                format!(
                    "`Texture \"{name}\"`: class \"{class}\" is unsupported (the supported: \"imagemap\")"
                ),
            ));
        }
        let p = Params::parse(format!("`Texture \"{name}\"`"), &args[3..])?;
        let (file, q) = p.string("filename")?.ok_or((
            at.start,
            format!("`Texture \"{name}\"`: missing `string filename`"),
        ))?;
        let fs = q.span.clone();
        p.finish()?;
        self.textures.insert(name.clone(), (file, fs));
        Ok(())
    }

    /// An RGB spectrum parameter (default `d`); named spectra are errors.
    pub(super) fn rgb(p: &Params, name: &str, d: [f64; 3]) -> Result<[f64; 3], Fail> {
        match p.spectrum(name, false)? {
            None => Ok(d),
            Some((Spectrum::Rgb(v), _)) => Ok(v),
            Some((Spectrum::Named(s), q)) => Err((
                q.span.start,
                format!(
                    "{}: parameter `{name}`: the named spectrum \"{s}\" is unsupported (give `rgb`)",
                    p.what
                ),
            )),
        }
    }

    /// pbrt's microfacet α: `roughness` or `uroughness`/`vroughness`, square-rooted when
    /// `remaproughness` (pbrt-v4 `TrowbridgeReitzDistribution::RoughnessToAlpha`); `None`
    /// when effectively smooth (both below 10⁻³, pbrt-v4 `EffectivelySmooth`).
    fn alphas(p: &Params) -> Result<Option<(f64, f64, Range<usize>)>, Fail> {
        let r = p.float("roughness")?;
        let u = p.float("uroughness")?;
        let v = p.float("vroughness")?;
        let remap = p.bool("remaproughness")?.is_none_or(|b| b.0);
        let base = r.as_ref().map_or(0.0, |x| x.0);
        let span = [&u, &v, &r]
            .iter()
            .find_map(|x| x.as_ref().map(|x| x.1.span.clone()))
            .unwrap_or(0..0);
        let f = |x: f64| if remap { x.max(0.0).sqrt() } else { x };
        let (au, av) = (f(u.map_or(base, |x| x.0)), f(v.map_or(base, |x| x.0)));
        Ok((au.max(av) >= 1e-3).then_some((au, av, span)))
    }

    /// Puts the α keys of `a` into material `m`.
    fn put_alpha(m: &mut Tab, (au, av, span): (f64, f64, Range<usize>)) {
        if au == av {
            m.put("alpha", span.clone(), num(au, span));
        } else {
            m.put("alpha_u", span.clone(), num(au, span.clone()));
            m.put("alpha_v", span.clone(), num(av, span));
        }
    }

    /// A material of pbrt type `kind` named `name` (`ks`: the bytes naming the type): its
    /// table is pushed; `true` when it is `interface` (no table).
    pub(super) fn material(
        &mut self,
        name: &str,
        kind: &str,
        ks: Range<usize>,
        at: &Range<usize>,
        p: &Params,
    ) -> Result<bool, Fail> {
        let mut m = Tab::new(at.clone());
        m.put("name", at.clone(), text(name, at.clone()));
        let sp = |n: &str| p.get(n).map_or(at.clone(), |q| q.span.clone());
        let eta = |p: &Params| -> Result<(f64, Range<usize>), Fail> {
            match p.spectrum("eta", true)? {
                None => Ok((1.5, at.clone())),
                Some((Spectrum::Rgb([x, y, z]), q)) if x == y && y == z => Ok((x, q.span.clone())),
                Some((_, q)) => Err((
                    q.decl.start,
                    format!(
                        "{}: a wavelength-dependent `eta` is unsupported (give one `float eta`)",
                        p.what
                    ),
                )),
            }
        };
        let interface = match kind {
            "diffuse" | "coateddiffuse" => {
                let texture = p.texture("reflectance")?;
                let refl = if texture.is_some() {
                    [0.5; 3]
                } else {
                    Self::rgb(p, "reflectance", [0.5; 3])?
                };
                let a = if kind == "coateddiffuse" {
                    let (ior, es) = eta(p)?;
                    let a = Self::alphas(p)?;
                    p.ignore("thickness");
                    p.ignore("maxdepth");
                    p.ignore("nsamples");
                    if let Some((al, q)) = p.spectrum("albedo", true)?
                        && !matches!(al, Spectrum::Rgb([0.0, 0.0, 0.0]))
                    {
                        return Err((
                            q.decl.start,
                            format!("{}: an absorbing coating (`albedo`) is unsupported", p.what),
                        ));
                    }
                    p.ignore("g");
                    let kind = if a.is_some() {
                        "rough_plastic"
                    } else {
                        "plastic"
                    };
                    m.put("kind", ks.clone(), text(kind, ks.clone()));
                    m.put("ior", es.clone(), num(ior, es));
                    a
                } else {
                    m.put("kind", ks.clone(), text("lambert", ks.clone()));
                    None
                };
                match texture {
                    Some((t, q)) => {
                        let (file, fs) = self.textures.get(&t).cloned().ok_or((
                            q.span.start,
                            format!("{}: no texture \"{t}\" is defined", p.what),
                        ))?;
                        m.put("texture", q.decl.clone(), text(&file, fs));
                    }
                    None => m.put("diffuse", sp("reflectance"), nums(&refl, sp("reflectance"))),
                }
                if let Some(a) = a {
                    if a.0 != a.1 {
                        return Err((
                            a.2.start,
                            format!(
                                "{}: anisotropic roughness is unsupported for a coated diffuse",
                                p.what
                            ),
                        ));
                    }
                    Self::put_alpha(&mut m, a);
                }
                false
            }
            "dielectric" | "thindielectric" => {
                let (ior, es) = eta(p)?;
                let a = if kind == "dielectric" {
                    Self::alphas(p)?
                } else {
                    None
                };
                let k = match (kind, &a) {
                    ("thindielectric", _) => "thin_glass",
                    (_, None) => "glass",
                    _ => "rough_glass",
                };
                m.put("kind", ks.clone(), text(k, ks.clone()));
                m.put("ior", es.clone(), num(ior, es));
                if let Some(a) = a {
                    Self::put_alpha(&mut m, a);
                }
                false
            }
            "conductor" => {
                let a = Self::alphas(p)?;
                m.put(
                    "kind",
                    ks.clone(),
                    text(
                        if a.is_some() {
                            "rough_conductor"
                        } else {
                            "conductor"
                        },
                        ks.clone(),
                    ),
                );
                let eta = p.spectrum("eta", false)?;
                let k = p.spectrum("k", false)?;
                let metal = |s: &str, part: &str| {
                    s.strip_prefix("metal-")
                        .and_then(|s| s.strip_suffix(part))
                        .filter(|m| METALS.contains(m))
                        .map(str::to_owned)
                };
                match (eta, k) {
                    (None, None) => m.put("metal", at.clone(), text("Cu", at.clone())),
                    (Some((Spectrum::Named(e), q)), Some((Spectrum::Named(kk), _))) => {
                        let (Some(a), Some(b)) = (metal(&e, "-eta"), metal(&kk, "-k")) else {
                            return Err((
                                q.span.start,
                                format!(
                                    "{}: the spectra \"{e}\" and \"{kk}\" are unsupported (the supported: `metal-X-eta` with `metal-X-k`, X one of {})",
                                    p.what,
                                    METALS.join(", ")
                                ),
                            ));
                        };
                        if a != b {
                            return Err((
                                q.span.start,
                                format!("{}: `eta` and `k` name different metals", p.what),
                            ));
                        }
                        m.put("metal", q.span.clone(), text(&a, q.span.clone()));
                    }
                    (Some((Spectrum::Rgb(e), q)), Some((Spectrum::Rgb(kk), r))) => {
                        m.put("eta", q.decl.clone(), nums(&e, q.span.clone()));
                        m.put("k", r.decl.clone(), nums(&kk, r.span.clone()));
                    }
                    (Some((_, q)), _) | (_, Some((_, q))) => {
                        return Err((
                            q.decl.start,
                            format!(
                                "{}: give `eta` and `k` both as `rgb` or both as named metal spectra",
                                p.what
                            ),
                        ));
                    }
                }
                if let Some(a) = a {
                    Self::put_alpha(&mut m, a);
                }
                false
            }
            "interface" => true,
            _ => {
                return Err((
                    ks.start,
                    format!(
                        "material \"{kind}\" is unsupported (the supported: diffuse, coateddiffuse, dielectric, thindielectric, conductor, interface)"
                    ),
                ));
            }
        };
        p.finish()?;
        if !interface {
            self.materials.push(m.node());
        }
        Ok(interface)
    }

    /// `transform = { matrix = […] }` (row-major) of `m`, unless it is the identity.
    pub(super) fn transform(&self, t: &mut Tab, m: DMat4, at: &Range<usize>) {
        if m != DMat4::IDENTITY {
            let mut x = Tab::new(at.clone());
            x.put(
                "matrix",
                at.clone(),
                nums(&m.transpose().to_cols_array(), at.clone()),
            );
            t.put("transform", at.clone(), x.node());
        }
    }

    /// `Shape "kind"`.
    pub(super) fn shape(
        &mut self,
        kind: &str,
        ks: Range<usize>,
        at: &Range<usize>,
        p: &Params,
    ) -> Result<(), Fail> {
        let emits = self.gfx.area.is_some();
        // An emitter with one emitting side: its orientation matters (pbrt's rules).
        let sided = matches!(self.gfx.area, Some((_, _, false)));
        if emits && self.group.is_some() {
            return Err((
                at.start,
                "an area light inside `ObjectBegin` is unsupported".to_owned(),
            ));
        }
        let swaps = DMat4::from_cols(
            self.gfx.ctm.x_axis,
            self.gfx.ctm.y_axis,
            self.gfx.ctm.z_axis,
            DVec4::W,
        )
        .determinant()
            < 0.0;
        let mut ctm = self.gfx.ctm;
        let mut tables = Vec::new();
        let mut t = Tab::new(at.clone());
        let put_f = |t: &mut Tab, key: &str, name: &str, d: Option<f64>| -> Result<(), Fail> {
            match p.float(name)? {
                Some((x, q)) => t.put(key, q.decl.clone(), num(x, q.span.clone())),
                None => {
                    if let Some(d) = d {
                        t.put(key, at.clone(), num(d, at.clone()));
                    }
                }
            }
            Ok(())
        };
        let facing = match kind {
            "sphere" => {
                t.put("shape", ks.clone(), text("sphere", ks.clone()));
                put_f(&mut t, "radius", "radius", Some(1.0))?;
                put_f(&mut t, "z_min", "zmin", None)?;
                put_f(&mut t, "z_max", "zmax", None)?;
                put_f(&mut t, "phi_max", "phimax", None)?;
                Facing::Quadric
            }
            "cylinder" => {
                t.put("shape", ks.clone(), text("cylinder", ks.clone()));
                put_f(&mut t, "radius", "radius", Some(1.0))?;
                put_f(&mut t, "z_min", "zmin", Some(-1.0))?;
                put_f(&mut t, "z_max", "zmax", Some(1.0))?;
                put_f(&mut t, "phi_max", "phimax", None)?;
                Facing::Quadric
            }
            "disk" => {
                t.put("shape", ks.clone(), text("disk", ks.clone()));
                put_f(&mut t, "radius", "radius", Some(1.0))?;
                put_f(&mut t, "inner_radius", "innerradius", None)?;
                put_f(&mut t, "phi_max", "phimax", None)?;
                let h = p.float("height")?;
                if let Some((x, q)) = &h {
                    t.put("height", q.decl.clone(), num(*x, q.span.clone()));
                }
                if sided && (self.gfx.reverse ^ swaps) {
                    // Face −z: mirror the disk's frame in its own plane.
                    let z = h.map_or(0.0, |v| v.0);
                    ctm = ctm
                        * DMat4::from_translation(DVec3::new(0.0, 0.0, z))
                        * DMat4::from_scale(DVec3::new(1.0, 1.0, -1.0))
                        * DMat4::from_translation(DVec3::new(0.0, 0.0, -z));
                }
                Facing::Placed
            }
            "trianglemesh" => {
                let (pos, pp) = p
                    .nums("P", "point3", 0, 3)?
                    .ok_or((at.start, format!("{}: missing `point3 P`", p.what)))?;
                let idx = match p.nums("indices", "integer", 0, 3)? {
                    Some((v, q)) => (v, q.span.clone(), q.decl.clone()),
                    None if pos.len() == 9 => (vec![0.0, 1.0, 2.0], at.clone(), at.clone()),
                    None => {
                        return Err((at.start, format!("{}: missing `integer indices`", p.what)));
                    }
                };
                if let Some(x) = idx.0.iter().find(|x| x.fract() != 0.0 || **x < 0.0) {
                    return Err((
                        idx.1.start,
                        format!("{}: `indices` holds {x}, not an index", p.what),
                    ));
                }
                let mut ids = idx.0.clone();
                if sided && self.gfx.reverse {
                    for tri in ids.chunks_mut(3) {
                        tri.swap(1, 2);
                    }
                }
                t.put("shape", ks.clone(), text("triangles", ks.clone()));
                t.put("positions", pp.decl.clone(), rows(&pos, 3, pp.span.clone()));
                t.put("indices", idx.2, int_rows(&ids, 3, idx.1));
                if let Some((n, q)) = p.nums("N", "normal", 0, 3)? {
                    t.put("normals", q.decl.clone(), rows(&n, 3, q.span.clone()));
                }
                if let Some((uv, q)) = p.nums("uv", "point2", 0, 2)? {
                    t.put("uvs", q.decl.clone(), rows(&uv, 2, q.span.clone()));
                }
                Facing::Placed
            }
            "plymesh" => {
                let (file, q) = p
                    .string("filename")?
                    .ok_or((at.start, format!("{}: missing `string filename`", p.what)))?;
                if sided && self.gfx.reverse {
                    return Err((
                        at.start,
                        format!(
                            "{}: `ReverseOrientation` on an emitting PLY mesh is unsupported",
                            p.what
                        ),
                    ));
                }
                t.put("shape", ks.clone(), text("mesh", ks.clone()));
                t.put("path", q.decl.clone(), text(&file, q.span.clone()));
                Facing::Placed
            }
            "bilinearmesh" => {
                let (pos, pp) = p
                    .nums("P", "point3", 0, 3)?
                    .ok_or((at.start, format!("{}: missing `point3 P`", p.what)))?;
                let (idx, is) = match p.nums("indices", "integer", 0, 4)? {
                    Some((v, q)) => (v, q.span.clone()),
                    None if pos.len() == 12 => (vec![0.0, 1.0, 2.0, 3.0], at.clone()),
                    None => {
                        return Err((at.start, format!("{}: missing `integer indices`", p.what)));
                    }
                };
                let n = pos.len() / 3;
                let pt = |i: f64| -> Result<DVec3, Fail> {
                    if i.fract() != 0.0 || i < 0.0 || i as usize >= n {
                        return Err((
                            is.start,
                            format!("{}: `indices` holds {i}, not one of the {n} points", p.what),
                        ));
                    }
                    let k = 3 * i as usize;
                    Ok(DVec3::new(pos[k], pos[k + 1], pos[k + 2]))
                };
                for q in idx.chunks(4) {
                    let [p00, p10, p01, p11] = [pt(q[0])?, pt(q[1])?, pt(q[2])?, pt(q[3])?];
                    let (mut u, mut v) = (p10 - p00, p01 - p00);
                    let size = u.length().max(v.length());
                    if (p00 + p11 - p10 - p01).length() > 1e-6 * size {
                        return Err((
                            is.start,
                            format!(
                                "{}: a patch that is not a flat parallelogram is unsupported (only those are quads)",
                                p.what
                            ),
                        ));
                    }
                    if sided && self.gfx.reverse {
                        std::mem::swap(&mut u, &mut v);
                    }
                    let mut quad = Tab::new(at.clone());
                    quad.put("shape", ks.clone(), text("quad", ks.clone()));
                    quad.put(
                        "corner",
                        pp.decl.clone(),
                        nums(&p00.to_array(), pp.span.clone()),
                    );
                    quad.put(
                        "edge_u",
                        pp.decl.clone(),
                        nums(&u.to_array(), pp.span.clone()),
                    );
                    quad.put(
                        "edge_v",
                        pp.decl.clone(),
                        nums(&v.to_array(), pp.span.clone()),
                    );
                    tables.push(quad);
                }
                Facing::Placed
            }
            _ => {
                return Err((
                    ks.start,
                    format!(
                        "shape \"{kind}\" is unsupported (the supported: sphere, cylinder, disk, trianglemesh, plymesh, bilinearmesh)"
                    ),
                ));
            }
        };
        p.finish()?;
        if sided && facing == Facing::Quadric && (self.gfx.reverse ^ swaps) {
            return Err((
                at.start,
                format!(
                    "{}: an emitting {kind} facing inwards (`ReverseOrientation` or a mirroring transform) is unsupported",
                    p.what
                ),
            ));
        }
        if tables.is_empty() {
            tables.push(t);
        }
        let material = match (&self.gfx.area, &self.gfx.material) {
            (Some((name, span, _)), _) => text(name, span.clone()),
            (None, MatRef::Interface) => return Ok(()),
            (None, MatRef::Name(name, span)) => text(name, span.clone()),
            (None, MatRef::Default) => {
                if !self.default_material {
                    self.default_material = true;
                    let mut m = Tab::new(at.clone());
                    m.put("name", at.clone(), text("#default", at.clone()));
                    m.put("kind", at.clone(), text("lambert", at.clone()));
                    m.put("diffuse", at.clone(), nums(&[0.5; 3], at.clone()));
                    self.materials.push(m.node());
                }
                text("#default", at.clone())
            }
        };
        for mut t in tables {
            t.put("material", material.span.clone(), material.clone());
            self.transform(&mut t, ctm, at);
            match &mut self.group {
                Some(g) => g.objects.push(t.node()),
                None => self.objects.push(t.node()),
            }
        }
        Ok(())
    }
}
