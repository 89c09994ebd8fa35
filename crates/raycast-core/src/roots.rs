//! Shared root finders of the geometry crates (the analytic shapes and the fluid
//! isosurfaces both need them, so they live here rather than in either).
//!
//! [`roots_in`] finds the real roots of a polynomial of degree ≤ 4 in an interval, by
//! isolation on the roots of its derivative (Collins & Loos, "Real zeros of polynomials", 1983, the "derivative
//! sequence" method): between consecutive critical points the polynomial is monotone, so
//! each piece holds at most one root, found by the Illinois variant of regula falsi with a
//! bisection safeguard to the requested width. No closed form (Ferrari's quartic formula is
//! notoriously unstable); every root with a sign change is found, a double root only where
//! the polynomial is exactly zero at a critical point.
//!
//! [`quadratic_stable`] is the cancellation-free quadratic (pbrt-v4 §6.8.5; Haines et al.,
//! *Ray Tracing Gems* ch. 7) and [`newton_step`] a guarded Newton step.

/// `c[0] + c[1] t + … + c[n] tⁿ` by Horner's rule.
#[inline]
pub fn eval(c: &[f64], t: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &k| acc * t + k)
}

/// The root of `f` in `[a, b]` (`f(a)`, `f(b)` of opposite signs) to width `tol`, or at most
/// `iters` steps: Illinois regula falsi, falling back to bisection when it stalls.
pub fn illinois(
    f: impl Fn(f64) -> f64,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    tol: f64,
    iters: u32,
) -> (f64, f64, f64) {
    let mut side = 0i8;
    for _ in 0..iters {
        if (b - a).abs() <= tol {
            break;
        }
        let mut m = (a * fb - b * fa) / (fb - fa);
        if !(m > a.min(b) && m < a.max(b)) {
            m = 0.5 * (a + b);
        }
        if m == a || m == b {
            break;
        }
        let fm = f(m);
        if fm == 0.0 {
            return (m, m, m);
        }
        if (fm < 0.0) == (fa < 0.0) {
            (a, fa) = (m, fm);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb) = (m, fm);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    let t = if fa.abs() <= fb.abs() { a } else { b };
    (t, a.min(b), a.max(b))
}

/// Up to four roots `(t, bracket_lo, bracket_hi)`, ascending (no allocation per ray).
#[derive(Clone, Copy, Debug, Default)]
pub struct Found {
    r: [(f64, f64, f64); 4],
    n: usize,
}

impl Found {
    #[inline]
    fn push(&mut self, r: (f64, f64, f64)) {
        if self.n < 4 {
            self.r[self.n] = r;
            self.n += 1;
        }
    }

    #[inline]
    fn last_t(&self) -> f64 {
        if self.n == 0 {
            f64::NEG_INFINITY
        } else {
            self.r[self.n - 1].0
        }
    }

    /// The roots found, ascending.
    #[inline]
    pub fn as_slice(&self) -> &[(f64, f64, f64)] {
        &self.r[..self.n]
    }
}

/// Pushes the real roots of `c` (degree = `c.len() − 1` ≤ 4) in `[lo, hi]`, ascending, each
/// as `(t, bracket_lo, bracket_hi)`.
pub fn roots_in(c: &[f64], lo: f64, hi: f64, tol: f64, out: &mut Found) {
    let n = c.len() - 1;
    if n == 0 {
        return;
    }
    // Cut [lo, hi] at the derivative's roots.
    let mut cuts = [lo; 6];
    let mut k = 1;
    if n > 1 {
        let mut dc = [0.0; 4];
        for i in 1..=n {
            dc[i - 1] = c[i] * i as f64;
        }
        let mut crit = Found::default();
        roots_in(&dc[..n], lo, hi, tol * 1e-3, &mut crit);
        for &(t, _, _) in crit.as_slice() {
            if t > cuts[k - 1] && t < hi {
                cuts[k] = t;
                k += 1;
            }
        }
    }
    cuts[k] = hi;
    k += 1;
    let f = |t: f64| eval(c, t);
    for w in cuts[..k].windows(2) {
        let (a, b) = (w[0], w[1]);
        let (fa, fb) = (f(a), f(b));
        if fa == 0.0 {
            if out.last_t() < a {
                out.push((a, a, a));
            }
        } else if fb != 0.0 && (fa < 0.0) != (fb < 0.0) {
            out.push(illinois(f, a, b, fa, fb, tol, 200));
        }
    }
    if f(hi) == 0.0 && out.last_t() < hi {
        out.push((hi, hi, hi));
    }
}

/// Roots of `a t² + 2 h t + c = 0` in f64 by the stable form `q = −(h + sign(h)√(h² − ac))`,
/// `t = q/a` and `t = c/q`: no subtraction of nearly equal numbers, and the linear case
/// `a = 0` falls out (`q/a` is infinite and dropped, `c/q` is the root). `disc` is
/// `h² − ac`, computed by the caller (who may know a cancellation-free form). The roots
/// come unsorted and possibly non-finite; callers sort and filter. `q = 0` (`h = 0` and
/// `disc = 0`, so `ac = 0`) is the double root `t = 0` when `a ≠ 0` (`c/q` would be
/// `0/0`), and no root when `a = 0` too.
#[inline]
pub fn quadratic_stable(a: f64, h: f64, c: f64, disc: f64) -> Option<(f64, f64)> {
    if !(disc >= 0.0) {
        return None;
    }
    let q = -(h + disc.sqrt().copysign(h));
    if q == 0.0 {
        return (a != 0.0).then_some((0.0, 0.0));
    }
    Some((q / a, c / q))
}

/// One Newton step on `f(t)` from `t` given value and derivative, kept only when it moves
/// the root by less than `limit` (a safeguard against flat spots).
#[inline]
pub fn newton_step(t: f64, f: f64, df: f64, limit: f64) -> f64 {
    let step = f / df;
    if step.is_finite() && step.abs() <= limit {
        t - step
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stable_quadratic_keeps_a_double_root_at_zero() {
        // -2t² = 0 (a ray tangent to a paraboloid at its vertex): both roots are 0, not NaN.
        assert_eq!(quadratic_stable(-2.0, 0.0, 0.0, 0.0), Some((0.0, 0.0)));
        assert_eq!(quadratic_stable(0.0, 0.0, 0.0, 0.0), None);
        assert_eq!(quadratic_stable(0.0, 0.0, 1.0, 0.0), None);
    }

    #[test]
    fn stable_quadratic_is_accurate_where_naive_cancels() {
        // t² − 2·1e4 t + 1 = 0: small root 1/(2e4) to relative 1e-8.
        let (t1, t0) = quadratic_stable(1.0, -1e4, 1.0, 1e8 - 1.0).unwrap();
        let exact = 1.0 / (1e4 + (1e8f64 - 1.0).sqrt());
        assert!((t0 - exact).abs() <= 1e-15 * exact.abs());
        assert!((t1 - (1e4 + (1e8f64 - 1.0).sqrt())).abs() < 1e-9);
        // Linear: a = 0 → one root.
        let (t0, t1) = quadratic_stable(0.0, 1.0, -4.0, 1.0).unwrap();
        assert!(t0 == 2.0 && !t1.is_finite() || t1 == 2.0 && !t0.is_finite());
        assert!(quadratic_stable(1.0, 0.0, 1.0, -1.0).is_none());
    }

    #[test]
    fn quartic_with_four_roots() {
        // (t − 1)(t − 2)(t − 3)(t − 4) = t⁴ − 10t³ + 35t² − 50t + 24.
        let mut out = Found::default();
        roots_in(&[24.0, -50.0, 35.0, -10.0, 1.0], 0.0, 10.0, 1e-13, &mut out);
        let ts: Vec<f64> = out.as_slice().iter().map(|r| r.0).collect();
        assert_eq!(ts.len(), 4);
        for (t, e) in ts.iter().zip([1.0, 2.0, 3.0, 4.0]) {
            assert!((t - e).abs() < 1e-10, "{ts:?}");
        }
        // A window holding two of them.
        out = Found::default();
        roots_in(&[24.0, -50.0, 35.0, -10.0, 1.0], 1.5, 3.5, 1e-13, &mut out);
        assert_eq!(out.as_slice().len(), 2);
        // No real roots: t⁴ + 1.
        out = Found::default();
        roots_in(&[1.0, 0.0, 0.0, 0.0, 1.0], -5.0, 5.0, 1e-13, &mut out);
        assert!(out.as_slice().is_empty());
    }

    #[test]
    fn horner_evaluates_the_polynomial() {
        // 1 + 2t + 3t² at 2 and −2; the empty polynomial is 0.
        assert_eq!(eval(&[1.0, 2.0, 3.0], 2.0), 17.0);
        assert_eq!(eval(&[1.0, 2.0, 3.0], -2.0), 9.0);
        assert_eq!(eval(&[], 5.0), 0.0);
    }

    #[test]
    fn illinois_converges_superlinearly_inside_its_bracket() {
        // t³ − 2 on [0, 2]: Illinois reaches 1e-12 in 12 evaluations (its order is about
        // 1.44); bisection would need 41 halvings of the width 2, and a secant step taken
        // outside the bracket or a missing halving stalls far short of it.
        let root = 2f64.cbrt();
        let (t, lo, hi) = illinois(|t| t * t * t - 2.0, 0.0, 2.0, -2.0, 6.0, 1e-12, 12);
        assert!((t - root).abs() < 1e-12, "{t} after 12 steps");
        assert!(lo <= root && root <= hi && hi - lo <= 1e-12, "[{lo}, {hi}]");
        // The same from a reversed bracket (a > b).
        let (t, lo, hi) = illinois(|t| t * t * t - 2.0, 2.0, 0.0, 6.0, -2.0, 1e-12, 12);
        assert!(
            (t - root).abs() < 1e-12 && lo <= root && root <= hi,
            "{t} [{lo}, {hi}]"
        );
        // An exact zero ends the search at once: its bracket is the point.
        assert_eq!(
            illinois(|t| t - 1.0, 0.0, 4.0, -1.0, 3.0, 1e-12, 50),
            (1.0, 1.0, 1.0)
        );
        // Out of steps, the end of smaller |f| and the bracket so far.
        let (t, lo, hi) = illinois(|t| t * t * t - 2.0, 0.0, 2.0, -2.0, 6.0, 1e-12, 0);
        assert_eq!((t, lo, hi), (0.0, 0.0, 2.0));
    }

    #[test]
    fn illinois_stops_at_the_requested_width() {
        // t³ − 2 on [0, 2] to 1e-3: the bracket is that narrow after 7 evaluations (widths
        // 2, …, 0.050, 1.3e-4), so the search ends there instead of running on to the last
        // bit or its step limit.
        let calls = std::cell::Cell::new(0u32);
        let f = |t: f64| {
            calls.set(calls.get() + 1);
            t * t * t - 2.0
        };
        let (_, lo, hi) = illinois(f, 0.0, 2.0, -2.0, 6.0, 1e-3, 100);
        assert!(hi - lo <= 1e-3, "[{lo}, {hi}]");
        assert!(calls.get() <= 7, "{} evaluations", calls.get());
        // With no width asked for, it ends when the secant point is an end of the bracket
        // (adjacent floats), long before its step limit.
        calls.set(0);
        let (t, _, _) = illinois(f, 0.0, 2.0, -2.0, 6.0, 0.0, 1000);
        assert!((t - 2f64.cbrt()).abs() <= 4.0 * f64::EPSILON, "{t}");
        assert!(calls.get() <= 40, "{} evaluations", calls.get());
    }

    #[test]
    fn illinois_bisects_when_the_secant_point_is_not_a_number() {
        // A step of ±f64::MAX at 1: the secant's numerator overflows (∞/∞), so each step
        // must fall back to the midpoint, which closes on the step like bisection.
        let step = |t: f64| if t < 1.0 { -f64::MAX } else { f64::MAX };
        let (t, lo, hi) = illinois(step, 0.25, 3.0, -f64::MAX, f64::MAX, 1e-9, 200);
        assert!(lo < 1.0 && 1.0 <= hi && hi - lo <= 1e-9, "[{lo}, {hi}]");
        assert!((t - 1.0).abs() <= 1e-9, "{t}");
    }

    #[test]
    fn close_roots_are_separated_at_the_critical_point() {
        // (t − 1)(t − 1.1): no sign change over [0, 2]; only the cut at the derivative's
        // root 1.05 splits the two.
        let mut out = Found::default();
        roots_in(&[1.1, -2.1, 1.0], 0.0, 2.0, 1e-13, &mut out);
        let ts: Vec<f64> = out.as_slice().iter().map(|r| r.0).collect();
        assert!(
            ts.len() == 2 && (ts[0] - 1.0).abs() < 1e-12 && (ts[1] - 1.1).abs() < 1e-12,
            "{ts:?}"
        );
    }

    #[test]
    fn exact_roots_at_cuts_and_ends_are_kept_once() {
        // t(t − 2) on [0, 2]: both roots are ends of the interval.
        let mut out = Found::default();
        roots_in(&[0.0, -2.0, 1.0], 0.0, 2.0, 1e-13, &mut out);
        assert_eq!(out.as_slice(), &[(0.0, 0.0, 0.0), (2.0, 2.0, 2.0)]);
        // (t − 1)²(t − 3) = t³ − 5t² + 7t − 3: the double root 1 is exactly zero at a
        // critical point (a cut), so it is found once, then 3.
        out = Found::default();
        roots_in(&[-3.0, 7.0, -5.0, 1.0], 0.0, 4.0, 1e-13, &mut out);
        let ts: Vec<f64> = out.as_slice().iter().map(|r| r.0).collect();
        assert!(
            ts.len() == 2 && ts[0] == 1.0 && (ts[1] - 3.0).abs() < 1e-12,
            "{ts:?}"
        );
        // Intervals searched one after another into one list: the root 1 at their common
        // end is listed once, and an empty interval at that end adds nothing.
        out = Found::default();
        roots_in(&[-1.0, 1.0], 0.0, 1.0, 1e-13, &mut out);
        roots_in(&[-1.0, 1.0], 1.0, 1.0, 1e-13, &mut out);
        roots_in(&[-1.0, 1.0], 1.0, 2.0, 1e-13, &mut out);
        assert_eq!(out.as_slice(), &[(1.0, 1.0, 1.0)]);
    }

    #[test]
    fn found_keeps_at_most_four_roots() {
        let mut out = Found::default();
        for k in 0..6 {
            out.push((f64::from(k), 0.0, 0.0));
        }
        let ts: Vec<f64> = out.as_slice().iter().map(|r| r.0).collect();
        assert_eq!(ts, [0.0, 1.0, 2.0, 3.0]);
    }

    #[test]
    fn newton_steps_only_within_the_limit() {
        // t² − 2 at t = 2: f = 2, f' = 4, the step to 1.5.
        assert_eq!(newton_step(2.0, 2.0, 4.0, 1.0), 1.5);
        assert_eq!(newton_step(2.0, 2.0, 4.0, 0.5), 1.5);
        // A step longer than the limit, a flat spot and a NaN keep t.
        assert_eq!(newton_step(2.0, 2.0, 4.0, 0.25), 2.0);
        assert_eq!(newton_step(2.0, 2.0, 0.0, 1.0), 2.0);
        assert_eq!(newton_step(2.0, f64::NAN, 4.0, 1.0), 2.0);
        // A step back toward larger t.
        assert_eq!(newton_step(1.0, -1.0, 2.0, 1.0), 1.5);
    }
}
