//! Particle sets for the fluid isosurfaces: plain parameters ([`ParticleSet`]) and a
//! strategy ([`arb_particle_set`]); the fluid crate turns them into its own surface and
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
