//! pbrt's `LightSource` kinds as `[[light]]` tables and the `[environment]`.

use super::*;

impl Tr<'_> {
    /// `LightSource "kind"`.
    pub(super) fn light(
        &mut self,
        kind: &str,
        ks: Range<usize>,
        at: &Range<usize>,
        p: &Params,
    ) -> Result<(), Fail> {
        let scale = p.float("scale")?.map_or(1.0, |v| v.0);
        let point = |name: &str, d: [f64; 3]| -> Result<DVec3, Fail> {
            Ok(DVec3::from(p.three(name, "point3")?.map_or(d, |v| v.0)))
        };
        let ctm = self.gfx.ctm;
        let mut l = Tab::new(at.clone());
        let sp = |n: &str| p.get(n).map_or(at.clone(), |q| q.span.clone());
        match kind {
            "point" | "spot" => {
                let i = Self::rgb(p, "I", [1.0; 3])?;
                let from = point("from", [0.0; 3])?;
                l.put("kind", ks.clone(), text(kind, ks.clone()));
                l.put(
                    "position",
                    sp("from"),
                    nums(&ctm.transform_point3(from).to_array(), sp("from")),
                );
                l.put("intensity", sp("I"), nums(&i.map(|c| c * scale), sp("I")));
                if kind == "spot" {
                    let to = point("to", [0.0, 0.0, 1.0])?;
                    l.put(
                        "direction",
                        sp("to"),
                        nums(&ctm.transform_vector3(to - from).to_array(), sp("to")),
                    );
                    let cone = p.float("coneangle")?.map_or(30.0, |v| v.0);
                    let delta = p.float("conedelta")?.map_or(5.0, |v| v.0);
                    l.put("cone_deg", sp("coneangle"), num(cone, sp("coneangle")));
                    l.put("falloff_deg", sp("conedelta"), num(delta, sp("conedelta")));
                }
            }
            "distant" => {
                let radiance = Self::rgb(p, "L", [1.0; 3])?;
                let from = point("from", [0.0; 3])?;
                let to = point("to", [0.0, 0.0, 1.0])?;
                l.put("kind", ks.clone(), text("directional", ks.clone()));
                l.put(
                    "direction",
                    sp("to"),
                    nums(&ctm.transform_vector3(to - from).to_array(), sp("to")),
                );
                l.put(
                    "intensity",
                    sp("L"),
                    nums(&radiance.map(|c| c * scale), sp("L")),
                );
            }
            "infinite" => {
                if self.environment.is_some() {
                    return Err((
                        at.start,
                        "a second `LightSource \"infinite\"` is unsupported".to_owned(),
                    ));
                }
                let mut e = Tab::new(at.clone());
                if let Some((file, q)) = p.string("filename")? {
                    // pbrt-v4's image infinite light: an equal-area square map in the
                    // light's frame (`ImageInfiniteLight`, looked up unfiltered), which the
                    // CTM places.
                    if let Some(l) = p.get("L") {
                        return Err((
                            l.decl.start,
                            format!("{}: give `L` or `filename`, not both", p.what),
                        ));
                    }
                    let (fs, fd) = (q.span.clone(), q.decl.clone());
                    e.put("map", fd.clone(), text(&file, fs.clone()));
                    e.put("layout", fd, text("equal_area", fs));
                    e.put("scale", sp("scale"), num(scale, sp("scale")));
                    self.transform(&mut e, ctm, at);
                } else {
                    let radiance = Self::rgb(p, "L", [1.0; 3])?;
                    e.put(
                        "radiance",
                        sp("L"),
                        nums(&radiance.map(|c| c * scale), sp("L")),
                    );
                }
                p.finish()?;
                self.environment = Some(e.node());
                return Ok(());
            }
            _ => {
                return Err((
                    ks.start,
                    format!(
                        "light \"{kind}\" is unsupported (the supported: point, spot, distant, infinite)"
                    ),
                ));
            }
        }
        p.finish()?;
        self.lights.push(l.node());
        Ok(())
    }
}
