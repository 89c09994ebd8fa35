//! Typed errors of the fluid crate.

use thiserror::Error;

/// A particle file that could not be read.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum ReadError {
    /// The file could not be opened or read.
    #[error("{file}: {why}")]
    Io {
        /// The file.
        file: String,
        /// The operating system's reason.
        why: String,
    },
    /// Binary data truncated or malformed at a byte offset.
    #[error("{file}: byte {offset}: {why}")]
    At {
        /// The file.
        file: String,
        /// Byte offset of the failure (in the decompressed stream for gzip files).
        offset: usize,
        /// What was wrong.
        why: String,
    },
    /// Text data malformed on a line (1-based).
    #[error("{file}: line {line}: {why}")]
    Line {
        /// The file.
        file: String,
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        why: String,
    },
}

/// Fluid parameters that cannot make a surface.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum FluidError {
    /// A parameter that must be finite and positive is not.
    #[error("`{name}` must be finite and > 0, got {value}")]
    NotPositive {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f32,
    },
    /// The iso value must lie strictly between 0 and the largest density.
    #[error("`iso` must be finite and > 0, got {0}")]
    BadIso(f32),
    /// A grid whose tiles were chosen for one iso value asked for the surface of another.
    #[error("the grid's tiles were chosen for iso {tiled}, not for iso {iso}")]
    TiledForIso {
        /// The iso value of the tiles.
        tiled: f32,
        /// The iso value asked for.
        iso: f32,
    },
    /// No particles, or none with a finite position.
    #[error("no particles")]
    NoParticles,
    /// The grid would need more points than its indices hold.
    #[error("the grid is too large: {0} cells along an axis (raise `cell_size`)")]
    TooLarge(f64),
}

impl FluidError {
    /// The parameter the error is about (`radius`, `cell_size`, `kernel_radius`, `iso`),
    /// when it names one (`cell_size` for a grid too large).
    #[must_use]
    pub const fn parameter(&self) -> Option<&'static str> {
        match self {
            Self::NotPositive { name, .. } => Some(name),
            Self::BadIso(_) | Self::TiledForIso { .. } => Some("iso"),
            Self::TooLarge(_) => Some("cell_size"),
            Self::NoParticles => None,
        }
    }
}
