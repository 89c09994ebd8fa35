//! Point, spot and directional lights (pbrt-v4 §12.1, §12.4). A point light of intensity `I`
//! at `x` gives radiance `I / |x − p|²` at `p` (inverse-square falloff); a spot light is a
//! point light whose intensity is scaled by `smoothstep(cos θ; cos θ_total, cos θ_start)` of
//! the angle `θ` from its axis (pbrt-v4 §12.1.2); a directional light gives the same
//! irradiance `E` everywhere, arriving along its direction. Area lights (emissive shapes)
//! and the environment are in [`crate::emitter`].

use glam::{Vec3, Vec3A};
use raycast_core::{Interval, Ray, SurfaceHit};

/// Why a light cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum LightError {
    /// A parameter is NaN or infinite.
    #[error("`{0}` must be finite")]
    NotFinite(&'static str),
    /// A colour has a negative component.
    #[error("`{0}` must not be negative")]
    Negative(&'static str),
    /// A direction has zero length.
    #[error("`{0}` must not be the zero vector")]
    ZeroVector(&'static str),
    /// A cone angle out of range.
    #[error("`{0}` must lie in (0, 180] degrees (falloff: in [0, cone_deg])")]
    Angle(&'static str),
}

impl LightError {
    /// What is wrong, without the parameter's name (for messages that name it their own
    /// way, as a scene file's key path does).
    #[must_use]
    pub const fn problem(&self) -> &'static str {
        match self {
            Self::NotFinite(_) => "must be finite",
            Self::Negative(_) => "must not be negative",
            Self::ZeroVector(_) => "must not be the zero vector",
            Self::Angle(_) => "must lie in (0, 180] degrees (falloff: in [0, cone_deg])",
        }
    }
}

/// `0` below `a`, `1` above `b`, Hermite in between (`1` when `a ≥ b` and `x ≥ b`).
#[inline]
fn smoothstep(x: f32, a: f32, b: f32) -> f32 {
    if a >= b {
        return if x >= b { 1.0 } else { 0.0 };
    }
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// How a spot light fades from its full cone to its edge.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SpotFalloff {
    /// A smoothstep in the cosine of the angle off the axis.
    #[default]
    Smoothstep,
    /// Linear in the angle off the axis (Mitsuba 3's `spot`).
    Linear,
}

/// The linear-in-angle fade of a spot whose full and zero cosines are `start` and `total`,
/// at cosine `cos`: 1 inside the full cone, 0 outside, `(θ_total − θ)/(θ_total − θ_start)`
/// between (Mitsuba 3's `spot` emitter, `falloff_curve`).
fn linear_fade(cos: f32, total: f32, start: f32) -> f32 {
    if cos >= start {
        return 1.0;
    }
    if !(cos > total) {
        return 0.0;
    }
    let (a, a_total, a_start) = (cos.acos(), total.acos(), start.acos());
    ((a_total - a) / (a_total - a_start)).clamp(0.0, 1.0)
}

/// A light source.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// An isotropic point source.
    Point {
        /// Position.
        position: Vec3A,
        /// Radiant intensity (per RGB channel).
        intensity: Vec3,
    },
    /// A point source shining into a cone.
    Spot {
        /// Position.
        position: Vec3A,
        /// Unit axis the light shines along.
        direction: Vec3A,
        /// Radiant intensity on the axis.
        intensity: Vec3,
        /// Cosine of the half-angle where the falloff starts.
        cos_start: f32,
        /// Cosine of the half-angle past which there is no light.
        cos_total: f32,
        /// How the light fades between the two.
        falloff: SpotFalloff,
    },
    /// A source at infinity.
    Directional {
        /// Unit direction the light travels in (from the light toward the scene).
        direction: Vec3A,
        /// Irradiance on a surface facing the light.
        irradiance: Vec3,
    },
}

/// Light arriving at a surface point, with the shadow ray that decides whether it gets there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Incident {
    /// Unit direction from the point toward the light.
    pub wi: Vec3A,
    /// Incident radiance scale: `I / d²` or `E`.
    pub li: Vec3,
    /// Shadow ray from the (offset) point toward the light.
    pub shadow: Ray,
    /// The part of the shadow ray that must be free.
    pub range: Interval,
}

fn colour(c: Vec3, name: &'static str) -> Result<Vec3, LightError> {
    if !c.is_finite() {
        Err(LightError::NotFinite(name))
    } else if c.min_element() < 0.0 {
        Err(LightError::Negative(name))
    } else {
        Ok(c)
    }
}

impl Light {
    /// A point light at `position` with `intensity` ≥ 0.
    pub fn point(position: Vec3A, intensity: Vec3) -> Result<Self, LightError> {
        if !position.is_finite() {
            return Err(LightError::NotFinite("position"));
        }
        Ok(Self::Point {
            position,
            intensity: colour(intensity, "intensity")?,
        })
    }

    /// A spot light at `position` shining along `direction` into a cone of half-angle
    /// `cone_deg`, fading smoothly from `cone_deg − falloff_deg` to `cone_deg`.
    pub fn spot(
        position: Vec3A,
        direction: Vec3A,
        intensity: Vec3,
        cone_deg: f32,
        falloff_deg: f32,
    ) -> Result<Self, LightError> {
        if !position.is_finite() {
            return Err(LightError::NotFinite("position"));
        }
        if !direction.is_finite() {
            return Err(LightError::NotFinite("direction"));
        }
        for (v, name) in [(cone_deg, "cone_deg"), (falloff_deg, "falloff_deg")] {
            if !v.is_finite() {
                return Err(LightError::NotFinite(name));
            }
        }
        if !(cone_deg > 0.0 && cone_deg <= 180.0) {
            return Err(LightError::Angle("cone_deg"));
        }
        if !(0.0..=cone_deg).contains(&falloff_deg) {
            return Err(LightError::Angle("falloff_deg"));
        }
        let direction = direction
            .try_normalize()
            .ok_or(LightError::ZeroVector("direction"))?;
        Ok(Self::Spot {
            position,
            direction,
            intensity: colour(intensity, "intensity")?,
            cos_start: (cone_deg - falloff_deg).to_radians().cos(),
            cos_total: cone_deg.to_radians().cos(),
            falloff: SpotFalloff::Smoothstep,
        })
    }

    /// This light with its fade `falloff`, when it is a spot light (other lights are
    /// returned as they are).
    #[must_use]
    pub fn with_spot_falloff(mut self, falloff: SpotFalloff) -> Self {
        if let Self::Spot { falloff: f, .. } = &mut self {
            *f = falloff;
        }
        self
    }

    /// A directional light travelling along `direction` (normalised here).
    pub fn directional(direction: Vec3A, irradiance: Vec3) -> Result<Self, LightError> {
        if !direction.is_finite() {
            return Err(LightError::NotFinite("direction"));
        }
        let direction = direction
            .try_normalize()
            .ok_or(LightError::ZeroVector("direction"))?;
        Ok(Self::Directional {
            direction,
            irradiance: colour(irradiance, "intensity")?,
        })
    }

    /// Every kind's name, as [`Light::kind`] gives it.
    pub const KINDS: [&'static str; 3] = ["point", "directional", "spot"];

    /// The kind's name as in scene files.
    #[must_use]
    pub const fn kind(&self) -> &'static str {
        match self {
            Self::Point { .. } => "point",
            Self::Spot { .. } => "spot",
            Self::Directional { .. } => "directional",
        }
    }

    /// What this light sends to the surface point `hit`, or `None` when it cannot reach it
    /// (a point light exactly at the point). Shadow rays start from the error-bounded offset
    /// origin of [`SurfaceHit::spawn_ray_to`], so no surface shadows itself.
    #[inline]
    #[must_use]
    pub fn incident(&self, hit: &SurfaceHit) -> Option<Incident> {
        match *self {
            Self::Point {
                position,
                intensity,
            } => {
                let to = position - hit.p;
                let d2 = to.length_squared();
                if !(d2 > 0.0 && d2.is_finite()) {
                    return None;
                }
                let (shadow, range) = hit.spawn_ray_to(position);
                Some(Incident {
                    wi: to / d2.sqrt(),
                    li: intensity / d2,
                    shadow,
                    range,
                })
            }
            Self::Spot {
                position,
                direction,
                intensity,
                cos_start,
                cos_total,
                falloff,
            } => {
                let to = position - hit.p;
                let d2 = to.length_squared();
                if !(d2 > 0.0 && d2.is_finite()) {
                    return None;
                }
                let wi = to / d2.sqrt();
                let cos = (-wi).dot(direction);
                let scale = match falloff {
                    SpotFalloff::Smoothstep => smoothstep(cos, cos_total, cos_start),
                    SpotFalloff::Linear => linear_fade(cos, cos_total, cos_start),
                };
                if scale <= 0.0 {
                    return None;
                }
                let (shadow, range) = hit.spawn_ray_to(position);
                Some(Incident {
                    wi,
                    li: intensity * (scale / d2),
                    shadow,
                    range,
                })
            }
            Self::Directional {
                direction,
                irradiance,
            } => {
                let wi = -direction;
                Some(Incident {
                    wi,
                    li: irradiance,
                    shadow: hit.spawn_ray(wi),
                    range: Interval::POSITIVE,
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    fn hit_at(p: Vec3A) -> SurfaceHit {
        SurfaceHit {
            t: 1.0,
            p,
            p_error: Vec3A::ZERO,
            normal: Vec3A::Y,
            shading_normal: Vec3A::Y,
            uv: Vec2::ZERO,
            prim: 0,
            part: 0,
        }
    }

    #[test]
    fn point_light_falls_off_with_the_square_of_distance() {
        let l = Light::point(Vec3A::new(0.0, 2.0, 0.0), Vec3::splat(8.0)).unwrap();
        let inc = l.incident(&hit_at(Vec3A::ZERO)).unwrap();
        assert_eq!(inc.li, Vec3::splat(2.0));
        assert!((inc.wi - Vec3A::Y).length() < 1e-6);
        // t = 1 on the shadow ray is the light itself; the range stops short of it.
        assert!(
            (inc.shadow.at(1.0) - Vec3A::new(0.0, 2.0, 0.0)).length() < 1e-6 && inc.range.max < 1.0
        );
        assert!(l.incident(&hit_at(Vec3A::new(0.0, 2.0, 0.0))).is_none());
    }

    /// The linear fade is Mitsuba's: full inside 20°, zero past 30°, and at 25° half way
    /// in angle (the smoothstep in the cosine gives another value there).
    #[test]
    fn a_linear_spot_fades_linearly_in_the_angle() {
        let spot = spot_30_10().with_spot_falloff(SpotFalloff::Linear);
        // The point at angle θ off the axis, on the plane 2 below the light.
        let at = |deg: f32| hit_at(Vec3A::new(2.0 * deg.to_radians().tan(), 0.0, 0.0));
        let li = |l: &Light, deg: f32| {
            l.incident(&at(deg)).map_or(0.0, |i| {
                let d2 = (Vec3A::new(0.0, 2.0, 0.0) - at(deg).p).length_squared();
                i.li.x * d2 / 8.0
            })
        };
        assert!((li(&spot, 10.0) - 1.0).abs() < 1e-5);
        assert!((li(&spot, 25.0) - 0.5).abs() < 1e-3, "{}", li(&spot, 25.0));
        assert!((li(&spot, 22.5) - 0.75).abs() < 1e-3, "{}", li(&spot, 22.5));
        assert_eq!(li(&spot, 31.0), 0.0);
        assert!((li(&spot_30_10(), 22.5) - li(&spot, 22.5)).abs() > 0.01);
        // Other lights ignore it.
        let p = Light::point(Vec3A::Y, Vec3::ONE).unwrap();
        assert_eq!(p.with_spot_falloff(SpotFalloff::Linear), p);
    }

    /// A spot light 2 above the origin shining down, intensity 8, cone 30°, falloff 10°.
    fn spot_30_10() -> Light {
        Light::spot(
            Vec3A::new(0.0, 2.0, 0.0),
            -Vec3A::Y,
            Vec3::splat(8.0),
            30.0,
            10.0,
        )
        .unwrap()
    }

    #[test]
    fn spot_light_fades_at_its_cone() {
        let l = spot_30_10();
        // On the axis: a point light.
        assert_eq!(
            l.incident(&hit_at(Vec3A::ZERO)).unwrap().li,
            Vec3::splat(2.0)
        );
        // 25° off the axis: inside the falloff band, dimmer; 35°: dark.
        let at = |deg: f32| Vec3A::new(2.0 * deg.to_radians().tan(), 0.0, 0.0);
        let mid = l.incident(&hit_at(at(25.0))).unwrap().li.x;
        let d2 = at(25.0).x.powi(2) + 4.0;
        assert!(mid > 0.0 && mid < 8.0 / d2, "{mid}");
        assert!(l.incident(&hit_at(at(35.0))).is_none());
        assert_eq!(
            Light::spot(Vec3A::ZERO, Vec3A::Y, Vec3::ONE, 200.0, 1.0),
            Err(LightError::Angle("cone_deg"))
        );
    }

    #[test]
    fn directional_light_is_uniform() {
        let l = Light::directional(Vec3A::new(0.0, -2.0, 0.0), Vec3::ONE).unwrap();
        let a = l.incident(&hit_at(Vec3A::ZERO)).unwrap();
        let b = l.incident(&hit_at(Vec3A::splat(1e6))).unwrap();
        assert_eq!(a.li, b.li);
        assert_eq!(a.wi, Vec3A::Y);
        assert_eq!(a.range.max, f32::INFINITY);
    }

    #[test]
    fn bad_lights_are_errors() {
        assert_eq!(
            Light::point(Vec3A::NAN, Vec3::ONE),
            Err(LightError::NotFinite("position"))
        );
        assert_eq!(
            Light::point(Vec3A::ZERO, Vec3::new(1.0, -1.0, 0.0)),
            Err(LightError::Negative("intensity"))
        );
        assert_eq!(
            Light::directional(Vec3A::ZERO, Vec3::ONE),
            Err(LightError::ZeroVector("direction"))
        );
    }

    #[test]
    fn spot_light_scales_by_the_smoothstep_of_its_band() {
        // Cone 30°, falloff 10°: full intensity inside 20°, none past 30°, and in between
        // t²(3 − 2t) with t = (cos θ − cos 30°)/(cos 20° − cos 30°) (pbrt-v4 §12.1.2), in f64.
        let l = spot_30_10();
        let cos = |deg: f64| deg.to_radians().cos();
        for deg in [10.0f64, 21.0, 25.0, 29.0] {
            let p = Vec3A::new(2.0 * deg.to_radians().tan() as f32, 0.0, 0.0);
            let d2 = f64::from(p.x).powi(2) + 4.0;
            let t = ((cos(deg) - cos(30.0)) / (cos(20.0) - cos(30.0))).clamp(0.0, 1.0);
            let want = 8.0 * t * t * (3.0 - 2.0 * t) / d2;
            let inc = l.incident(&hit_at(p)).unwrap();
            let got = f64::from(inc.li.x);
            assert!((got - want).abs() <= 1e-4 * want, "{deg}°: {got} vs {want}");
            let to = (Vec3A::new(0.0, 2.0, 0.0) - p).normalize();
            assert!((inc.wi - to).length() < 1e-6, "{deg}°: {}", inc.wi);
        }
        // At the light itself, and so far that the squared distance overflows: nothing.
        assert!(l.incident(&hit_at(Vec3A::new(0.0, 2.0, 0.0))).is_none());
        let far =
            Light::spot(Vec3A::new(0.0, 3e19, 0.0), -Vec3A::Y, Vec3::ONE, 30.0, 10.0).unwrap();
        assert!(far.incident(&hit_at(Vec3A::ZERO)).is_none());
        // No falloff band: a hard edge at the cone.
        let hard = Light::spot(Vec3A::new(0.0, 2.0, 0.0), -Vec3A::Y, Vec3::ONE, 30.0, 0.0).unwrap();
        let at = |deg: f32| hit_at(Vec3A::new(2.0 * deg.to_radians().tan(), 0.0, 0.0));
        let inside = hard.incident(&at(29.5)).unwrap();
        let d2 = (2.0 * 29.5f32.to_radians().tan()).powi(2) + 4.0;
        assert!((inside.li.x - 1.0 / d2).abs() < 1e-6, "{}", inside.li);
        assert!(hard.incident(&at(30.5)).is_none());
    }

    #[test]
    fn spot_cones_out_of_range_are_errors_naming_the_parameter() {
        let spot =
            |cone: f32, falloff: f32| Light::spot(Vec3A::ZERO, Vec3A::Y, Vec3::ONE, cone, falloff);
        assert!(spot(180.0, 0.0).is_ok() && spot(0.01, 0.01).is_ok());
        assert_eq!(spot(0.0, 0.0), Err(LightError::Angle("cone_deg")));
        assert_eq!(spot(30.0, 31.0), Err(LightError::Angle("falloff_deg")));
        assert_eq!(spot(30.0, -1.0), Err(LightError::Angle("falloff_deg")));
        assert_eq!(spot(f32::NAN, 1.0), Err(LightError::NotFinite("cone_deg")));
        assert_eq!(
            spot(30.0, f32::NAN),
            Err(LightError::NotFinite("falloff_deg"))
        );
    }
}
