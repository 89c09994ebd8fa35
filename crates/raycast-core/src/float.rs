//! Floating-point error helpers, after pbrt-v4 §6.8 ("Managing Rounding Error").
//!
//! Every f32 operation rounds with relative error at most `ε = 2^-24` (`MACHINE_EPSILON`).
//! A chain of `n` such operations is bounded by `γ(n) = nε / (1 - nε)`. Shapes use these
//! bounds to state how far a computed hit point may lie from the true surface, and
//! [`offset_ray_origin`] uses that bound to start secondary rays outside the error box.

use crate::lanes::{Lanes, V3};
use glam::Vec3A;

/// Half the distance from 1.0 to the next f32: the unit roundoff of f32 arithmetic.
pub const MACHINE_EPSILON: f32 = f32::EPSILON * 0.5;

/// `γ(n) = nε / (1 - nε)`: the relative error bound of `n` successive f32 roundings.
#[inline]
#[must_use]
pub const fn gamma(n: u32) -> f32 {
    let ne = n as f32 * MACHINE_EPSILON;
    ne / (1.0 - ne)
}

/// `γ(n)` for f64 arithmetic.
#[inline]
#[must_use]
pub const fn gamma_f64(n: u32) -> f64 {
    let ne = n as f64 * (f64::EPSILON * 0.5);
    ne / (1.0 - ne)
}

/// The smallest f32 greater than `x` (`+0` for `-0`; `inf` and NaN unchanged).
#[inline]
#[must_use]
pub fn next_up(x: f32) -> f32 {
    x.next_up()
}

/// The largest f32 less than `x` (`-0` for `+0`; `-inf` and NaN unchanged).
#[inline]
#[must_use]
pub fn next_down(x: f32) -> f32 {
    x.next_down()
}

/// `a·b - c·d` with one rounding: the products are exact in f64 (24 + 24 < 53 bits),
/// so only the f64 subtraction and the final conversion round.
#[inline]
#[must_use]
pub fn difference_of_products(a: f32, b: f32, c: f32, d: f32) -> f32 {
    (f64::from(a) * f64::from(b) - f64::from(c) * f64::from(d)) as f32
}

/// Moves a hit point `p` with absolute error bound `p_error` off its surface (normal `n`)
/// to the side that direction `w` leaves towards, far enough that the true surface lies
/// behind the new origin, then rounds each moved coordinate one more ulp away.
///
/// The offset is `d·n` with `d = |n|·p_error`: the distance from `p` to the plane through
/// the corner of the error box that lies furthest along `n` (pbrt-v4 §6.8.6). A ray leaving
/// from the result therefore cannot re-intersect the surface at `p`, whatever the scale.
/// Every coordinate along which `n` has a component moves at least one ulp, so even an
/// exact point (zero error) leaves its surface.
#[inline]
#[must_use]
pub fn offset_ray_origin(p: Vec3A, p_error: Vec3A, n: Vec3A, w: Vec3A) -> Vec3A {
    offset_ray_origins::<1>(p.into(), p_error.into(), n.into(), w.into()).into()
}

/// [`offset_ray_origin`] of each lane.
#[inline(always)]
#[must_use]
pub fn offset_ray_origins<const N: usize>(p: V3<N>, p_error: V3<N>, n: V3<N>, w: V3<N>) -> V3<N> {
    let d = n.abs().dot(p_error);
    let side = V3::select(w.dot(n).lt(0.0), -n, n);
    // Round away along the chosen side, even for an exact point (zero error): intervals are
    // closed, so a ray left on the surface would find it again at t = 0.
    #[inline(always)]
    fn away<const N: usize>(po: Lanes<N>, s: Lanes<N>) -> Lanes<N> {
        let down = Lanes::select(s.lt(0.0), po.next_down(), po);
        Lanes::select(s.gt(0.0), po.next_up(), down)
    }
    V3::new(
        away(p.x + d * side.x, side.x),
        away(p.y + d * side.y, side.y),
        away(p.z + d * side.z, side.z),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_grows_and_bounds_n_roundings() {
        assert!(gamma(1) > MACHINE_EPSILON && gamma(1) < 1.01 * MACHINE_EPSILON);
        assert!(gamma(3) > 3.0 * MACHINE_EPSILON);
        assert!(gamma(5) > gamma(3));
        // Three roundings of 1/3 + 1/3 + 1/3 stay within γ(3) of 1.
        let third = 1.0f32 / 3.0;
        assert!(((third + third + third) - 1.0).abs() <= gamma(3));
    }

    #[test]
    fn next_up_down_step_one_ulp() {
        assert_eq!(next_up(1.0), 1.0 + f32::EPSILON);
        assert_eq!(next_down(1.0), 1.0 - f32::EPSILON / 2.0);
        assert_eq!(next_up(-0.0), f32::from_bits(1));
        assert_eq!(next_down(0.0), -f32::from_bits(1));
        assert_eq!(next_up(f32::INFINITY), f32::INFINITY);
        assert!(next_up(f32::NAN).is_nan());
    }

    #[test]
    fn difference_of_products_is_exact_where_naive_cancels() {
        // (1 + 2^-12)² - (1 + 2^-11) = 2^-24: the naive f32 form rounds the square to 1 + 2^-11.
        let a = 1.0 + 2f32.powi(-12);
        let c = 1.0 + 2f32.powi(-11);
        assert_eq!(a * a - c, 0.0);
        assert_eq!(difference_of_products(a, a, c, 1.0), 2f32.powi(-24));
    }

    #[test]
    fn offset_moves_to_the_side_of_w_by_at_least_the_error() {
        let p = Vec3A::new(1.0e5, -3.0, 7.0);
        let err = Vec3A::splat(1e-2);
        let n = Vec3A::Y;
        let up = offset_ray_origin(p, err, n, Vec3A::new(0.3, 1.0, 0.0));
        let down = offset_ray_origin(p, err, n, Vec3A::new(0.3, -1.0, 0.0));
        let moved = |a: f32, b: f32| (f64::from(a) - f64::from(b)).abs();
        assert!(moved(up.y, p.y) >= f64::from(1e-2f32) && up.y > p.y && up.x == p.x && up.z == p.z);
        assert!(moved(down.y, p.y) >= f64::from(1e-2f32) && down.y < p.y);
        // An exact point (zero error) still moves one ulp off the surface, and only along n.
        let exact = offset_ray_origin(p, Vec3A::ZERO, n, n);
        assert_eq!(exact, Vec3A::new(p.x, next_up(p.y), p.z));
        let below = offset_ray_origin(p, Vec3A::ZERO, n, -n);
        assert_eq!(below.y, next_down(p.y));
    }
}
