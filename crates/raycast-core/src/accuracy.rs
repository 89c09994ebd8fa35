//! The shared speed/accuracy presets.

/// How much a query may trade accuracy for speed. One knob shared by every crate; each
/// maps it to concrete methods and documents the guarantee of each preset:
///
/// | preset | quadrics (`raycast-shapes`) | triangles (`raycast-mesh`) | guarantee |
/// |---|---|---|---|
/// | `Fast` | textbook `(-B ± √Δ) / 2A` | Möller–Trumbore | none beyond "usually right" |
/// | `Robust` (default) | stable `q = -½(B + sign(B)√Δ)` with the Ray Tracing Gems ch. 7 discriminant | Woop et al. 2013 watertight | documented error bounds; no leaks, no self-hits |
/// | `Exact` | as `Robust`, with f64 re-evaluation / extra refinement where a shape has one | watertight with f64 fallback | error within a few ulps of the f64 answer |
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
