//! Particle sets for the fluid isosurfaces: plain parameters ([`ParticleSet`]) and a
//! strategy ([`arb_particle_set`]), and a seeded tank frame at simulation scale
//! ([`tank_frame`], for the benches and the tiling tests); the fluid crate turns them into its own surface and
//! supplies the f64 implicit function (the iso value minus the trilinear field, negative
//! inside) from its grid, so this crate needs no fluid code.

use glam::Vec3;
use proptest::prelude::*;

/// A particle set: positions, the particle radius and the grid and kernel sizes in units
/// of the radius.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticleSet {
    /// Particle positions.
    pub positions: Vec<Vec3>,
    /// Particle radius `r`.
    pub radius: f32,
    /// Grid spacing in units of `r`.
    pub cell_size: f32,
    /// Kernel support in units of `r`.
    pub kernel_radius: f32,
}

impl ParticleSet {
    /// The centroid of the positions (the origin for an empty set).
    #[must_use]
    pub fn centroid(&self) -> Vec3 {
        if self.positions.is_empty() {
            return Vec3::ZERO;
        }
        self.positions.iter().copied().sum::<Vec3>() / self.positions.len() as f32
    }
}

/// 1 to 24 particles of radius `10^uniform(-2, 1)` in a blob about a centre within
/// `10^3` radii of the origin: each particle within 3r of the previous one (a random walk,
/// so the set is one connected drop or a chain), on grids of 0.4r to 1.5r with the kernel
/// support 3r to 4r.
pub fn arb_particle_set() -> impl Strategy<Value = ParticleSet> + Clone {
    let step = (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0);
    (
        -2.0f32..1.0,
        (-1000.0f32..1000.0, -1000.0f32..1000.0, -1000.0f32..1000.0),
        prop::collection::vec(step, 0..24),
        0.4f32..1.5,
        3.0f32..4.0,
    )
        .prop_map(|(e, (cx, cy, cz), steps, cell_size, kernel_radius)| {
            let radius = 10f32.powf(e);
            let mut p = Vec3::new(cx, cy, cz) * radius;
            let mut positions = vec![p];
            for (x, y, z) in steps {
                p += Vec3::new(x, y, z) * (1.7 * radius);
                positions.push(p);
            }
            ParticleSet {
                positions,
                radius,
                cell_size,
                kernel_radius,
            }
        })
}

/// A seeded simulation-like frame of about `n` particles of radius `r` (exactly `n` unless
/// the tank alone holds more): a tank filled from a 2r lattice, each particle jittered by
/// up to 0.2r per axis, up to a wavy free surface `H + A·sin(4πx/L)·cos(3πz/L)` (`A` a
/// tenth of the depth `H`, `L` the tank's width, the depth half of it), and a spray of
/// droplets of 1 to 8 particles each (5 % of the particles) flying up to half the depth
/// above the surface. The same `(n, r, seed)` gives the same positions on every machine.
#[must_use]
pub fn tank_frame(n: usize, r: f32, seed: u64) -> Vec<Vec3> {
    let mut rng = crate::Rng::new(seed);
    let a = 2.0 * f64::from(r);
    let bulk = 0.95 * n as f64;
    // Width nx lattice steps and depth nx/2 fill 0.95 n points: nx³/2 = 0.95 n.
    let nx = (2.0 * bulk).cbrt().round().max(2.0) as usize;
    let width = nx as f64 * a;
    let depth = bulk / (nx * nx) as f64 * a;
    let amp = 0.1 * depth;
    let surface = |x: f64, z: f64| {
        use std::f64::consts::PI;
        depth + amp * (4.0 * PI * x / width).sin() * (3.0 * PI * z / width).cos()
    };
    let ny = ((depth + amp) / a).ceil() as usize + 1;
    let mut out = Vec::with_capacity(n);
    let jitter = 0.1 * a;
    for j in 0..ny {
        for k in 0..nx {
            for i in 0..nx {
                let (x, y, z) = (
                    (i as f64 + 0.5) * a,
                    (j as f64 + 0.5) * a,
                    (k as f64 + 0.5) * a,
                );
                let (dx, dy, dz) = (rng.sym(), rng.sym(), rng.sym());
                if y < surface(x, z) {
                    out.push(Vec3::new(
                        (x + jitter * dx) as f32,
                        (y + jitter * dy) as f32,
                        (z + jitter * dz) as f32,
                    ));
                }
            }
        }
    }
    while out.len() < n {
        let (x, z) = (rng.unit() * width, rng.unit() * width);
        let y = surface(x, z) + (0.1 + 0.4 * rng.unit()) * depth;
        let size = 1 + (rng.next_u32() % 8) as usize;
        for _ in 0..size.min(n - out.len()) {
            out.push(Vec3::new(
                (x + a * rng.sym()) as f32,
                (y + a * rng.sym()) as f32,
                (z + a * rng.sym()) as f32,
            ));
        }
    }
    out
}
