//! The extremes suite: named deterministic cases, each run once per [`Accuracy`] preset,
//! printed as a table so the speed/accuracy trade is visible, and failing only where a
//! preset breaks the guarantee it documents (`raycast_core::Accuracy`: `Fast` promises
//! nothing beyond "usually right", `Robust` and `Exact` promise their stated error bounds,
//! no leaks and no self-hits).
//!
//! A [`Case`] says from which preset on its expectation is guaranteed; below that, a miss is
//! reported as `~` (allowed degradation) rather than as a failure. Cases that f32 cannot do
//! at all are marked informational ([`Case::informational`]) and say why in their note.
//! [`core_cases`] covers what `raycast-core` alone decides (slab tests, ray offsets);
//! shapes and meshes add theirs in the facade's `tests/extremes.rs`.

use glam::Vec3A;
use raycast_core::{Aabb, Accuracy, Interval, Ray, offset_ray_origin};
use std::fmt::Write as _;

/// The result of one case under one preset.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// True when the case's expectation holds.
    pub ok: bool,
    /// What happened, in a few words (the table cell).
    pub note: String,
}

impl Outcome {
    /// The expectation holds.
    #[must_use]
    pub fn pass(note: impl Into<String>) -> Self {
        Self {
            ok: true,
            note: note.into(),
        }
    }

    /// The expectation does not hold.
    #[must_use]
    pub fn fail(note: impl Into<String>) -> Self {
        Self {
            ok: false,
            note: note.into(),
        }
    }

    /// `pass` when `ok`, else `fail`, with the same note.
    #[must_use]
    pub fn check(ok: bool, note: impl Into<String>) -> Self {
        Self {
            ok,
            note: note.into(),
        }
    }

    /// A hit is expected at `want` (f64 reference): passes when `got` is within `rel` of it
    /// relative to `scale` (the magnitude of the coordinates involved); the note gives the error.
    #[must_use]
    pub fn expect_t(got: Option<f32>, want: f64, rel: f64, scale: f64) -> Self {
        match got {
            None => Self::fail("miss"),
            Some(t) if !t.is_finite() => Self::fail(format!("t = {t}")),
            Some(t) => {
                let err = (f64::from(t) - want).abs() / scale.max(f64::MIN_POSITIVE);
                Self::check(err <= rel, format!("hit, err {err:.1e}"))
            }
        }
    }

    /// A miss is expected.
    #[must_use]
    pub fn expect_miss(got: Option<f32>) -> Self {
        match got {
            None => Self::pass("miss"),
            Some(t) => Self::fail(format!("hit at {t:e}")),
        }
    }
}

/// Which presets a case's expectation is guaranteed for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Guarantee {
    /// Every preset from this one on (`Fast < Robust < Exact`).
    From(Accuracy),
    /// None: shown for information (for example what f32 cannot resolve).
    Informational,
}

/// One named deterministic case.
pub struct Case {
    /// Name shown in the table.
    pub name: String,
    /// From which preset on the expectation must hold.
    pub guarantee: Guarantee,
    run: Box<dyn Fn(Accuracy) -> Outcome>,
}

impl Case {
    /// A case whose expectation every preset guarantees.
    pub fn always(name: impl Into<String>, run: impl Fn(Accuracy) -> Outcome + 'static) -> Self {
        Self::from(name, Accuracy::Fast, run)
    }

    /// A case guaranteed from preset `min` on.
    pub fn from(
        name: impl Into<String>,
        min: Accuracy,
        run: impl Fn(Accuracy) -> Outcome + 'static,
    ) -> Self {
        Self {
            name: name.into(),
            guarantee: Guarantee::From(min),
            run: Box::new(run),
        }
    }

    /// A case no preset guarantees (it shows a limit; the note says which).
    pub fn informational(
        name: impl Into<String>,
        run: impl Fn(Accuracy) -> Outcome + 'static,
    ) -> Self {
        Self {
            name: name.into(),
            guarantee: Guarantee::Informational,
            run: Box::new(run),
        }
    }

    /// True when the expectation must hold under `a`.
    #[must_use]
    pub fn guaranteed(&self, a: Accuracy) -> bool {
        matches!(self.guarantee, Guarantee::From(min) if a >= min)
    }
}

/// The outcomes of a set of cases for every preset.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// `(case name, guarantee, outcome per preset in Accuracy::ALL order)`.
    pub rows: Vec<(String, Guarantee, [Outcome; 3])>,
}

/// Runs every case under every preset. A case that panics is recorded as a failure
/// ("panic") rather than stopping the suite.
#[must_use]
pub fn run(cases: &[Case]) -> Table {
    let rows = cases
        .iter()
        .map(|c| {
            let out = Accuracy::ALL.map(|a| {
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| (c.run)(a)))
                    .unwrap_or_else(|_| Outcome::fail("panic"))
            });
            (c.name.clone(), c.guarantee, out)
        })
        .collect();
    Table { rows }
}

impl Table {
    /// Every `(case, preset, note)` where a guaranteed expectation does not hold.
    #[must_use]
    pub fn failures(&self) -> Vec<(String, Accuracy, String)> {
        let mut v = Vec::new();
        for (name, g, out) in &self.rows {
            for (a, o) in Accuracy::ALL.iter().zip(out) {
                if !o.ok && matches!(g, Guarantee::From(min) if a >= min) {
                    v.push((name.clone(), *a, o.note.clone()));
                }
            }
        }
        v
    }

    /// The table in Markdown: `✓` holds, `~` does not hold where the preset does not
    /// promise it, `✗` breaks a guarantee.
    #[must_use]
    pub fn render(&self) -> String {
        let mut s =
            String::from("| case | guaranteed | fast | robust | exact |\n|---|---|---|---|---|\n");
        for (name, g, out) in &self.rows {
            let gtext = match g {
                Guarantee::From(a) => format!("{}+", a.name()),
                Guarantee::Informational => "info".to_string(),
            };
            let _ = write!(s, "| {name} | {gtext} |");
            for (a, o) in Accuracy::ALL.iter().zip(out) {
                let mark = match (o.ok, matches!(g, Guarantee::From(min) if a >= min)) {
                    (true, _) => "✓",
                    (false, false) => "~",
                    (false, true) => "✗",
                };
                let _ = write!(s, " {mark} {} |", o.note);
            }
            s.push('\n');
        }
        s
    }
}

/// Cases decided by `raycast-core` alone: the slab test on zero-thickness boxes, zero,
/// tiny and denormal direction components, coordinates near `1e30` and `1e-30`, and ray
/// offsets at those scales. Every preset must pass them (core has no preset of its own).
#[must_use]
pub fn core_cases() -> Vec<Case> {
    let slab = |b: Aabb, r: Ray| b.intersect_ray(&r, Interval::POSITIVE).map(|i| i.min);
    vec![
        Case::always("box: ray in the plane of a zero-thickness box", move |_| {
            let flat = Aabb::new(Vec3A::new(0.0, 0.0, 1.0), Vec3A::new(1.0, 1.0, 1.0));
            Outcome::expect_t(
                slab(flat, Ray::new(Vec3A::new(-1.0, 0.5, 1.0), Vec3A::X)),
                1.0,
                1e-6,
                1.0,
            )
        }),
        Case::always("box: zero-thickness box seen face-on", move |_| {
            let flat = Aabb::new(Vec3A::new(0.0, 0.0, 1.0), Vec3A::new(1.0, 1.0, 1.0));
            Outcome::expect_t(
                slab(flat, Ray::new(Vec3A::new(0.5, 0.5, -3.0), Vec3A::Z)),
                4.0,
                1e-6,
                4.0,
            )
        }),
        Case::always("box: zero-volume box (a point) hit exactly", move |_| {
            let dot = Aabb::new(Vec3A::splat(2.0), Vec3A::splat(2.0));
            Outcome::expect_t(slab(dot, Ray::new(Vec3A::ZERO, Vec3A::ONE)), 2.0, 1e-6, 2.0)
        }),
        Case::always(
            "box: ±0 direction components, origin on a slab plane",
            move |_| {
                let b = Aabb::new(Vec3A::ZERO, Vec3A::ONE);
                let a = slab(
                    b,
                    Ray::new(Vec3A::new(1.0, 0.0, -1.0), Vec3A::new(-0.0, 0.0, 1.0)),
                );
                let m = slab(
                    b,
                    Ray::new(
                        Vec3A::new(1.0 + f32::EPSILON, 0.5, -1.0),
                        Vec3A::new(-0.0, 0.0, 1.0),
                    ),
                );
                Outcome::check(
                    a.is_some() && m.is_none(),
                    format!("on plane {:?}, beside {:?}", a.is_some(), m.is_some()),
                )
            },
        ),
        Case::always("box: denormal direction components", move |_| {
            let b = Aabb::new(Vec3A::ZERO, Vec3A::ONE);
            let tiny = f32::from_bits(1);
            let r = Ray::new(Vec3A::new(-1.0, 0.5, 0.5), Vec3A::new(1.0, tiny, -tiny));
            Outcome::expect_t(slab(b, r), 1.0, 1e-6, 1.0)
        }),
        Case::always("box: all-denormal direction", move |_| {
            let b = Aabb::new(Vec3A::ZERO, Vec3A::ONE);
            let tiny = f32::from_bits(3);
            let r = Ray::new(Vec3A::new(-1.0, 0.5, 0.5), Vec3A::new(tiny, 0.0, 0.0));
            let t = slab(b, r);
            Outcome::check(
                t.is_some_and(|t| t > 1e38),
                format!("{:?}", t.map(|t| format!("{t:e}"))),
            )
        }),
        Case::always("box: coordinates near 1e30", move |_| {
            let b = Aabb::new(Vec3A::splat(1e30), Vec3A::splat(2e30));
            let r = Ray::new(Vec3A::ZERO, Vec3A::ONE);
            Outcome::expect_t(slab(b, r), 1e30, 1e-6, 1e30)
        }),
        Case::always("box: coordinates near 1e-30", move |_| {
            let b = Aabb::new(Vec3A::splat(1e-30), Vec3A::splat(2e-30));
            let r = Ray::new(Vec3A::ZERO, Vec3A::ONE);
            Outcome::expect_t(slab(b, r), 1e-30, 1e-6, 1e-30)
        }),
        Case::always("box: f32::MAX box from inside", move |_| {
            let b = Aabb::new(Vec3A::splat(-f32::MAX), Vec3A::splat(f32::MAX));
            let r = Ray::new(Vec3A::new(1e30, -3.0, 0.0), Vec3A::new(0.3, -1.0, 1e-20));
            Outcome::check(slab(b, r) == Some(0.0), "entered at t = 0")
        }),
        Case::always(
            "offset: spawn origin escapes the error box at 1e30 and 1e-30",
            move |_| {
                let ok = [1e30f32, 1e-30].iter().all(|&s| {
                    let p = Vec3A::new(s, -0.5 * s, 2.0 * s);
                    let e = p.abs() * raycast_core::gamma(5);
                    let o = offset_ray_origin(p, e, Vec3A::Y, Vec3A::Y);
                    f64::from(o.y) - f64::from(p.y) >= f64::from(e.y) && o.is_finite()
                });
                Outcome::check(
                    ok,
                    if ok {
                        "moved ≥ p_error"
                    } else {
                        "stayed in the error box"
                    },
                )
            },
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn core_cases_pass_and_render() {
        let t = run(&core_cases());
        assert!(t.failures().is_empty(), "{}", t.render());
        let text = t.render();
        assert!(
            text.starts_with("| case |") && text.matches('\n').count() == core_cases().len() + 2
        );
    }

    #[test]
    fn failures_respect_guarantees() {
        let cases = vec![
            Case::from("robust only", Accuracy::Robust, |a| {
                Outcome::check(a != Accuracy::Fast, "x")
            }),
            Case::from("broken exact", Accuracy::Robust, |a| {
                Outcome::check(a != Accuracy::Exact, "y")
            }),
            Case::informational("f32 limit", |_| Outcome::fail("cannot")),
            Case::always("panics", |_| panic!("boom")),
        ];
        let t = run(&cases);
        let f = t.failures();
        assert_eq!(f.len(), 4, "{f:?}");
        assert!(
            f.iter()
                .any(|x| x.0 == "broken exact" && x.1 == Accuracy::Exact)
        );
        assert!(f.iter().filter(|x| x.0 == "panics").count() == 3);
        let text = t.render();
        assert!(
            text.contains("| robust only | robust+ | ~ x | ✓ x | ✓ x |"),
            "{text}"
        );
        assert!(text.contains("✗ y") && text.contains("| f32 limit | info | ~ cannot"));
    }

    #[test]
    fn outcome_helpers() {
        assert!(Outcome::expect_t(Some(1.0), 1.0, 0.0, 1.0).ok);
        assert!(!Outcome::expect_t(Some(1.1), 1.0, 1e-3, 1.0).ok);
        assert!(!Outcome::expect_t(None, 1.0, 1.0, 1.0).ok);
        assert!(Outcome::expect_miss(None).ok && !Outcome::expect_miss(Some(2.0)).ok);
    }
}
