//! Construction errors of shapes.

/// Why a shape cannot be built from the given parameters.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// A parameter is NaN or infinite.
    #[error("`{0}` must be finite")]
    NotFinite(&'static str),
    /// A parameter that must be positive is not.
    #[error("`{0}` must be > 0 (got {1})")]
    NotPositive(&'static str, f32),
    /// A direction has zero length.
    #[error("`{0}` must not be the zero vector")]
    ZeroVector(&'static str),
    /// A parameter is out of its range.
    #[error("`{name}` = {value} is out of range: {why}")]
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f32,
        /// The range it must lie in.
        why: &'static str,
    },
    /// An expression does not parse, uses a variable other than the allowed ones, or
    /// cannot be differentiated.
    #[error("expression `{expr}`: {why}")]
    Expression {
        /// The expression text.
        expr: String,
        /// What is wrong with it.
        why: String,
    },
}
