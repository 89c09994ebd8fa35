//! Lights with extent: area lights and the environment (the crate docs, "Area lights and
//! the environment", give the conventions).

use crate::ObjectId;
use glam::{Mat3A, Vec2, Vec3, Vec3A};
use raycast_core::{SampleShape, UNIFORM_SPHERE_PDF, uniform_sphere};
use std::f32::consts::{PI, TAU};
use std::sync::Arc;

/// An emissive shape: the object it is, what it emits and how to sample it.
#[derive(Clone)]
pub struct AreaLight {
    /// The object whose hits are this light.
    pub object: ObjectId,
    /// The primitive ids of the object that belong to it (`0..=u32::MAX`: all; hits
    /// without a primitive id belong to a light whose range holds `NO_PRIM`).
    pub prims: std::ops::RangeInclusive<u32>,
    /// Sampling of its surface in world space.
    pub shape: Arc<dyn SampleShape + Send + Sync>,
    /// Emitted radiance from the front side.
    pub radiance: Vec3,
    /// True: the back side emits `radiance` too.
    pub two_sided: bool,
}

impl AreaLight {
    /// Whether light leaves a point of normal `n` along `w`: toward the front side, or
    /// either side when two-sided (never along the surface).
    #[inline]
    #[must_use]
    pub fn emits_along(&self, n: Vec3A, w: Vec3A) -> bool {
        emits_along(self.two_sided, n, w)
    }
}

/// Whether an emitter (two-sided or not) of normal `n` sends light along `w`: the one
/// sidedness rule of area lights and of the emission rays see.
#[inline]
#[must_use]
pub(crate) fn emits_along(two_sided: bool, n: Vec3A, w: Vec3A) -> bool {
    let c = n.dot(w);
    c > 0.0 || (two_sided && c < 0.0)
}

impl std::fmt::Debug for AreaLight {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AreaLight")
            .field("object", &self.object)
            .field("prims", &self.prims)
            .field("area", &self.shape.area())
            .field("radiance", &self.radiance)
            .field("two_sided", &self.two_sided)
            .finish()
    }
}

/// Why an image (texture or environment map) cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    /// Zero size or a texel count that does not match the size.
    #[error("image of {width}×{height} has {texels} texels")]
    Size {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
        /// Texels given.
        texels: usize,
    },
    /// A texel is negative, NaN or infinite.
    #[error("texel {0} is negative or not finite")]
    Texel(usize),
    /// An equal-area environment map that is not square.
    #[error("an equal-area map must be square, not {width}×{height}")]
    NotSquare {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
    /// The EXR file could not be read.
    #[cfg(feature = "exr")]
    #[error("{path}: {source}")]
    Exr {
        /// The file.
        path: String,
        /// The reader's error.
        source: exr::error::Error,
    },
}

/// A linear RGB image, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    width: u32,
    height: u32,
    texels: Vec<Vec3>,
    /// [`Texture::lookup`] returns the texel `uv` falls in, unfiltered.
    nearest: bool,
}

impl Texture {
    /// An image of `width × height` texels, row by row from the top; every texel finite and
    /// non-negative.
    pub fn new(width: u32, height: u32, texels: Vec<Vec3>) -> Result<Self, TextureError> {
        if width == 0 || height == 0 || texels.len() != width as usize * height as usize {
            return Err(TextureError::Size {
                width,
                height,
                texels: texels.len(),
            });
        }
        if let Some(i) = texels
            .iter()
            .position(|t| !(t.is_finite() && t.min_element() >= 0.0))
        {
            return Err(TextureError::Texel(i));
        }
        Ok(Self {
            width,
            height,
            texels,
            nearest: false,
        })
    }

    /// Width and height in texels.
    #[must_use]
    pub const fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The same image looked up without filtering: [`Texture::lookup`] returns the texel
    /// `uv` falls in (a checkerboard's cells stay sharp at any magnification).
    #[must_use]
    pub fn nearest(mut self) -> Self {
        self.nearest = true;
        self
    }

    /// A checkerboard of `cells × cells` squares over `uv ∈ [0, 1)²` (repeating), `color0`
    /// in the square at uv `(0, 0)` and wherever the two cell indices have the same parity,
    /// `color1` in the others: Mitsuba 3's `checkerboard` texture, whose uv is scaled by
    /// `cells / 2`. `None` when `cells` is 0 or a colour is negative or not finite.
    #[must_use]
    pub fn checkerboard(color0: Vec3, color1: Vec3, cells: u32) -> Option<Self> {
        let texels = (0..cells)
            .flat_map(|row| {
                // Rows count down from the top; `v = 0` is the bottom.
                let from_bottom = cells - 1 - row;
                (0..cells).map(move |col| {
                    if (col + from_bottom).is_multiple_of(2) {
                        color0
                    } else {
                        color1
                    }
                })
            })
            .collect();
        Self::new(cells, cells, texels).ok().map(Self::nearest)
    }

    /// Width in texels.
    #[must_use]
    pub const fn width(&self) -> u32 {
        self.width
    }

    /// Height in texels.
    #[must_use]
    pub const fn height(&self) -> u32 {
        self.height
    }

    /// The texel at column `x`, row `y` (clamped).
    #[inline]
    #[must_use]
    pub fn texel(&self, x: u32, y: u32) -> Vec3 {
        let (x, y) = (x.min(self.width - 1), y.min(self.height - 1));
        self.texels[y as usize * self.width as usize + x as usize]
    }

    /// The image at surface coordinates `uv`, filtered bilinearly between the four nearest
    /// texel centres (texel `(x, y)` is centred on `((x + ½)/w, (y + ½)/h)`), with repeat
    /// addressing: `uv` and the texel neighbours wrap around both edges. `v = 0` is the
    /// bottom row (the OBJ convention; loaders of top-left formats flip `v`). A NaN `uv`
    /// reads texel `(0, 0)`.
    #[inline]
    #[must_use]
    pub fn lookup(&self, uv: Vec2) -> Vec3 {
        let (w, h) = (self.width as f32, self.height as f32);
        if self.nearest {
            let x = ((uv.x - uv.x.floor()) * w) as u32;
            let y = ((1.0 - (uv.y - uv.y.floor())) * h) as u32;
            // `texel` clamps: u = 1 − ε rounding up to the width stays on the last column.
            return self.texel(x, y);
        }
        let x = (uv.x - uv.x.floor()) * w - 0.5;
        let y = (1.0 - (uv.y - uv.y.floor())) * h - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        // Within one image of the range, so the casts and the wrap are exact.
        let wrap = |i: f32, n: u32| (i as i64).rem_euclid(i64::from(n)) as u32;
        let (xa, xb) = (wrap(x0, self.width), wrap(x0 + 1.0, self.width));
        let (ya, yb) = (wrap(y0, self.height), wrap(y0 + 1.0, self.height));
        let row = |y: u32| self.texel(xa, y).lerp(self.texel(xb, y), fx);
        let c = row(ya).lerp(row(yb), fy);
        if c.is_finite() { c } else { self.texel(0, 0) }
    }

    /// Reads the RGB channels of the first layer of an EXR file (linear).
    #[cfg(feature = "exr")]
    pub fn load_exr(path: &std::path::Path) -> Result<Self, TextureError> {
        use exr::prelude::*;
        let image = read_first_rgba_layer_from_file(
            path,
            |res, _| (res.width(), vec![Vec3::ZERO; res.width() * res.height()]),
            |(w, px), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                px[pos.y() * *w + pos.x()] = Vec3::new(r, g, b);
            },
        )
        .map_err(|source| TextureError::Exr {
            path: path.display().to_string(),
            source,
        })?;
        let size = image.layer_data.size;
        let (_, texels) = image.layer_data.channel_data.pixels;
        Self::new(size.width() as u32, size.height() as u32, texels)
    }
}

/// A piecewise-constant distribution on `[0, 1)` (pbrt-v4 §A.4.1).
#[derive(Clone, Debug, PartialEq)]
struct Distribution1D {
    func: Vec<f32>,
    cdf: Vec<f32>,
    integral: f32,
}

impl Distribution1D {
    fn new(func: Vec<f32>) -> Self {
        let n = func.len() as f32;
        let mut cdf = Vec::with_capacity(func.len() + 1);
        cdf.push(0.0f32);
        let mut sum = 0.0f64;
        for f in &func {
            sum += f64::from(*f) / f64::from(n);
            cdf.push(sum as f32);
        }
        let integral = sum as f32;
        if integral > 0.0 {
            for c in &mut cdf {
                *c /= integral;
            }
        } else {
            for (i, c) in cdf.iter_mut().enumerate() {
                *c = i as f32 / n;
            }
        }
        Self {
            func,
            cdf,
            integral,
        }
    }

    /// A point in `[0, 1)`, its cell and its density.
    fn sample(&self, u: f32) -> (f32, usize, f32) {
        let n = self.func.len();
        let i = self.cdf.partition_point(|&c| c <= u).clamp(1, n) - 1;
        let width = self.cdf[i + 1] - self.cdf[i];
        let du = if width > 0.0 {
            (u - self.cdf[i]) / width
        } else {
            0.5
        };
        let x = ((i as f32 + du.clamp(0.0, 1.0)) / n as f32).min(1.0 - f32::EPSILON);
        (x, i, self.pdf(i))
    }

    fn pdf(&self, i: usize) -> f32 {
        if self.integral > 0.0 {
            self.func[i] / self.integral
        } else {
            1.0
        }
    }
}

/// How an environment map's texels cover the sphere of directions, in the map's own frame.
/// Both store the image row by row from the top; the map coordinates `uv ∈ [0, 1]²` are
/// the column and the row, each as a fraction from the left and from the top.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EnvLayout {
    /// Equirectangular (latitude–longitude): `u` the angle about `+y` (`u = ½` looks along
    /// `−z`, `u` growing towards `+x`), `v = θ/π` the angle from `+y`.
    #[default]
    LatLong,
    /// pbrt-v4's equal-area octahedral square (Clarberg, "Fast equal-area mapping of the
    /// (hemi)sphere using SIMD", JGT 2008; pbrt-v4 `EqualAreaSquareToSphere`): a square
    /// image whose centre is `+z`, whose corners are `−z` and whose edge midpoints are on
    /// the equator (`u` grows towards `+x`, `v` towards `+y`); every texel covers the same
    /// solid angle, `4π / texels`.
    EqualArea,
}

impl EnvLayout {
    /// The layouts by their scene-file names.
    pub const NAMES: [(&'static str, Self); 2] =
        [("lat_long", Self::LatLong), ("equal_area", Self::EqualArea)];

    /// The layout named `name` (`"lat_long"` or `"equal_area"`).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, l)| *l)
    }

    /// The map coordinates of the unit direction `d` (in the map's frame).
    #[inline]
    #[must_use]
    pub fn uv(self, d: Vec3A) -> Vec2 {
        match self {
            Self::LatLong => {
                let u = 0.5 + d.x.atan2(-d.z) / TAU;
                let v = d.y.clamp(-1.0, 1.0).acos() / PI;
                Vec2::new(u - u.floor(), v)
            }
            Self::EqualArea => equal_area_sphere_to_square(d),
        }
    }

    /// The unit direction at map coordinates `uv`.
    #[inline]
    #[must_use]
    pub fn dir(self, uv: Vec2) -> Vec3A {
        match self {
            Self::LatLong => {
                // φ = 2π(u − ½) and θ = πv: sin and cos of φ are those of 2πu negated.
                let (st, ct) = raycast_core::sin_cos_turn(0.5 * uv.y);
                let (sp, cp) = raycast_core::sin_cos_turn(uv.x);
                Vec3A::new(-(st * sp), ct, st * cp)
            }
            Self::EqualArea => equal_area_square_to_sphere(uv),
        }
    }

    /// The solid angle per unit area of the map at `uv`, `|∂ω/∂(u, v)|`: `2π² sin θ` for
    /// the latitude–longitude map, the constant `4π` for the equal-area square.
    #[inline]
    #[must_use]
    pub fn jacobian(self, uv: Vec2) -> f32 {
        match self {
            Self::LatLong => 2.0 * PI * PI * (uv.y * PI).sin(),
            Self::EqualArea => 4.0 * PI,
        }
    }
}

/// The point of the unit square `p ∈ [0, 1]²` on the unit sphere under the equal-area
/// octahedral map (Clarberg 2008, §3): the square's distance `r` from its centre in the L¹
/// norm fixes `z = ±(1 − r²)` (the centre `+z`, the diamond through the edge midpoints the
/// equator, the corners `−z`), and the position along the diamond of radius `r` is the
/// angle about `z`, uniform in each quadrant. The map preserves area: every region of the
/// square covers `4π` times its area of the sphere.
// Out of line, so that a lat-long map's lookups stay inlined into the path tracer: the
// layout's second arm inlined made `EnvMap::pdf` and `radiance` calls of their own, 1 %
// of the sky-lit bunny's instructions (BENCHMARKS.md, "The scene compiler").
#[inline(never)]
#[must_use]
pub fn equal_area_square_to_sphere(p: Vec2) -> Vec3A {
    // To [-1, 1]² and the first quadrant.
    let (u, v) = (2.0 * p.x - 1.0, 2.0 * p.y - 1.0);
    let (au, av) = (u.abs(), v.abs());
    // Signed L¹ distance from the diamond |u| + |v| = 1: positive inside (the z > 0 half).
    let signed = 1.0 - (au + av);
    let r = 1.0 - signed.abs();
    // The angle about z within the quadrant, from 0 on the u axis to π/2 on the v axis.
    let phi = if r == 0.0 {
        PI / 4.0
    } else {
        ((av - au) / r + 1.0) * (PI / 4.0)
    };
    let z = (1.0 - r * r).copysign(signed);
    // The distance from the z axis, √(1 − z²) = r·√(2 − r²).
    let rho = r * (2.0 - r * r).max(0.0).sqrt();
    let (s, c) = phi.sin_cos();
    Vec3A::new((c * rho).copysign(u), (s * rho).copysign(v), z)
}

/// The inverse of [`equal_area_square_to_sphere`]: the point of `[0, 1]²` of the unit
/// direction `d`.
// Out of line, so that a lat-long map's lookups stay inlined into the path tracer: the
// layout's second arm inlined made `EnvMap::pdf` and `radiance` calls of their own, 1 %
// of the sky-lit bunny's instructions (BENCHMARKS.md, "The scene compiler").
#[inline(never)]
#[must_use]
pub fn equal_area_sphere_to_square(d: Vec3A) -> Vec2 {
    let (ax, ay, az) = (d.x.abs(), d.y.abs(), d.z.abs());
    // r = √(1 − |z|), written as √((x² + y²)/(1 + |z|)) so that it keeps its precision
    // near the poles.
    let r = ((ax * ax + ay * ay) / (1.0 + az)).sqrt();
    // The angle about z within the quadrant, as a fraction of π/2.
    let (hi, lo) = (ax.max(ay), ax.min(ay));
    let mut phi = if hi == 0.0 {
        0.0
    } else {
        (lo / hi).atan() * (2.0 / PI)
    };
    if ax < ay {
        phi = 1.0 - phi;
    }
    // The point of the first quadrant's triangle u + v = r.
    let mut v = phi * r;
    let mut u = r - v;
    if d.z < 0.0 {
        // The lower half folds out over the diamond's edge.
        (u, v) = (1.0 - v, 1.0 - u);
    }
    let (u, v) = (u.copysign(d.x), v.copysign(d.y));
    Vec2::new(
        (0.5 * (u + 1.0)).clamp(0.0, 1.0),
        (0.5 * (v + 1.0)).clamp(0.0, 1.0),
    )
}

/// An environment map in one of the [`EnvLayout`]s with its sampling distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvMap {
    image: Texture,
    scale: f32,
    layout: EnvLayout,
    rows: Distribution1D,
    cols: Vec<Distribution1D>,
    /// World directions to the map's own frame (the inverse of its placement).
    to_map: Mat3A,
}

impl EnvMap {
    /// The equirectangular map `image` times `scale ≥ 0` ([`EnvMap::with_layout`] with
    /// [`EnvLayout::LatLong`], which takes any size).
    #[must_use]
    pub fn new(image: Texture, scale: f32) -> Self {
        Self::build(image, scale, EnvLayout::LatLong)
    }

    /// The map `image` in `layout` times `scale ≥ 0`. Texels are weighted by their
    /// brightest channel times the solid angle each covers (`sin θ` of its row for the
    /// latitude–longitude map, the same for all in the equal-area square), so bright and
    /// large regions are chosen often. The equal-area layout takes only a square image.
    pub fn with_layout(
        image: Texture,
        scale: f32,
        layout: EnvLayout,
    ) -> Result<Self, TextureError> {
        if layout == EnvLayout::EqualArea && image.width != image.height {
            return Err(TextureError::NotSquare {
                width: image.width,
                height: image.height,
            });
        }
        Ok(Self::build(image, scale, layout))
    }

    fn build(image: Texture, scale: f32, layout: EnvLayout) -> Self {
        let (w, h) = (image.width, image.height);
        let cols: Vec<Distribution1D> = (0..h)
            .map(|y| {
                let solid = match layout {
                    EnvLayout::LatLong => (PI * (y as f32 + 0.5) / h as f32).sin(),
                    EnvLayout::EqualArea => 1.0,
                };
                Distribution1D::new(
                    (0..w)
                        .map(|x| {
                            let t = image.texel(x, y);
                            // A small floor keeps every direction possible where the map is
                            // black but not zero (no bias: the pdf is what is sampled).
                            (t.max_element() + 1e-4) * solid
                        })
                        .collect(),
                )
            })
            .collect();
        let rows = Distribution1D::new(cols.iter().map(|c| c.integral).collect());
        Self {
            image,
            scale: scale.max(0.0),
            layout,
            rows,
            cols,
            to_map: Mat3A::IDENTITY,
        }
    }

    /// The layout of its texels.
    #[must_use]
    pub const fn layout(&self) -> EnvLayout {
        self.layout
    }

    /// The map turned by `rotation` (its own frame to the world; a rotation, as
    /// [`EnvMap::is_rotation`] checks): what the map shows along its own `d` arrives from
    /// `rotation · d`.
    #[must_use]
    pub fn rotated(mut self, rotation: Mat3A) -> Self {
        self.to_map = rotation.transpose();
        self
    }

    /// Whether `m` is a rotation (orthonormal columns, determinant 1, to 1e-4).
    #[must_use]
    pub fn is_rotation(m: Mat3A) -> bool {
        let g = m.transpose() * m;
        (g - Mat3A::IDENTITY)
            .to_cols_array()
            .iter()
            .all(|x| x.abs() < 1e-4)
            && (m.determinant() - 1.0).abs() < 1e-4
    }

    fn cell(&self, uv: Vec2) -> (u32, u32) {
        let x = ((uv.x * self.image.width as f32) as u32).min(self.image.width - 1);
        let y = ((uv.y * self.image.height as f32) as u32).min(self.image.height - 1);
        (x, y)
    }

    fn radiance(&self, d: Vec3A) -> Vec3 {
        let (x, y) = self.cell(self.layout.uv(self.to_map * d));
        self.image.texel(x, y) * self.scale
    }

    fn pdf(&self, d: Vec3A) -> f32 {
        let uv = self.layout.uv(self.to_map * d);
        let jacobian = self.layout.jacobian(uv);
        if !(jacobian > 0.0) {
            return 0.0;
        }
        let (x, y) = self.cell(uv);
        let p = self.rows.pdf(y as usize) * self.cols[y as usize].pdf(x as usize);
        p / jacobian
    }

    fn sample(&self, u: Vec2) -> Option<(Vec3A, f32)> {
        let (v, y, _) = self.rows.sample(u.y);
        let (uu, _, _) = self.cols[y].sample(u.x);
        let d = self.to_map.transpose() * self.layout.dir(Vec2::new(uu, v));
        let pdf = self.pdf(d);
        (pdf > 0.0).then_some((d, pdf))
    }
}

/// What rays leaving the scene see.
#[derive(Clone, Debug, PartialEq)]
pub enum Environment {
    /// The same radiance from every direction.
    Constant(Vec3),
    /// An image map ([`EnvLayout`]).
    Map(Box<EnvMap>),
}

impl Default for Environment {
    fn default() -> Self {
        Self::Constant(Vec3::ZERO)
    }
}

/// `constant [r, g, b]`, or `map W×H lat_long, scale s` (the layout by its scene-file
/// name).
impl std::fmt::Display for Environment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Constant(c) => write!(f, "constant [{}, {}, {}]", c.x, c.y, c.z),
            Self::Map(m) => {
                let (w, h) = m.image.size();
                let layout = EnvLayout::NAMES
                    .iter()
                    .find(|(_, l)| *l == m.layout)
                    .map_or("?", |(n, _)| n);
                write!(
                    f,
                    "map {w}×{h} {layout}, scale {}, importance-sampled",
                    m.scale
                )
            }
        }
    }
}

impl Environment {
    /// Radiance arriving from direction `d` (unit, pointing away from the scene).
    #[inline]
    #[must_use]
    pub fn radiance(&self, d: Vec3A) -> Vec3 {
        match self {
            Self::Constant(c) => *c,
            Self::Map(m) => m.radiance(d),
        }
    }

    /// True when it sends no light (it is then not sampled).
    #[must_use]
    pub fn is_black(&self) -> bool {
        match self {
            Self::Constant(c) => *c == Vec3::ZERO,
            Self::Map(m) => m.scale == 0.0 || m.rows.integral == 0.0,
        }
    }

    /// A direction toward the environment and its density per solid angle.
    #[inline]
    #[must_use]
    pub fn sample(&self, u: Vec2) -> Option<(Vec3A, f32)> {
        match self {
            Self::Constant(_) => Some((uniform_sphere(u), UNIFORM_SPHERE_PDF)),
            Self::Map(m) => m.sample(u),
        }
    }

    /// The density of [`Environment::sample`] returning `d`.
    #[inline]
    #[must_use]
    pub fn pdf(&self, d: Vec3A) -> f32 {
        match self {
            Self::Constant(_) => UNIFORM_SPHERE_PDF,
            Self::Map(m) => m.pdf(d),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> EnvMap {
        // A dark map with one bright texel band.
        let (w, h) = (16, 8);
        let texels = (0..w * h)
            .map(|i| {
                if i % w == 3 && i / w == 2 {
                    Vec3::splat(50.0)
                } else {
                    Vec3::splat(0.1)
                }
            })
            .collect();
        EnvMap::new(Texture::new(w, h, texels).unwrap(), 2.0)
    }

    #[test]
    fn map_directions_round_trip_and_pdf_matches() {
        let m = map();
        for i in 0..50 {
            let u = Vec2::new((i as f32 * 0.618_034) % 1.0, (i as f32 + 0.5) / 50.0);
            let (d, pdf) = m.sample(u).unwrap();
            assert!((d.length() - 1.0).abs() < 1e-5);
            assert!((m.pdf(d) - pdf).abs() <= 1e-4 * pdf, "{} {pdf}", m.pdf(d));
            let uv = EnvLayout::LatLong.uv(d);
            assert!((EnvLayout::LatLong.dir(uv) - d).length() < 1e-4);
        }
    }

    #[test]
    fn map_pdf_integrates_to_one_and_favours_the_bright_texel() {
        // ∫ pdf dω by a midpoint rule in (θ, φ).
        let m = map();
        let (nt, np) = (400, 800);
        let mut sum = 0.0f64;
        for i in 0..nt {
            for j in 0..np {
                let uv = Vec2::new((j as f32 + 0.5) / np as f32, (i as f32 + 0.5) / nt as f32);
                let d = EnvLayout::LatLong.dir(uv);
                let dw = (uv.y * PI).sin() * (PI / nt as f32) * (TAU / np as f32);
                sum += f64::from(m.pdf(d) * dw);
            }
        }
        assert!((sum - 1.0).abs() < 2e-3, "{sum}");
        let bright = EnvLayout::LatLong.dir(Vec2::new(3.5 / 16.0, 2.5 / 8.0));
        assert!(m.pdf(bright) > 10.0 * m.pdf(-bright));
        assert_eq!(m.radiance(bright), Vec3::splat(100.0));
    }

    /// Clarberg's equal-area map in f64, written from the paper's polar form: `r` the L¹
    /// radius of the folded square, `z = 1 − r²`, `φ = π/4 · (v − u)/r + π/4` in the first
    /// quadrant, mirrored into the others and folded over the diamond for `z < 0`.
    fn equal_area_f64(p: glam::DVec2) -> glam::DVec3 {
        use std::f64::consts::FRAC_PI_4;
        let (u, v) = (2.0 * p.x - 1.0, 2.0 * p.y - 1.0);
        let (mut a, mut b) = (u.abs(), v.abs());
        let lower = a + b > 1.0;
        if lower {
            (a, b) = (1.0 - b, 1.0 - a);
        }
        let r = a + b;
        let phi = if r > 0.0 {
            FRAC_PI_4 * ((b - a) / r + 1.0)
        } else {
            FRAC_PI_4
        };
        let z = 1.0 - r * r;
        let rho = (1.0 - z * z).max(0.0).sqrt();
        glam::DVec3::new(
            (rho * phi.cos()).copysign(u),
            (rho * phi.sin()).copysign(v),
            if lower { -z } else { z },
        )
    }

    /// A point of the unit square on a 97 × 97 lattice shifted off the map's kinks (its
    /// axes and diamond), and one step `h` either way stays in the same smooth piece.
    fn lattice() -> impl Iterator<Item = glam::DVec2> {
        (0..97 * 97).map(|k| {
            glam::DVec2::new(
                (f64::from(k % 97) + 0.37) / 97.0,
                (f64::from(k / 97) + 0.61) / 97.0,
            )
        })
    }

    /// The f32 map agrees with the f64 oracle, whose Jacobian is `4π` everywhere (central
    /// differences, away from the kinks): equal areas of the square cover equal solid
    /// angles.
    #[test]
    fn the_equal_area_map_matches_its_oracle_and_preserves_area() {
        let h = 1e-6;
        let mut checked = 0;
        for p in lattice() {
            let want = equal_area_f64(p);
            assert!((want.length() - 1.0).abs() < 1e-12, "{p}");
            let got = equal_area_square_to_sphere(p.as_vec2()).as_dvec3();
            assert!((got - want).length() < 2e-6, "{p}: {got} against {want}");
            let (u, v) = (2.0 * p.x - 1.0, 2.0 * p.y - 1.0);
            let near_kink =
                u.abs() < 1e-3 || v.abs() < 1e-3 || (u.abs() + v.abs() - 1.0).abs() < 1e-3;
            if near_kink {
                continue;
            }
            let du = (equal_area_f64(p + glam::DVec2::X * h)
                - equal_area_f64(p - glam::DVec2::X * h))
                / (2.0 * h);
            let dv = (equal_area_f64(p + glam::DVec2::Y * h)
                - equal_area_f64(p - glam::DVec2::Y * h))
                / (2.0 * h);
            let jacobian = du.cross(dv).length();
            assert!(
                (jacobian / (4.0 * std::f64::consts::PI) - 1.0).abs() < 1e-5,
                "{p}: {jacobian}"
            );
            checked += 1;
        }
        assert!(checked > 9000, "{checked}");
        assert_eq!(EnvLayout::EqualArea.jacobian(Vec2::new(0.3, 0.9)), 4.0 * PI);
    }

    /// Square → sphere → square and sphere → square → sphere return where they started,
    /// on the lattice and at the centre, the corners and the edge midpoints; the centre is
    /// `+z`, the corners `−z`, the edge midpoints `±x`, `±y`.
    #[test]
    fn the_equal_area_map_round_trips() {
        for p in lattice() {
            let p = p.as_vec2();
            let d = equal_area_square_to_sphere(p);
            let back = equal_area_sphere_to_square(d);
            assert!((back - p).length() < 1e-5, "{p}: {back}");
            let again = equal_area_square_to_sphere(back);
            assert!((again - d).length() < 1e-5, "{d}: {again}");
        }
        for (p, d) in [
            (Vec2::splat(0.5), Vec3A::Z),
            (Vec2::new(1.0, 0.5), Vec3A::X),
            (Vec2::new(0.0, 0.5), -Vec3A::X),
            (Vec2::new(0.5, 1.0), Vec3A::Y),
            (Vec2::new(0.5, 0.0), -Vec3A::Y),
        ] {
            assert!((equal_area_square_to_sphere(p) - d).length() < 1e-6, "{p}");
            assert!((equal_area_sphere_to_square(d) - p).length() < 1e-6, "{d}");
        }
        for corner in [Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::ONE] {
            assert!((equal_area_square_to_sphere(corner) + Vec3A::Z).length() < 1e-6);
        }
        // Just off a pole the precision holds (no 1 − |z| cancellation).
        let d = Vec3A::new(1e-4, 0.0, 1.0).normalize();
        let back = equal_area_square_to_sphere(equal_area_sphere_to_square(d));
        assert!((back - d).length() < 1e-7, "{back}");
    }

    /// A map of the equal-area layout must be square (the error names both sizes); the
    /// latitude–longitude layout takes any size; the names parse.
    #[test]
    fn an_equal_area_map_must_be_square() {
        let t = Texture::new(4, 2, vec![Vec3::ONE; 8]).unwrap();
        let e = EnvMap::with_layout(t.clone(), 1.0, EnvLayout::EqualArea).unwrap_err();
        assert_eq!(e.to_string(), "an equal-area map must be square, not 4×2");
        assert!(EnvMap::with_layout(t, 1.0, EnvLayout::LatLong).is_ok());
        assert_eq!(
            EnvLayout::from_name("equal_area"),
            Some(EnvLayout::EqualArea)
        );
        assert_eq!(EnvLayout::from_name("lat_long"), Some(EnvLayout::LatLong));
        assert_eq!(EnvLayout::from_name("octahedral"), None);
    }

    /// The checkerboard is Mitsuba's: with `cells / 2` periods per unit, `color0` where
    /// `frac(u·cells/2) > ½` and `frac(v·cells/2) > ½` agree, sharp at the cell edges.
    #[test]
    fn a_checkerboard_has_sharp_cells_of_alternating_colours() {
        let (a, b) = (Vec3::new(0.4, 0.1, 0.0), Vec3::new(0.0, 0.2, 0.9));
        let t = Texture::checkerboard(a, b, 8).unwrap();
        for i in 0..200 {
            let uv = Vec2::new(
                (i as f32 * 0.618_034) % 3.0 - 1.0,
                (i as f32 * 0.414_214) % 2.0,
            );
            let half = |x: f32| (x * 4.0 - (x * 4.0).floor()) > 0.5;
            let want = if half(uv.x) == half(uv.y) { a } else { b };
            assert_eq!(t.lookup(uv), want, "{uv}");
        }
        // Just either side of a cell edge: no blend.
        assert_eq!(t.lookup(Vec2::new(0.125 - 1e-4, 0.01)), a);
        assert_eq!(t.lookup(Vec2::new(0.125 + 1e-4, 0.01)), b);
        assert!(Texture::checkerboard(a, b, 0).is_none());
        assert!(Texture::checkerboard(-a, b, 2).is_none());
    }

    /// A turned map shows along `R·d` what the plain one shows along `d`, samples in the
    /// turned frame with the same density, and only rotations count as turns.
    #[test]
    fn a_rotated_map_is_the_map_seen_through_its_rotation() {
        let r = Mat3A::from_rotation_y(1.0) * Mat3A::from_rotation_x(0.3);
        let (plain, turned) = (map(), map().rotated(r));
        let bright = EnvLayout::LatLong.dir(Vec2::new(3.5 / 16.0, 2.5 / 8.0));
        assert_eq!(turned.radiance(r * bright), Vec3::splat(100.0));
        assert_ne!(turned.radiance(bright), Vec3::splat(100.0));
        for i in 0..50 {
            let u = Vec2::new((i as f32 * 0.618_034) % 1.0, (i as f32 + 0.5) / 50.0);
            let (d, pdf) = turned.sample(u).unwrap();
            let (d0, pdf0) = plain.sample(u).unwrap();
            assert!((d - r * d0).length() < 1e-4 && (pdf - pdf0).abs() <= 1e-4 * pdf0);
            assert!((turned.pdf(d) - pdf).abs() <= 1e-4 * pdf);
            assert_eq!(turned.radiance(d), plain.radiance(d0));
        }
        assert!(
            EnvMap::is_rotation(r)
                && !EnvMap::is_rotation(Mat3A::from_diagonal(glam::Vec3::new(1.0, 1.0, -1.0)))
        );
        assert!(!EnvMap::is_rotation(2.0 * r));
    }

    /// On a 3 × 3 image of distinct texels, a point a quarter of the way from a texel's
    /// centre towards the next one right and down mixes that texel with its right and lower
    /// neighbours (not the left or upper ones, which a 2-wide image cannot tell apart), by
    /// the bilinear weights; `texel` clamps coordinates past the edge to the edge texel.
    #[test]
    fn bilinear_neighbours_are_the_next_texels_and_texel_clamps() {
        let (w, h) = (3u32, 3u32);
        let texels: Vec<Vec3> = (0..w * h)
            .map(|i| Vec3::new(i as f32, (i * i) as f32, 1.0))
            .collect();
        let t = Texture::new(w, h, texels).unwrap();
        // Texel space (1.25, 1.25): column 1 → 2 by ¼, row 1 → 2 by ¼ (rows count down
        // from the top; `v = 0` is the bottom).
        let uv = Vec2::new(1.75 / 3.0, 1.0 - 1.75 / 3.0);
        let row = |y: u32| t.texel(1, y).lerp(t.texel(2, y), 0.25);
        let want = row(1).lerp(row(2), 0.25);
        let got = t.lookup(uv);
        assert!(
            (got - want).abs().max_element() < 1e-4,
            "{got} against {want}"
        );
        assert_eq!(t.texel(7, 0), t.texel(2, 0));
        assert_eq!(t.texel(0, 9), t.texel(0, 2));
        assert_eq!(t.texel(5, 5), t.texel(2, 2));
    }

    /// A distribution of zero everywhere is uniform (density 1 in every cell), not NaN.
    #[test]
    fn an_all_zero_distribution_is_uniform() {
        let d = Distribution1D::new(vec![0.0; 4]);
        for i in 0..4 {
            assert_eq!(d.pdf(i), 1.0);
        }
        let (x, i, pdf) = d.sample(0.6);
        assert!(
            (x - 0.6).abs() < 1e-6 && i == 2 && pdf == 1.0,
            "{x} {i} {pdf}"
        );
    }

    /// A direction of zero density is never drawn: `u.y = 0` is the pole `v = 0`, where a
    /// row covers no solid angle (`sin θ = 0`), so the draw is refused; every draw made
    /// elsewhere has a positive density, the one `pdf` gives.
    #[test]
    fn map_draws_no_direction_of_zero_density() {
        let m = map();
        for ux in [0.0, 0.3, 0.9] {
            let u = Vec2::new(ux, 0.0);
            assert_eq!(m.sample(u), None, "{u}");
            assert_eq!(m.pdf(EnvLayout::LatLong.dir(Vec2::new(ux, 0.0))), 0.0);
        }
        for i in 1..64 {
            let u = Vec2::new((i as f32 * 0.618_034) % 1.0, i as f32 / 64.0);
            let (d, pdf) = m.sample(u).expect("a draw off the poles");
            assert!(
                pdf > 0.0 && pdf == m.pdf(d),
                "{u}: {pdf} against {}",
                m.pdf(d)
            );
        }
    }

    /// The map's `u` stays in `[0, 1)` on the seam behind `-z` (`atan2` gives exactly π
    /// for the direction `+z`) and elsewhere.
    #[test]
    fn map_coordinates_stay_in_the_unit_square_on_the_seam() {
        for d in [
            Vec3A::Z,
            -Vec3A::Z,
            Vec3A::X,
            -Vec3A::X,
            Vec3A::Y,
            -Vec3A::Y,
        ] {
            let uv = EnvLayout::LatLong.uv(d);
            assert!(
                (0.0..1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y),
                "{d}: {uv}"
            );
        }
    }

    #[test]
    fn textures_filter_bilinearly_wrap_and_reject_bad_texels() {
        let t = Texture::new(2, 1, vec![Vec3::X, Vec3::Y]).unwrap();
        // Texel centres give the texels; wrapped coordinates the same.
        assert_eq!(t.lookup(Vec2::new(0.25, 0.5)), Vec3::X);
        assert_eq!(t.lookup(Vec2::new(1.75, 0.5)), Vec3::Y);
        assert_eq!(t.lookup(Vec2::new(-0.75, 3.5)), Vec3::X);
        // Halfway between the centres: the mean; at the edge u = 0 the repeat neighbour
        // (the last column) weighs as much as the first.
        let mid = Vec3::new(0.5, 0.5, 0.0);
        assert!((t.lookup(Vec2::new(0.5, 0.5)) - mid).abs().max_element() < 1e-6);
        assert!((t.lookup(Vec2::new(0.0, 0.5)) - mid).abs().max_element() < 1e-6);
        let q = t.lookup(Vec2::new(0.375, 0.5));
        assert!(
            (q - Vec3::new(0.75, 0.25, 0.0)).abs().max_element() < 1e-6,
            "{q}"
        );
        // Rows: v = 0 is the bottom; between rows the mean of both.
        let col = Texture::new(1, 2, vec![Vec3::X, Vec3::Z]).unwrap();
        assert_eq!(col.lookup(Vec2::new(0.5, 0.75)), Vec3::X);
        assert_eq!(col.lookup(Vec2::new(0.5, 0.25)), Vec3::Z);
        assert!(
            (col.lookup(Vec2::new(0.5, 0.5)) - Vec3::new(0.5, 0.0, 0.5))
                .abs()
                .max_element()
                < 1e-6
        );
        assert_eq!(col.lookup(Vec2::NAN), Vec3::X);
        assert!(t.lookup(Vec2::new(1e30, -1e30)).is_finite());
        assert!(Texture::new(2, 2, vec![Vec3::X]).is_err());
        assert!(Texture::new(1, 1, vec![Vec3::NAN]).is_err());
    }
}
