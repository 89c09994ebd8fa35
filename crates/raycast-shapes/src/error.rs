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

impl ShapeError {
    /// The parameter the error is about (`radius`), when it names one; an expression error
    /// names its expression instead ([`ShapeError::Expression`]'s `expr`).
    #[must_use]
    pub const fn parameter(&self) -> Option<&'static str> {
        match self {
            Self::NotFinite(name) | Self::NotPositive(name, _) | Self::ZeroVector(name) => {
                Some(name)
            }
            Self::OutOfRange { name, .. } => Some(name),
            Self::Expression { .. } => None,
        }
    }

    /// What is wrong, without the parameter's name: `must be > 0 (got -1)`, for a message
    /// that names the parameter its own way (a scene file's key path).
    #[must_use]
    pub fn problem(&self) -> String {
        match self {
            Self::NotFinite(_) => "must be finite".to_owned(),
            Self::NotPositive(_, got) => format!("must be > 0 (got {got})"),
            Self::ZeroVector(_) => "must not be the zero vector".to_owned(),
            Self::OutOfRange { value, why, .. } => format!("{value} is out of range: {why}"),
            Self::Expression { .. } => self.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::ShapeError;

    #[test]
    fn the_problem_is_the_message_without_the_name() {
        let errors = [
            ShapeError::NotFinite("radius"),
            ShapeError::NotPositive("radius", -1.0),
            ShapeError::ZeroVector("normal"),
            ShapeError::OutOfRange {
                name: "phi_max",
                value: 400.0,
                why: "(0, 360]",
            },
        ];
        for e in errors {
            let name = e.parameter().unwrap();
            let whole = e.to_string();
            let rest = whole.strip_prefix(&format!("`{name}` ")).unwrap();
            assert_eq!(rest.trim_start_matches("= "), e.problem(), "{whole}");
        }
        let expr = ShapeError::Expression {
            expr: "x +".into(),
            why: "unexpected end".into(),
        };
        assert_eq!((expr.parameter(), expr.problem()), (None, expr.to_string()));
    }
}
