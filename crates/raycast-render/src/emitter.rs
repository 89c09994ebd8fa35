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
}

impl std::fmt::Debug for AreaLight {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AreaLight")
            .field("object", &self.object)
            .field("prims", &self.prims)
            .field("area", &self.shape.area())
            .field("radiance", &self.radiance)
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

/// An equirectangular environment map with its sampling distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvMap {
    image: Texture,
    scale: f32,
    rows: Distribution1D,
    cols: Vec<Distribution1D>,
    /// World directions to the map's own frame (the inverse of its placement).
    to_map: Mat3A,
}

impl EnvMap {
    /// The map `image` times `scale ≥ 0`. Texels are weighted by their luminance times
    /// `sin θ` (the solid angle a row covers), so bright and large regions are chosen often.
    #[must_use]
    pub fn new(image: Texture, scale: f32) -> Self {
        let (w, h) = (image.width, image.height);
        let cols: Vec<Distribution1D> = (0..h)
            .map(|y| {
                let sin = (PI * (y as f32 + 0.5) / h as f32).sin();
                Distribution1D::new(
                    (0..w)
                        .map(|x| {
                            let t = image.texel(x, y);
                            // A small floor keeps every direction possible where the map is
                            // black but not zero (no bias: the pdf is what is sampled).
                            (t.max_element() + 1e-4) * sin
                        })
                        .collect(),
                )
            })
            .collect();
        let rows = Distribution1D::new(cols.iter().map(|c| c.integral).collect());
        Self {
            image,
            scale: scale.max(0.0),
            rows,
            cols,
            to_map: Mat3A::IDENTITY,
        }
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

    fn uv(d: Vec3A) -> Vec2 {
        let u = 0.5 + d.x.atan2(-d.z) / TAU;
        let v = d.y.clamp(-1.0, 1.0).acos() / PI;
        Vec2::new(u - u.floor(), v)
    }

    fn dir(uv: Vec2) -> Vec3A {
        let phi = (uv.x - 0.5) * TAU;
        let theta = uv.y * PI;
        let (st, ct) = theta.sin_cos();
        let (sp, cp) = phi.sin_cos();
        Vec3A::new(st * sp, ct, -st * cp)
    }

    fn cell(&self, uv: Vec2) -> (u32, u32) {
        let x = ((uv.x * self.image.width as f32) as u32).min(self.image.width - 1);
        let y = ((uv.y * self.image.height as f32) as u32).min(self.image.height - 1);
        (x, y)
    }

    fn radiance(&self, d: Vec3A) -> Vec3 {
        let (x, y) = self.cell(Self::uv(self.to_map * d));
        self.image.texel(x, y) * self.scale
    }

    fn pdf(&self, d: Vec3A) -> f32 {
        let uv = Self::uv(self.to_map * d);
        let sin = (uv.y * PI).sin();
        if !(sin > 0.0) {
            return 0.0;
        }
        let (x, y) = self.cell(uv);
        let p = self.rows.pdf(y as usize) * self.cols[y as usize].pdf(x as usize);
        p / (2.0 * PI * PI * sin)
    }

    fn sample(&self, u: Vec2) -> Option<(Vec3A, f32)> {
        let (v, y, _) = self.rows.sample(u.y);
        let (uu, _, _) = self.cols[y].sample(u.x);
        let d = self.to_map.transpose() * Self::dir(Vec2::new(uu, v));
        let pdf = self.pdf(d);
        (pdf > 0.0).then_some((d, pdf))
    }
}

/// What rays leaving the scene see.
#[derive(Clone, Debug, PartialEq)]
pub enum Environment {
    /// The same radiance from every direction.
    Constant(Vec3),
    /// An equirectangular map.
    Map(Box<EnvMap>),
}

impl Default for Environment {
    fn default() -> Self {
        Self::Constant(Vec3::ZERO)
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
            let uv = EnvMap::uv(d);
            assert!((EnvMap::dir(uv) - d).length() < 1e-4);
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
                let d = EnvMap::dir(uv);
                let dw = (uv.y * PI).sin() * (PI / nt as f32) * (TAU / np as f32);
                sum += f64::from(m.pdf(d) * dw);
            }
        }
        assert!((sum - 1.0).abs() < 2e-3, "{sum}");
        let bright = EnvMap::dir(Vec2::new(3.5 / 16.0, 2.5 / 8.0));
        assert!(m.pdf(bright) > 10.0 * m.pdf(-bright));
        assert_eq!(m.radiance(bright), Vec3::splat(100.0));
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
        let bright = EnvMap::dir(Vec2::new(3.5 / 16.0, 2.5 / 8.0));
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
            assert_eq!(m.pdf(EnvMap::dir(Vec2::new(ux, 0.0))), 0.0);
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
            let uv = EnvMap::uv(d);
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
