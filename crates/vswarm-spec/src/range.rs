//! The one rule for a number that reaches the simulation, the controller, the renderer or a
//! study, whether from the command line or a file key: it is finite, and within its documented
//! range. Every check says the value and what is allowed in the same words.

use std::fmt;

/// One end of a [`Range`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// No bound beyond finiteness.
    Unbounded,
    /// The value itself is allowed.
    Closed(f64),
    /// The value itself is not allowed.
    Open(f64),
}

/// The values a number may take: finite, and between two bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub low: Bound,
    pub high: Bound,
}

impl Range {
    /// Any finite number.
    pub const FINITE: Range = Range::new(Bound::Unbounded, Bound::Unbounded);
    /// Finite and > 0.
    pub const POSITIVE: Range = Range::new(Bound::Open(0.0), Bound::Unbounded);
    /// Finite and >= 0.
    pub const NON_NEGATIVE: Range = Range::new(Bound::Closed(0.0), Bound::Unbounded);
    /// A share in (0, 1].
    pub const FRACTION: Range = Range::new(Bound::Open(0.0), Bound::Closed(1.0));
    /// A probability or share in [0, 1].
    pub const UNIT: Range = Range::new(Bound::Closed(0.0), Bound::Closed(1.0));
    /// A gain of the vision model (alpha0, beta0): finite and >= 0.
    pub const GAIN: Range = Range::NON_NEGATIVE;

    pub const fn new(low: Bound, high: Bound) -> Self {
        Range { low, high }
    }

    /// Finite and in `[low, high]`.
    pub const fn closed(low: f64, high: f64) -> Self {
        Range::new(Bound::Closed(low), Bound::Closed(high))
    }

    /// This range with its upper end at `high`, allowed.
    pub const fn at_most(self, high: f64) -> Self {
        Range::new(self.low, Bound::Closed(high))
    }

    /// This range with its upper end at `high`, not allowed.
    pub const fn below(self, high: f64) -> Self {
        Range::new(self.low, Bound::Open(high))
    }

    /// Whether `value` is allowed.
    pub fn contains(&self, value: f64) -> bool {
        let low = match self.low {
            Bound::Unbounded => true,
            Bound::Closed(x) => value >= x,
            Bound::Open(x) => value > x,
        };
        let high = match self.high {
            Bound::Unbounded => true,
            Bound::Closed(x) => value <= x,
            Bound::Open(x) => value < x,
        };
        value.is_finite() && low && high
    }

    /// `value` if allowed, else "expected ..., got VALUE".
    pub fn check(&self, value: f64) -> Result<f64, String> {
        if self.contains(value) {
            Ok(value)
        } else {
            Err(format!("expected {self}, got {value}"))
        }
    }

    /// A command-line value parsed and checked: the number if allowed, else
    /// "expected ..., got `TEXT`".
    pub fn parse(&self, text: &str) -> Result<f64, String> {
        match text.trim().parse::<f64>() {
            Ok(value) if self.contains(value) => Ok(value),
            _ => Err(format!("expected {self}, got `{text}`")),
        }
    }
}

impl fmt::Display for Range {
    /// "a finite number", "a finite number > 0", "a finite number >= 0 and <= 1".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a finite number")?;
        let mut sep = " ";
        match self.low {
            Bound::Unbounded => {}
            Bound::Closed(x) => {
                write!(f, " >= {x}")?;
                sep = " and ";
            }
            Bound::Open(x) => {
                write!(f, " > {x}")?;
                sep = " and ";
            }
        }
        match self.high {
            Bound::Unbounded => Ok(()),
            Bound::Closed(x) => write!(f, "{sep}<= {x}"),
            Bound::Open(x) => write!(f, "{sep}< {x}"),
        }
    }
}

/// A whole number of at least `min`, parsed from the command line: "expected a whole number >=
/// MIN, got `TEXT`" otherwise (negative numbers and NaN included).
pub fn parse_whole_number(text: &str, min: u64) -> Result<u64, String> {
    parse_whole_number_between(text, min, u64::MAX)
}

/// A whole number in `[min, max]`, parsed from the command line: "expected a whole number >= MIN
/// and <= MAX, got `TEXT`" otherwise.
pub fn parse_whole_number_between(text: &str, min: u64, max: u64) -> Result<u64, String> {
    match text.trim().parse::<i128>() {
        Ok(n) if n >= i128::from(min) && n <= i128::from(max) => Ok(n as u64),
        _ if max == u64::MAX => Err(format!("expected a whole number >= {min}, got `{text}`")),
        _ => Err(format!(
            "expected a whole number >= {min} and <= {max}, got `{text}`"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_values_are_never_allowed() {
        for range in [
            Range::FINITE,
            Range::POSITIVE,
            Range::NON_NEGATIVE,
            Range::UNIT,
        ] {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert!(!range.contains(bad), "{range} {bad}");
            }
        }
    }

    #[test]
    fn bounds_are_open_or_closed_as_said() {
        assert!(!Range::POSITIVE.contains(0.0) && Range::POSITIVE.contains(1e-300));
        assert!(Range::NON_NEGATIVE.contains(0.0) && !Range::NON_NEGATIVE.contains(-1e-300));
        assert!(Range::FRACTION.contains(1.0) && !Range::FRACTION.contains(0.0));
        assert!(!Range::POSITIVE.below(10.0).contains(10.0));
        assert!(Range::POSITIVE.at_most(10.0).contains(10.0));
        assert!(Range::closed(-1.0, 1.0).contains(-1.0));
    }

    #[test]
    fn messages_say_what_is_allowed_and_what_was_given() {
        assert_eq!(
            Range::POSITIVE.parse("nan").unwrap_err(),
            "expected a finite number > 0, got `nan`"
        );
        assert_eq!(
            Range::UNIT.check(-0.5).unwrap_err(),
            "expected a finite number >= 0 and <= 1, got -0.5"
        );
        assert_eq!(Range::FINITE.to_string(), "a finite number");
        assert_eq!(Range::NON_NEGATIVE.below(10.0).parse(" 2.5"), Ok(2.5));
        assert_eq!(
            parse_whole_number("-1", 1).unwrap_err(),
            "expected a whole number >= 1, got `-1`"
        );
        assert_eq!(parse_whole_number("0", 0), Ok(0));
        assert!(parse_whole_number("inf", 0).is_err());
        assert_eq!(
            parse_whole_number_between("65", 1, 64).unwrap_err(),
            "expected a whole number >= 1 and <= 64, got `65`"
        );
    }
}
