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
                if let Some(q) = p.get("filename") {
                    return Err((
                        q.decl.start,
                        format!(
                            "{}: an image map (`filename`, pbrt-v4's equal-area square map) is unsupported",
                            p.what
                        ),
                    ));
                }
                if self.environment.is_some() {
                    return Err((
                        at.start,
                        "a second `LightSource \"infinite\"` is unsupported".to_owned(),
                    ));
                }
                let radiance = Self::rgb(p, "L", [1.0; 3])?;
                p.finish()?;
                let mut e = Tab::new(at.clone());
                e.put(
                    "radiance",
                    sp("L"),
                    nums(&radiance.map(|c| c * scale), sp("L")),
                );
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
