//! Surface materials. This slice has the Phong model (Phong 1975; notes, "Shading"):
//! `L = k_a·A + Σ_lights L_i·(k_d·max(0, n·l) + k_s·max(0, r·v)^s)` with `r` the mirror image
//! of `l` about `n`. The enum leaves room for mirror, dielectric and path-traced materials.

use glam::Vec3;

/// Why a material cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum MaterialError {
    /// A parameter is NaN or infinite.
    #[error("`{0}` must be finite")]
    NotFinite(&'static str),
    /// A parameter is negative.
    #[error("`{0}` must not be negative")]
    Negative(&'static str),
}

/// The Phong reflection model's coefficients (linear RGB).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phong {
    /// Reflectance of the ambient light `k_a`.
    pub ambient: Vec3,
    /// Diffuse reflectance `k_d`.
    pub diffuse: Vec3,
    /// Specular reflectance `k_s`.
    pub specular: Vec3,
    /// Specular exponent `s` (larger is sharper).
    pub shininess: f32,
}

impl Phong {
    /// A Phong material; every coefficient finite and non-negative.
    pub fn new(
        ambient: Vec3,
        diffuse: Vec3,
        specular: Vec3,
        shininess: f32,
    ) -> Result<Self, MaterialError> {
        for (c, name) in [
            (ambient, "ambient"),
            (diffuse, "diffuse"),
            (specular, "specular"),
        ] {
            if !c.is_finite() {
                return Err(MaterialError::NotFinite(name));
            }
            if c.min_element() < 0.0 {
                return Err(MaterialError::Negative(name));
            }
        }
        if !shininess.is_finite() {
            return Err(MaterialError::NotFinite("shininess"));
        }
        if shininess < 0.0 {
            return Err(MaterialError::Negative("shininess"));
        }
        Ok(Self {
            ambient,
            diffuse,
            specular,
            shininess,
        })
    }
}

/// A surface material.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Material {
    /// Phong illumination.
    Phong(Phong),
}

impl Material {
    /// Light grey, matte: what objects without a material get.
    pub const DEFAULT: Self = Self::Phong(Phong {
        ambient: Vec3::splat(0.7),
        diffuse: Vec3::splat(0.7),
        specular: Vec3::ZERO,
        shininess: 1.0,
    });

    /// The diffuse colour (what the `cast` debug integrator shows).
    #[inline]
    #[must_use]
    pub const fn base_color(&self) -> Vec3 {
        match self {
            Self::Phong(p) => p.diffuse,
        }
    }
}

impl Default for Material {
    fn default() -> Self {
        Self::DEFAULT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phong_validates() {
        assert!(Phong::new(Vec3::ZERO, Vec3::ONE, Vec3::ONE, 10.0).is_ok());
        assert_eq!(
            Phong::new(Vec3::ZERO, Vec3::NAN, Vec3::ONE, 1.0),
            Err(MaterialError::NotFinite("diffuse"))
        );
        assert_eq!(
            Phong::new(Vec3::ZERO, Vec3::ONE, -Vec3::ONE, 1.0),
            Err(MaterialError::Negative("specular"))
        );
        assert_eq!(
            Phong::new(Vec3::ZERO, Vec3::ONE, Vec3::ONE, -1.0),
            Err(MaterialError::Negative("shininess"))
        );
    }
}
