//! The error type of batten's geometry kernels: every variant says what was wrong and where
//! (which control point, which parameter), so that a caller can report it to a user.

use core::fmt;

/// Why a kernel refused its input.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A control polygon, point list or node list had no entries (or fewer than needed).
    TooFewPoints {
        /// What was being built, e.g. "Bezier control polygon".
        what: &'static str,
        /// The number given.
        found: usize,
        /// The least number accepted.
        needed: usize,
    },
    /// A coordinate, weight or parameter was NaN or infinite.
    NonFinite {
        /// What held the value, e.g. "control point".
        what: &'static str,
        /// Its index in the input.
        index: usize,
    },
    /// A rational weight was zero or negative.
    NonPositiveWeight {
        /// The index of the weight.
        index: usize,
        /// The weight given.
        weight: f64,
    },
    /// A scalar parameter was outside its allowed range.
    BadParameter {
        /// The parameter's name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What the value must satisfy.
        expected: &'static str,
    },
    /// Two slices that must have the same length did not.
    LengthMismatch {
        /// What the slices hold.
        what: &'static str,
        /// The length expected.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// Two interpolation nodes had the same parameter value.
    DuplicateNode {
        /// The first index.
        first: usize,
        /// The second index.
        second: usize,
        /// The shared parameter value.
        t: f64,
    },
    /// A conversion target cannot represent the source exactly at one joint.
    NotRepresentable {
        /// What the target is, e.g. "Catmull-Rom spline".
        target: &'static str,
        /// The index of the joint (control point of the target) where it fails.
        joint: usize,
        /// How far off the source is there, in units of length: the distance the
        /// source's control point would have to move.
        deviation: f64,
    },
    /// A B-spline knot vector broke one of its rules (non-decreasing, multiplicity at most
    /// degree + 1, a non-empty domain).
    BadKnotVector {
        /// The index of the knot where the rule fails.
        index: usize,
        /// The knot's value.
        value: f64,
        /// The rule, e.g. "knots must not decrease".
        rule: &'static str,
    },
    /// A matrix given as a basis is singular (or too ill-conditioned to invert).
    SingularBasis {
        /// The smallest pivot met during elimination.
        pivot: f64,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::TooFewPoints {
                what,
                found,
                needed,
            } => write!(f, "{what}: {found} points given, at least {needed} needed"),
            Error::NonFinite { what, index } => {
                write!(f, "{what} {index} is not finite (NaN or infinite)")
            }
            Error::NonPositiveWeight { index, weight } => {
                write!(
                    f,
                    "weight {index} is {weight}: rational weights must be > 0"
                )
            }
            Error::BadParameter {
                name,
                value,
                expected,
            } => write!(f, "parameter {name} = {value}: expected {expected}"),
            Error::LengthMismatch {
                what,
                expected,
                found,
            } => write!(f, "{what}: expected length {expected}, found {found}"),
            Error::DuplicateNode { first, second, t } => {
                write!(f, "nodes {first} and {second} share the parameter t = {t}")
            }
            Error::NotRepresentable {
                target,
                joint,
                deviation,
            } => write!(
                f,
                "not representable as a {target}: joint {joint} is off by {deviation:e}"
            ),
            Error::BadKnotVector { index, value, rule } => {
                write!(f, "knot {index} ({value}): {rule}")
            }
            Error::SingularBasis { pivot } => write!(
                f,
                "basis matrix is singular or ill-conditioned (smallest pivot {pivot:e})"
            ),
        }
    }
}

impl std::error::Error for Error {}

/// The result type of batten's kernels.
pub type Result<T, E = Error> = core::result::Result<T, E>;

/// Checks that a parameter is finite, naming it in the error.
pub(crate) fn finite_param(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::BadParameter {
            name,
            value,
            expected: "a finite number",
        })
    }
}

/// Checks that every point is finite and that there are at least `needed` of them.
pub(crate) fn check_points<V: crate::Vector>(
    what: &'static str,
    points: &[V],
    needed: usize,
) -> Result<()> {
    if points.len() < needed {
        return Err(Error::TooFewPoints {
            what,
            found: points.len(),
            needed,
        });
    }
    match points.iter().position(|p| !p.is_finite_vec()) {
        Some(index) => Err(Error::NonFinite { what, index }),
        None => Ok(()),
    }
}

/// Checks that there are `expected` finite, strictly increasing knots.
pub(crate) fn check_knots(knots: &[f64], expected: usize) -> Result<()> {
    if knots.len() != expected {
        return Err(Error::LengthMismatch {
            what: "knots",
            expected,
            found: knots.len(),
        });
    }
    if let Some(index) = knots.iter().position(|k| !k.is_finite()) {
        return Err(Error::NonFinite {
            what: "knot",
            index,
        });
    }
    if let Some(i) = knots.windows(2).position(|w| w[1] <= w[0]) {
        return Err(Error::BadParameter {
            name: "knot",
            value: knots[i + 1],
            expected: "knots in strictly increasing order",
        });
    }
    Ok(())
}
