//! What an interval of a difference, or a test's p, lets the report say: one type for every
//! verdict, with its words in one place.

use serde::Serialize;

/// The level a test's p is judged at, and the intervals' two-sided error.
pub const ALPHA: f64 = 0.05;

/// An interval's or a test's verdict on a difference from 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The interval lies above 0 (or the test rejects "no effect").
    Above,
    /// The interval lies below 0.
    Below,
    /// The interval includes 0, or the test does not reject.
    NotEstablished,
    /// Nothing to decide on: no draws, too few repetitions.
    NoData,
}

impl Verdict {
    /// The verdict of an interval of a difference.
    pub fn of_interval(interval: Option<(f64, f64)>) -> Self {
        match interval {
            Some((lo, _)) if lo > 0.0 => Self::Above,
            Some((_, hi)) if hi < 0.0 => Self::Below,
            Some(_) => Self::NotEstablished,
            None => Self::NoData,
        }
    }

    /// The verdict of a test of "no effect": `Above` (an effect is detected) when p <= [`ALPHA`].
    pub fn of_test(p: Option<f64>) -> Self {
        match p {
            Some(p) if p <= ALPHA => Self::Above,
            Some(_) => Self::NotEstablished,
            None => Self::NoData,
        }
    }

    /// Whether the verdict is a decided one (above or below 0).
    pub fn established(self) -> bool {
        matches!(self, Self::Above | Self::Below)
    }

    /// A sentence on whether `a` lies above or below `b`.
    pub fn comparison(self, a: &str, b: &str) -> String {
        match self {
            Self::Above => format!("Established: {a} is larger than {b}."),
            Self::Below => format!("Established: {a} is smaller than {b}."),
            Self::NotEstablished => {
                format!("Not established: the interval includes 0, so {a} may equal {b}.")
            }
            Self::NoData => "No repetitions to resample.".into(),
        }
    }

    /// The word on a claim that the difference is positive, as the table of findings writes it.
    pub fn claim(self) -> &'static str {
        match self {
            Self::Above => "reproduced",
            Self::Below => "not reproduced",
            Self::NotEstablished | Self::NoData => "not established",
        }
    }

    /// The words on a test of "the metric depends on the gain".
    pub fn effect(self) -> &'static str {
        match self {
            Self::Above | Self::Below => "an effect is detected",
            Self::NotEstablished => "no effect detectable",
            Self::NoData => "too few repetitions to test",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_and_tests_give_their_verdicts() {
        assert_eq!(Verdict::of_interval(Some((0.1, 0.2))), Verdict::Above);
        assert_eq!(Verdict::of_interval(Some((-0.2, -0.1))), Verdict::Below);
        assert_eq!(
            Verdict::of_interval(Some((-0.1, 0.1))),
            Verdict::NotEstablished
        );
        assert_eq!(
            Verdict::of_interval(Some((0.0, 0.1))),
            Verdict::NotEstablished
        );
        assert_eq!(Verdict::of_interval(None), Verdict::NoData);
        assert_eq!(Verdict::of_test(Some(0.05)), Verdict::Above);
        assert_eq!(Verdict::of_test(Some(0.0501)), Verdict::NotEstablished);
        assert_eq!(
            Verdict::of_test(None).effect(),
            "too few repetitions to test"
        );
        assert_eq!(Verdict::Below.claim(), "not reproduced");
    }
}
