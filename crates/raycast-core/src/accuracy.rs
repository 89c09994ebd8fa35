//! The shared speed/accuracy presets.

/// How much a query may trade accuracy for speed. One knob shared by every crate; each
/// maps it to concrete methods, and this table is the one place the whole mapping is
/// written down (`cargo xtask tradeoff` measures every row: BENCHMARKS.md, "Speed against
/// accuracy"):
///
/// | area (crate, how it is set) | `Fast` | `Robust` (default) | `Exact` |
/// |---|---|---|---|
/// | quadric solve (`raycast-shapes`: sphere, ellipsoid, cylinder, cone, paraboloid, hyperboloid, quadric; `with_accuracy`) | textbook f32 `(-B ± √Δ) / 2A` | stable `q = -½(B + sign(B)√Δ)` on f64 coefficients with the Ray Tracing Gems ch. 7 discriminant | as `Robust`, plus one f64 Newton step on `f` |
/// | torus quartic (`raycast-shapes::Torus`) | root tolerance 1e-4 of the tube radius | 1e-12 of the size | as `Robust`, plus one f64 Newton step |
/// | implicit root finding (`ImplicitConfig::from_accuracy`) | 32 steps, tolerance 1e-4 | 128 steps, 1e-10 | 512 steps, 1e-12 |
/// | parametric Newton (`ParametricConfig::from_accuracy`) | tolerance 1e-5, 8 iterations | 1e-10, 24 | 1e-14, 64 |
/// | triangle test (`raycast-mesh::MeshOptions`) | Möller–Trumbore | Woop et al. 2013 watertight | watertight (as `Robust`) |
/// | BVH build and layout (`BuildConfig::from_accuracy`) | `binned_fast`, wide | `binned`, wide | `binned`, wide |
/// | bounding volumes (`raycast-mesh::bvolume`) | textbook f32 sphere and slab tests | conservative: f64, widened by the error bound | as `Robust` |
/// | ray-origin offsets ([`crate::offset_ray_origin`]) | the error-bound offset | the same | the same |
/// | CSG crossing merges (`raycast-csg`) | coincidence tolerance `γ(8)` | the same | the same |
/// | isosurface root (`raycast-fluid::Method::from_accuracy`) | Neubauer, 3 steps | Marmitt (never misses a sign change) | Marmitt |
/// | path tracing (`raycast-render::PathSettings::from_accuracy`) | MIS, roulette after 1 bounce | MIS, roulette after 5 | MIS, no roulette |
/// | **guarantee** | none beyond "usually right" | documented error bounds; no leaks, no self-hits, no missed roots | error within a few ulps of the f64 answer where the shape has an f64 refinement |
///
/// Rows marked "the same" have one method for every preset: the report measures the
/// alternatives (fixed-epsilon offsets, other CSG tolerances, the one-strategy path
/// estimators) and shows why none is worth a preset. A BVH never changes the hit a ray
/// finds, so its row trades build time against trace time only. A scene sets the preset
/// with `[render] accuracy` and per object with `accuracy`; `raycast render --accuracy`
/// overrides the scene's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Accuracy {
    /// The fastest method; may lose hits or precision at the extremes.
    Fast,
    /// Numerically stable methods with stated error bounds (the default).
    #[default]
    Robust,
    /// The most accurate method available, whatever it costs.
    Exact,
}

impl Accuracy {
    /// Every preset, fastest first (for tradeoff tables).
    pub const ALL: [Self; 3] = [Self::Fast, Self::Robust, Self::Exact];

    /// The lower-case name used in scene files and on the command line.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Fast => "fast",
            Self::Robust => "robust",
            Self::Exact => "exact",
        }
    }

    /// The preset with that name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }
}
