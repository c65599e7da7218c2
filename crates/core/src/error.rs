//! The core's error type: small, `Copy`, allocation-free, and specific about what went wrong.

use core::fmt;

/// Everything the core can refuse or fail at. Each variant says what and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Error {
    /// An input value is NaN or infinite. `what` names the input, `index` the element.
    NonFinite {
        /// Name of the input (e.g. `"joint angles q"`).
        what: &'static str,
        /// Index of the offending element.
        index: usize,
    },
    /// A parameter is outside its physical range (negative mass, zero length, ...).
    InvalidParameter {
        /// Name of the parameter and the rule it breaks.
        what: &'static str,
        /// Index of the link, joint, rotor or module it belongs to.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// An input has the wrong length.
    WrongLength {
        /// Name of the input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A value is beyond its limit (joint angle beyond the joint limit, ...).
    OutOfLimits {
        /// Name of the quantity.
        what: &'static str,
        /// Index of the element.
        index: usize,
        /// Value given.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A matrix that must be inverted is singular or too badly conditioned.
    Singular {
        /// Which matrix.
        what: &'static str,
    },
    /// An iteration did not converge within its cap.
    NotConverged {
        /// Which iteration.
        what: &'static str,
        /// Iterations done.
        iterations: usize,
        /// Residual reached.
        residual: f64,
    },
    /// A computation produced a non-finite number (caught before it could reach an actuator).
    NumericalFailure {
        /// Where it happened.
        what: &'static str,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NonFinite { what, index } => {
                write!(f, "{what}: element {index} is not a finite number")
            }
            Error::InvalidParameter { what, index, value } => {
                write!(f, "invalid parameter {what} (index {index}): {value}")
            }
            Error::WrongLength {
                what,
                expected,
                got,
            } => write!(f, "{what}: expected {expected} values, got {got}"),
            Error::OutOfLimits {
                what,
                index,
                value,
                lower,
                upper,
            } => write!(
                f,
                "{what}: element {index} = {value} is outside its limits [{lower}, {upper}]"
            ),
            Error::Singular { what } => write!(f, "{what} is singular"),
            Error::NotConverged {
                what,
                iterations,
                residual,
            } => write!(
                f,
                "{what} did not converge in {iterations} iterations (residual {residual:e})"
            ),
            Error::NumericalFailure { what } => {
                write!(
                    f,
                    "numerical failure in {what}: a non-finite value was produced"
                )
            }
        }
    }
}

impl core::error::Error for Error {}

/// Checks that every element of `values` is finite; the error names the first that is not.
pub fn check_finite(what: &'static str, values: &[f64]) -> Result<(), Error> {
    // A finite sum has finite terms (a NaN or an infinity makes the sum NaN or infinite): one
    // addition per value in the usual case; the values are tested one by one only when the sum
    // is not finite (also when finite values overflow it).
    let sum: f64 = values.iter().sum();
    if sum.is_finite() {
        return Ok(());
    }
    for (index, v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(Error::NonFinite { what, index });
        }
    }
    Ok(())
}

/// Checks that `value` is finite and > 0; otherwise [`Error::InvalidParameter`] naming `what`
/// and `index`.
pub fn check_positive(what: &'static str, index: usize, value: f64) -> Result<(), Error> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter { what, index, value })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod tests {
    use super::*;

    #[test]
    fn check_finite_names_the_first_non_finite_value_and_passes_finite_values_that_overflow_a_sum()
    {
        assert_eq!(check_finite("v", &[1.0, -2.0, 3.5]), Ok(()));
        assert_eq!(check_finite("v", &[]), Ok(()));
        // Finite values whose sum overflows are finite all the same.
        assert_eq!(check_finite("v", &[f64::MAX, f64::MAX, -1.0]), Ok(()));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(
                check_finite("v", &[0.0, 1.0, bad, f64::NAN]),
                Err(Error::NonFinite {
                    what: "v",
                    index: 2
                })
            );
        }
        // +∞ and −∞ cancel to NaN in the sum: still found, at the first.
        assert_eq!(
            check_finite("v", &[f64::INFINITY, f64::NEG_INFINITY]),
            Err(Error::NonFinite {
                what: "v",
                index: 0
            })
        );
    }
}
