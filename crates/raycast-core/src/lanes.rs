//! Lane-wise arithmetic: `N` independent f32 computations run side by side, in
//! structure-of-arrays form, for kernels that a renderer runs over many paths at once (the
//! wavefront of Laine, Karras and Aila 2013). [`Lanes`] is `N` floats, [`Mask`] `N` truth
//! values, [`V3`] `N` three-vectors. Every operation is the f32 operation of the scalar
//! code, lane by lane (IEEE-754 rounds each the same way, and nothing is fused), so a
//! kernel written once over `N` gives, in each lane, the bits of its one-lane case; inside a
//! function compiled for AVX2 the optimiser turns eight-lane code into 256-bit
//! instructions. The warps, frames and offsets of this crate that a path's vertex runs are
//! written this way once, and their scalar forms are the one-lane case.

use core::array::from_fn;
use core::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};
use glam::Vec3A;

/// `N` f32 lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct Lanes<const N: usize>(pub [f32; N]);

/// `N` truth values, one per lane: all ones or all zeros, as vector compares give them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(transparent)]
pub struct Mask<const N: usize>(pub [u32; N]);

/// `N` three-vectors, one per lane, as three rows of lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<const N: usize> {
    /// The x coordinates.
    pub x: Lanes<N>,
    /// The y coordinates.
    pub y: Lanes<N>,
    /// The z coordinates.
    pub z: Lanes<N>,
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for Lanes<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                Self(from_fn(|i| self.0[i] $op o.0[i]))
            }
        }
        impl<const N: usize> $tr<f32> for Lanes<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: f32) -> Self {
                Self(from_fn(|i| self.0[i] $op o))
            }
        }
        impl<const N: usize> $tr<Lanes<N>> for f32 {
            type Output = Lanes<N>;
            #[inline(always)]
            fn $f(self, o: Lanes<N>) -> Lanes<N> {
                Lanes(from_fn(|i| self $op o.0[i]))
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const N: usize> Neg for Lanes<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|x| -x)
    }
}

macro_rules! lane_cmp {
    ($($f:ident $op:tt),*) => {
        $(
            #[doc = concat!("Lane-wise `a ", stringify!($op), " b`.")]
            #[inline(always)]
            #[must_use]
            pub fn $f(self, o: impl Into<Self>) -> Mask<N> {
                let o = o.into();
                Mask(from_fn(|i| if self.0[i] $op o.0[i] { u32::MAX } else { 0 }))
            }
        )*
    };
}

impl<const N: usize> From<f32> for Lanes<N> {
    #[inline(always)]
    fn from(x: f32) -> Self {
        Self([x; N])
    }
}

impl<const N: usize> Lanes<N> {
    /// Every lane `x`.
    #[inline(always)]
    #[must_use]
    pub const fn splat(x: f32) -> Self {
        Self([x; N])
    }

    /// `f` of each lane.
    #[inline(always)]
    #[must_use]
    pub fn map(self, f: impl Fn(f32) -> f32) -> Self {
        Self(from_fn(|i| f(self.0[i])))
    }

    /// `f` of each pair of lanes.
    #[inline(always)]
    #[must_use]
    pub fn zip(self, o: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        Self(from_fn(|i| f(self.0[i], o.0[i])))
    }

    /// Lane-wise square root.
    #[inline(always)]
    #[must_use]
    pub fn sqrt(self) -> Self {
        self.map(f32::sqrt)
    }

    /// Lane-wise absolute value.
    #[inline(always)]
    #[must_use]
    pub fn abs(self) -> Self {
        self.map(f32::abs)
    }

    /// Lane-wise [`f32::max`] (a NaN lane takes the other value).
    #[inline(always)]
    #[must_use]
    pub fn max(self, o: impl Into<Self>) -> Self {
        self.zip(o.into(), f32::max)
    }

    /// `⌊x⌋` of each lane holding `0 ≤ x < 2³¹`, by truncation to an integer (one SSE2
    /// instruction for eight lanes or one; `f32::floor` needs SSE4.1 or a call); a lane out
    /// of that range gives a value of no use.
    #[inline(always)]
    #[must_use]
    pub fn trunc_nonnegative(self) -> Self {
        self.map(|x| x as i32 as f32)
    }

    /// Lane-wise [`f32::clamp`] to `[lo, hi]` (a NaN lane stays NaN).
    #[inline(always)]
    #[must_use]
    pub fn clamp(self, lo: f32, hi: f32) -> Self {
        self.map(|x| x.clamp(lo, hi))
    }

    /// Lane-wise [`f32::copysign`]: the magnitude of `self`, the sign of `sign`.
    #[inline(always)]
    #[must_use]
    pub fn copysign(self, sign: Self) -> Self {
        self.zip(sign, f32::copysign)
    }

    /// Lane-wise [`f32::signum`].
    #[inline(always)]
    #[must_use]
    pub fn signum(self) -> Self {
        self.map(f32::signum)
    }

    /// Lane-wise [`crate::next_up`].
    #[inline(always)]
    #[must_use]
    pub fn next_up(self) -> Self {
        // `f32::next_up`, branch-free: one step of the bits away from zero for a positive
        // value, toward zero for a negative one; NaN and +∞ stay.
        self.map(|x| {
            // −0 becomes +0, whose successor is the least subnormal like +0's.
            let bits = (x + 0.0).to_bits();
            // +1 for a positive value, −1 (wrapping) for a negative one.
            let next = bits.wrapping_add(1u32.wrapping_sub((bits >> 31) << 1));
            // All ones where the value stays: NaN and +∞.
            let keep = 0u32.wrapping_sub(u32::from(x.is_nan() | (x == f32::INFINITY)));
            f32::from_bits((x.to_bits() & keep) | (next & !keep))
        })
    }

    /// Lane-wise [`crate::next_down`].
    #[inline(always)]
    #[must_use]
    pub fn next_down(self) -> Self {
        -(-self).next_up()
    }

    lane_cmp!(lt <, le <=, gt >, ge >=, eq ==, ne !=);

    /// Where `m` holds, `a`'s lane, else `b`'s.
    #[inline(always)]
    #[must_use]
    pub fn select(m: Mask<N>, a: Self, b: Self) -> Self {
        Self(from_fn(|i| if m.0[i] != 0 { a.0[i] } else { b.0[i] }))
    }
}

impl<const N: usize> Mask<N> {
    /// Every lane `b`.
    #[inline(always)]
    #[must_use]
    pub const fn splat(b: bool) -> Self {
        Self([if b { u32::MAX } else { 0 }; N])
    }

    /// Lane `i`.
    #[inline(always)]
    #[must_use]
    pub const fn get(&self, i: usize) -> bool {
        self.0[i] != 0
    }

    /// Sets lane `i` to `b`.
    #[inline(always)]
    pub const fn set(&mut self, i: usize, b: bool) {
        self.0[i] = if b { u32::MAX } else { 0 };
    }
}

impl<const N: usize> BitAnd for Mask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        Self(from_fn(|i| self.0[i] & o.0[i]))
    }
}

impl<const N: usize> BitOr for Mask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        Self(from_fn(|i| self.0[i] | o.0[i]))
    }
}

impl<const N: usize> BitXor for Mask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitxor(self, o: Self) -> Self {
        Self(from_fn(|i| self.0[i] ^ o.0[i]))
    }
}

impl<const N: usize> Not for Mask<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Self(from_fn(|i| !self.0[i]))
    }
}

impl<const N: usize> V3<N> {
    /// The vector of three lane rows.
    #[inline(always)]
    #[must_use]
    pub const fn new(x: Lanes<N>, y: Lanes<N>, z: Lanes<N>) -> Self {
        Self { x, y, z }
    }

    /// Every lane `v`.
    #[inline(always)]
    #[must_use]
    pub fn splat(v: Vec3A) -> Self {
        Self::new(Lanes::splat(v.x), Lanes::splat(v.y), Lanes::splat(v.z))
    }

    /// Lane `i`.
    #[inline(always)]
    #[must_use]
    pub fn get(&self, i: usize) -> Vec3A {
        Vec3A::new(self.x.0[i], self.y.0[i], self.z.0[i])
    }

    /// Sets lane `i` to `v`.
    #[inline(always)]
    pub fn set(&mut self, i: usize, v: Vec3A) {
        (self.x.0[i], self.y.0[i], self.z.0[i]) = (v.x, v.y, v.z);
    }

    /// The dot product `(x·x' + y·y') + z·z'`, summed in glam's order.
    #[inline(always)]
    #[must_use]
    pub fn dot(self, o: Self) -> Lanes<N> {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Lane-wise absolute values.
    #[inline(always)]
    #[must_use]
    pub fn abs(self) -> Self {
        Self::new(self.x.abs(), self.y.abs(), self.z.abs())
    }

    /// Every coordinate times `s`'s lane.
    #[inline(always)]
    #[must_use]
    pub fn scale(self, s: Lanes<N>) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }

    /// Where `m` holds, `a`'s lane, else `b`'s.
    #[inline(always)]
    #[must_use]
    pub fn select(m: Mask<N>, a: Self, b: Self) -> Self {
        Self::new(
            Lanes::select(m, a.x, b.x),
            Lanes::select(m, a.y, b.y),
            Lanes::select(m, a.z, b.z),
        )
    }
}

impl<const N: usize> Add for V3<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<const N: usize> Neg for V3<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}

impl From<Vec3A> for V3<1> {
    #[inline(always)]
    fn from(v: Vec3A) -> Self {
        Self::splat(v)
    }
}

impl From<V3<1>> for Vec3A {
    #[inline(always)]
    fn from(v: V3<1>) -> Self {
        v.get(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        Frame, Frames, cosine_hemisphere, cosine_hemispheres, offset_ray_origin,
        offset_ray_origins, power_heuristic, power_heuristics, splitmix64,
    };
    use glam::Vec2;

    /// Floats of every kind: uniform in [0, 1), signed values over many octaves, and the
    /// specials (zeros of both signs, the square's centre and edges, subnormals,
    /// infinities, NaN).
    fn value(i: u64) -> f32 {
        const SPECIAL: [f32; 10] = [
            0.0,
            -0.0,
            0.5,
            1.0,
            f32::MIN_POSITIVE / 4.0,
            -1e-30,
            1e30,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ];
        let r = splitmix64(i);
        let unit = (r >> 40) as f32 / 16_777_216.0;
        match r % 8 {
            0 => SPECIAL[(r >> 8) as usize % SPECIAL.len()],
            1 | 2 => (unit - 0.5) * 2f32.powi((r >> 16) as i32 % 60 - 30),
            _ => unit,
        }
    }

    fn v3(i: u64) -> Vec3A {
        Vec3A::new(value(3 * i), value(3 * i + 1), value(3 * i + 2))
    }

    fn lanes(i: u64) -> Lanes<8> {
        Lanes(from_fn(|j| value(8 * i + j as u64)))
    }

    fn rows(i: u64) -> V3<8> {
        V3::new(lanes(3 * i), lanes(3 * i + 1), lanes(3 * i + 2))
    }

    fn same(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    fn same3(a: Vec3A, b: Vec3A) -> bool {
        (0..3).all(|i| same(a[i], b[i]))
    }

    /// Each lane of an eight-lane kernel gives the bits of the one-lane call on that
    /// lane's inputs (which is the scalar function).
    #[test]
    fn eight_lanes_give_the_bits_of_one() {
        for i in 0..4000 {
            let (ux, uy) = (lanes(2 * i), lanes(2 * i + 1));
            let hemi = cosine_hemispheres(ux, uy);
            let ph = power_heuristics(ux, uy);
            let (n, p, e, w) = (
                rows(4 * i),
                rows(4 * i + 1),
                rows(4 * i + 2),
                rows(4 * i + 3),
            );
            let frames = Frames::from_z(n);
            let (world, local) = (frames.to_world(p), frames.to_local(p));
            let off = offset_ray_origins(p, e, n, w);
            for j in 0..8 {
                let u = Vec2::new(ux.0[j], uy.0[j]);
                assert!(same3(hemi.get(j), cosine_hemisphere(u)), "{u}");
                assert!(same(ph.0[j], power_heuristic(u.x, u.y)), "{u}");
                let f = Frame::from_z(n.get(j));
                assert!(same3(frames.x.get(j), f.x) && same3(frames.y.get(j), f.y));
                assert!(same3(world.get(j), f.to_world(p.get(j))), "{i} {j}");
                assert!(same3(local.get(j), f.to_local(p.get(j))), "{i} {j}");
                let o = offset_ray_origin(p.get(j), e.get(j), n.get(j), w.get(j));
                assert!(same3(off.get(j), o), "{i} {j}");
            }
        }
    }

    /// The branch-free ulp steps give `f32::next_up`/`next_down`'s bits for every kind of
    /// value: both zeros, subnormals, the largest finite values, infinities, NaN.
    #[test]
    fn ulp_steps_match_the_standard_library() {
        let specials = [
            0.0,
            -0.0,
            f32::from_bits(1),
            -f32::from_bits(1),
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            1.0,
            -1.0,
        ];
        let randoms = (0..100_000u64).map(|i| f32::from_bits(splitmix64(i) as u32));
        for x in specials.into_iter().chain(randoms) {
            let (up, down) = (
                Lanes::<1>([x]).next_up().0[0],
                Lanes::<1>([x]).next_down().0[0],
            );
            assert!(same(up, x.next_up()), "{x:e} {:x}", x.to_bits());
            assert!(same(down, x.next_down()), "{x:e} {:x}", x.to_bits());
        }
    }

    /// The branch-free forms give the bits of the branching ones they replace: the
    /// concentric map choosing its octant by a branch (pbrt-v4 §A.5.1), the power
    /// heuristic's three cases, and the origin offset rounding coordinate by coordinate.
    #[test]
    fn branch_free_kernels_match_their_branching_forms() {
        use std::f32::consts::FRAC_PI_4;
        let octant = |x: f32| {
            let (s, c) = crate::sampling::tests_sin_cos_octant(x);
            (s, c)
        };
        for i in 0..200_000u64 {
            let u = Vec2::new(value(2 * i), value(2 * i + 1));
            let o = 2.0 * u - Vec2::ONE;
            let (r, d) = if o == Vec2::ZERO {
                (0.0, Vec2::X)
            } else if o.x.abs() > o.y.abs() {
                let (s, c) = octant(FRAC_PI_4 * (o.y / o.x));
                (o.x, Vec2::new(c, s))
            } else {
                let (s, c) = octant(FRAC_PI_4 * (o.x / o.y));
                (o.y, Vec2::new(s, c))
            };
            let z = (1.0 - r * r).max(0.0).sqrt();
            let want = Vec3A::new(r * d.x, r * d.y, z);
            assert!(same3(cosine_hemisphere(u), want), "{u}");

            let (f2, g2) = (u.x * u.x, u.y * u.y);
            let ph = if f2.is_infinite() {
                1.0
            } else if f2 + g2 > 0.0 {
                f2 / (f2 + g2)
            } else {
                0.0
            };
            assert!(same(power_heuristic(u.x, u.y), ph), "{u}");

            let (p, e, n, w) = (v3(4 * i), v3(4 * i + 1), v3(4 * i + 2), v3(4 * i + 3));
            let dist = n.abs().dot(e);
            let side = if w.dot(n) < 0.0 { -n } else { n };
            let mut po = p + dist * side;
            for k in 0..3 {
                if side[k] > 0.0 {
                    po[k] = po[k].next_up();
                } else if side[k] < 0.0 {
                    po[k] = po[k].next_down();
                }
            }
            assert!(same3(offset_ray_origin(p, e, n, w), po), "{p} {e} {n} {w}");
        }
    }
}
