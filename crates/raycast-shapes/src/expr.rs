//! Scalar expressions of a few named variables, parsed and differentiated by `exmex`
//! (Bertiqwerty, `exmex` 0.21: `FlatEx::parse`, `Differentiate::partial`), evaluated in f64.

use crate::ShapeError;
use exmex::prelude::*;
use std::sync::Arc;

/// The function of an implicit or parametric surface: a Rust closure `C`, or parsed
/// expressions `E` with their partial derivatives `D` (`None` where one does not
/// differentiate).
pub(crate) enum Func<C: ?Sized, E, D> {
    Closure(Arc<C>),
    Expr(Arc<(E, Option<D>)>),
}

impl<C: ?Sized, E, D> Clone for Func<C, E, D> {
    fn clone(&self) -> Self {
        match self {
            Self::Closure(c) => Self::Closure(Arc::clone(c)),
            Self::Expr(e) => Self::Expr(Arc::clone(e)),
        }
    }
}

impl<C: ?Sized, E: std::fmt::Debug, D> Func<C, E, D> {
    /// What a surface's `Debug` shows of it: `closure`, or the expressions.
    pub(crate) fn label(&self) -> String {
        match self {
            Self::Closure(_) => "closure".to_owned(),
            Self::Expr(e) => format!("{:?}", e.0),
        }
    }
}

/// A parsed expression over the variables `vars` (e.g. `["x", "y", "z"]`).
#[derive(Clone, Debug)]
pub(crate) struct Expr {
    ex: FlatEx<f64>,
    /// For each variable of `ex` (exmex orders them alphabetically), its index in `vars`.
    slots: [usize; 3],
    n: usize,
}

impl Expr {
    /// Parses `text`, allowing only the variables in `vars` (at most 3).
    pub(crate) fn parse(text: &str, vars: &[&str]) -> Result<Self, ShapeError> {
        let err = |why: String| ShapeError::Expression {
            expr: text.to_owned(),
            why,
        };
        let ex = FlatEx::<f64>::parse(text).map_err(|e| err(e.to_string()))?;
        Self::from_flat(ex, vars).map_err(err)
    }

    fn from_flat(ex: FlatEx<f64>, vars: &[&str]) -> Result<Self, String> {
        let mut slots = [0; 3];
        let names = ex.var_names();
        if names.len() > 3 {
            return Err(format!(
                "uses {} variables; only {} are allowed",
                names.len(),
                vars.join(", ")
            ));
        }
        for (i, name) in names.iter().enumerate() {
            slots[i] = vars.iter().position(|v| v == name).ok_or_else(|| {
                format!("unknown variable `{name}` (allowed: {})", vars.join(", "))
            })?;
        }
        let n = names.len();
        Ok(Self { ex, slots, n })
    }

    /// The value at `vals` (indexed like `vars`); NaN where the expression is undefined.
    #[inline]
    pub(crate) fn eval(&self, vals: &[f64; 3]) -> f64 {
        let args = [
            vals[self.slots[0]],
            vals[self.slots[1]],
            vals[self.slots[2]],
        ];
        self.ex.eval(&args[..self.n]).unwrap_or(f64::NAN)
    }

    /// `∂/∂vars[var]`, or `None` when the expression does not use that variable (zero).
    pub(crate) fn partial(&self, var: usize) -> Result<Option<Self>, ShapeError> {
        let Some(i) = self.slots[..self.n].iter().position(|&s| s == var) else {
            return Ok(None);
        };
        let text = self.ex.unparse().to_owned();
        let d = self
            .ex
            .clone()
            .partial(i)
            .map_err(|e| ShapeError::Expression {
                expr: text.clone(),
                why: format!("cannot differentiate: {e}"),
            })?;
        // The derivative keeps the variables of the original, so the slots carry over.
        Ok(Some(Self {
            ex: d,
            slots: self.slots,
            n: self.n,
        }))
    }
}

/// A gradient or a pair of partial derivatives: one optional expression per variable.
#[derive(Clone, Debug)]
pub(crate) struct Partials<const N: usize>(pub(crate) [Option<Expr>; N]);

impl<const N: usize> Partials<N> {
    /// All partials of `e` over its first `N` variables, or `None` when one fails.
    pub(crate) fn of(e: &Expr) -> Option<Self> {
        let mut out: [Option<Expr>; N] = std::array::from_fn(|_| None);
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = e.partial(i).ok()?;
        }
        Some(Self(out))
    }

    /// The partials at `vals`.
    #[inline]
    pub(crate) fn eval(&self, vals: &[f64; 3]) -> [f64; N] {
        std::array::from_fn(|i| self.0[i].as_ref().map_or(0.0, |e| e.eval(vals)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variables_map_by_name_and_partials_work() {
        let e = Expr::parse("z^2 + 3*x", &["x", "y", "z"]).unwrap();
        assert_eq!(e.eval(&[1.0, 100.0, 2.0]), 7.0);
        let g = Partials::<3>::of(&e).unwrap();
        assert_eq!(g.eval(&[1.0, 100.0, 2.0]), [3.0, 0.0, 4.0]);
        assert!(matches!(
            Expr::parse("x + w", &["x", "y", "z"]),
            Err(ShapeError::Expression { .. })
        ));
        assert!(matches!(
            Expr::parse("x + (", &["x", "y", "z"]),
            Err(ShapeError::Expression { .. })
        ));
    }
}
