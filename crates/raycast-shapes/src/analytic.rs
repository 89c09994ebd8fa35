//! [`Analytic`]: every shape of this crate behind one enum, dispatched by `match` (no
//! virtual calls, no boxing; what a scene stores for its analytic objects).

use crate::{
    Cone, Cuboid, Cylinder, Disk, Ellipsoid, Hyperboloid, Implicit, Paraboloid, Parametric, Plane,
    Quad, Quadric, Sphere, Torus,
};
use raycast_core::Accuracy;

/// Any analytic shape.
#[derive(Clone, Debug)]
pub enum Analytic {
    /// See [`Plane`].
    Plane(Plane),
    /// See [`Sphere`].
    Sphere(Sphere),
    /// See [`Ellipsoid`].
    Ellipsoid(Ellipsoid),
    /// See [`Cylinder`].
    Cylinder(Cylinder),
    /// See [`Cone`].
    Cone(Cone),
    /// See [`Paraboloid`].
    Paraboloid(Paraboloid),
    /// See [`Hyperboloid`].
    Hyperboloid(Hyperboloid),
    /// See [`Disk`].
    Disk(Disk),
    /// See [`Quad`].
    Quad(Quad),
    /// See [`Quadric`].
    Quadric(Quadric),
    /// See [`Cuboid`].
    Cuboid(Cuboid),
    /// See [`Torus`].
    Torus(Torus),
    /// See [`Implicit`].
    Implicit(Implicit),
    /// See [`Parametric`].
    Parametric(Parametric),
}

macro_rules! dispatch {
    ($self:expr, $s:ident => $e:expr) => {
        match $self {
            Analytic::Plane($s) => $e,
            Analytic::Sphere($s) => $e,
            Analytic::Ellipsoid($s) => $e,
            Analytic::Cylinder($s) => $e,
            Analytic::Cone($s) => $e,
            Analytic::Paraboloid($s) => $e,
            Analytic::Hyperboloid($s) => $e,
            Analytic::Disk($s) => $e,
            Analytic::Quad($s) => $e,
            Analytic::Quadric($s) => $e,
            Analytic::Cuboid($s) => $e,
            Analytic::Torus($s) => $e,
            Analytic::Implicit($s) => $e,
            Analytic::Parametric($s) => $e,
        }
    };
}

impl Analytic {
    /// The shape solved with `accuracy` (unchanged for shapes without a trade: plane, disk,
    /// cuboid).
    #[must_use]
    pub fn with_accuracy(self, accuracy: Accuracy) -> Self {
        match self {
            Self::Sphere(s) => Self::Sphere(s.with_accuracy(accuracy)),
            Self::Ellipsoid(s) => Self::Ellipsoid(s.with_accuracy(accuracy)),
            Self::Cylinder(s) => Self::Cylinder(s.with_accuracy(accuracy)),
            Self::Cone(s) => Self::Cone(s.with_accuracy(accuracy)),
            Self::Paraboloid(s) => Self::Paraboloid(s.with_accuracy(accuracy)),
            Self::Hyperboloid(s) => Self::Hyperboloid(s.with_accuracy(accuracy)),
            Self::Quadric(s) => Self::Quadric(s.with_accuracy(accuracy)),
            Self::Torus(s) => Self::Torus(s.with_accuracy(accuracy)),
            Self::Implicit(s) => Self::Implicit(s.with_accuracy(accuracy)),
            Self::Parametric(s) => Self::Parametric(s.with_accuracy(accuracy)),
            other @ (Self::Plane(_) | Self::Disk(_) | Self::Quad(_) | Self::Cuboid(_)) => other,
        }
    }

    /// The shape's kind as written in scene files (`"sphere"`, `"torus"`, …).
    #[must_use]
    pub const fn kind(&self) -> &'static str {
        match self {
            Self::Plane(_) => "plane",
            Self::Sphere(_) => "sphere",
            Self::Ellipsoid(_) => "ellipsoid",
            Self::Cylinder(_) => "cylinder",
            Self::Cone(_) => "cone",
            Self::Paraboloid(_) => "paraboloid",
            Self::Hyperboloid(_) => "hyperboloid",
            Self::Disk(_) => "disk",
            Self::Quad(_) => "quad",
            Self::Quadric(_) => "quadric",
            Self::Cuboid(_) => "cuboid",
            Self::Torus(_) => "torus",
            Self::Implicit(_) => "implicit",
            Self::Parametric(_) => "parametric",
        }
    }
}

// The per-ray methods always inlined: an aggregate over analytic shapes (a scene's top
// level, a CSG tree's leaves) calls them for every shape its walk reaches, and left to the
// inliner the dispatch over every kind stays out of line there, a call and a returned
// `Option<Hit>` in memory per shape reached.
raycast_core::intersect_by_dispatch!(Analytic, dispatch, #[inline(always)]);

macro_rules! from_shape {
    ($($ty:ident),*) => {$(
        impl From<$ty> for Analytic {
            #[inline]
            fn from(s: $ty) -> Self {
                Self::$ty(s)
            }
        }
    )*};
}
/// Calls macro `$m` with the name of every [`Analytic`] kind, in variant order: one list for
/// the conversions into `Analytic` here and into other crates' object enums (raycast-scene's
/// `Object`), so a new kind cannot be missed by one of them.
#[doc(hidden)]
#[macro_export]
macro_rules! with_analytic_kinds {
    ($m:ident) => {
        $m!(
            Plane,
            Sphere,
            Ellipsoid,
            Cylinder,
            Cone,
            Paraboloid,
            Hyperboloid,
            Disk,
            Quad,
            Quadric,
            Cuboid,
            Torus,
            Implicit,
            Parametric
        );
    };
}
with_analytic_kinds!(from_shape);

const _: () = {
    const fn send_sync<T: Send + Sync>() {}
    send_sync::<Analytic>();
};
