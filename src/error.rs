//! Errors of the pure kernels. The pyo3 layer maps each variant onto a `gearsim.errors` class.

/// A kernel refused its input or could not produce a meaningful result.
///
/// Every message names the offending parameter, its value and the valid range (or the valid
/// choices), so the Python layer can pass it on unchanged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GearError {
    /// A parameter is outside its valid range (maps to `gearsim.errors.ParameterError`).
    /// `value` is already formatted as Python would print it (`0.0`, `nan`, `1e-05`, `3`).
    #[error("{name} = {value} is out of range: {expected}")]
    Parameter {
        name: &'static str,
        value: String,
        expected: String,
    },
    /// A string option is not one of its names (maps to `gearsim.errors.ParameterError`).
    #[error("{name} = {} is not one of {}", quoted(value), choices.iter().map(|c| quoted(c)).collect::<Vec<_>>().join(", "))]
    Choice {
        name: &'static str,
        value: String,
        choices: &'static [&'static str],
    },
    /// A valid option that cannot be combined with another input, for example a crack on a
    /// stiffness model without one (maps to `gearsim.errors.ParameterError`).
    #[error("{name} = {} {reason}", quoted(value))]
    Unsupported {
        name: &'static str,
        value: &'static str,
        reason: String,
    },
    /// Faults that contradict each other or that the model cannot represent together, the
    /// message naming them, their teeth and why (maps to `gearsim.errors.ParameterError`).
    #[error("{0}")]
    Faults(String),
    /// The two gears cannot mesh as given (maps to `gearsim.errors.GeometryError`).
    #[error("{0}")]
    Geometry(String),
    /// An output would exceed the memory limit (maps to `gearsim.errors.MemoryLimitError`).
    #[error("{0}")]
    Memory(String),
    /// Stopped from outside (Ctrl-C); the bindings raise the pending KeyboardInterrupt.
    #[error("cancelled")]
    Cancelled,
}

impl GearError {
    /// A real-valued parameter out of range.
    pub fn parameter(name: &'static str, value: f64, expected: impl Into<String>) -> Self {
        GearError::Parameter {
            name,
            value: real(value),
            expected: expected.into(),
        }
    }

    /// An integer-valued parameter (a count, an index, a length) out of range.
    pub fn count(name: &'static str, value: impl std::fmt::Display, expected: impl Into<String>) -> Self {
        GearError::Parameter {
            name,
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    /// A string option that is not one of `choices`.
    pub fn choice(name: &'static str, value: &str, choices: &'static [&'static str]) -> Self {
        GearError::Choice {
            name,
            value: value.to_owned(),
            choices,
        }
    }
}

/// A string as Python's `repr` prints it (single quotes), so messages read the same whether
/// Python or Rust raised them.
pub(crate) fn quoted(s: &str) -> String {
    format!("'{}'", s.replace('\\', "\\\\").replace('\'', "\\'"))
}

/// A float as Python's `repr` prints it: the shortest round-trip digits, `.0` on integral
/// values, scientific notation below 1e-4 and from 1e16 (`1e-05`, `2e+16`), `nan`, `inf`.
pub fn real(v: f64) -> String {
    if v.is_nan() {
        return "nan".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let sci = format!("{v:e}");
    let (mantissa, exponent) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    if v == 0.0 || (-4..16).contains(&exponent) {
        let s = v.to_string();
        if s.contains('.') { s } else { format!("{s}.0") }
    } else {
        format!("{mantissa}e{}{:02}", if exponent < 0 { '-' } else { '+' }, exponent.abs())
    }
}

/// A float as Python's `format(v, f".{digits}g")` prints it: `digits` significant digits,
/// trailing zeros dropped, scientific notation below 1e-4 and from 10^digits (`0.003`,
/// `5e-05`, `4.26e+07`). For derived numbers and suggested values ("pass 0.003" rather than
/// "pass 0.0030000000000000005").
pub fn general(v: f64, digits: usize) -> String {
    if !v.is_finite() || v == 0.0 {
        return real(v).trim_end_matches(".0").to_string();
    }
    let d = digits.max(1);
    let sci = format!("{:.*e}", d - 1, v);
    let (mantissa, exponent) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let trim = |s: String| if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if (-4..d as i32).contains(&exponent) {
        trim(format!("{:.*}", (d as i32 - 1 - exponent).max(0) as usize, v))
    } else {
        format!("{}e{}{:02}", trim(mantissa.to_string()), if exponent < 0 { '-' } else { '+' }, exponent.abs())
    }
}

pub type Result<T> = std::result::Result<T, GearError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_print_as_python_prints_them() {
        for (v, want) in [
            (0.0, "0.0"),
            (-1.0, "-1.0"),
            (0.002, "0.002"),
            (-0.002, "-0.002"),
            (1e-4, "0.0001"),
            (1e-5, "1e-05"),
            (2.5e-7, "2.5e-07"),
            (2e11, "200000000000.0"),
            (1e16, "1e+16"),
            (1.5e300, "1.5e+300"),
            (f64::NAN, "nan"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (0.1 + 0.2, "0.30000000000000004"),
        ] {
            assert_eq!(real(v), want, "{v}");
        }
        for (v, d, want) in [
            (3.0 * 1e-3 * 1.0000000001, 6, "0.003"),
            (0.05e-3, 6, "5e-05"),
            (42567100.0, 3, "4.26e+07"),
            (1e7, 6, "1e+07"),
            (200.0, 6, "200"),
            (0.0879752, 4, "0.08798"),
            (-2.5, 6, "-2.5"),
            (0.0, 6, "0"),
        ] {
            assert_eq!(general(v, d), want, "{v}");
        }
    }

    #[test]
    fn a_bad_choice_names_the_parameter_the_value_and_the_choices() {
        let e = GearError::choice("window", "hanning", &["hann", "flattop"]);
        assert_eq!(e.to_string(), "window = 'hanning' is not one of 'hann', 'flattop'");
        assert_eq!(GearError::count("teeth", -25i64, "an integer >= 6").to_string(), "teeth = -25 is out of range: an integer >= 6");
    }
}
