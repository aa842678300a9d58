//! How the report writes its numbers: one formatter for gains, shifts and intervals, one for
//! test p values, so that every table says the same figure the same way.

use crate::report::summary::Interval;

/// A gain or shift to three significant places ("-" when not finite).
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return "-".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let digits = (2 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
    let text = format!("{x:.digits$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// [`num`] with a leading "+" on positive values.
pub fn signed(x: f64) -> String {
    if x > 0.0 {
        format!("+{}", num(x))
    } else {
        num(x)
    }
}

/// An interval as `[lo, hi]`, each end by [`num`]; "-" without one.
pub fn bracket(interval: Interval) -> String {
    interval.map_or("-".into(), |(lo, hi)| format!("[{}, {}]", num(lo), num(hi)))
}

/// A test's p: two significant places, "< 0.001" below a thousandth (the permutation test's
/// smallest p is 0.0001).
pub fn p_value(p: f64) -> String {
    if !p.is_finite() {
        "-".into()
    } else if p < 1e-3 {
        "< 0.001".into()
    } else {
        let digits = (1 - p.log10().floor() as i32).clamp(2, 5) as usize;
        format!("{p:.digits$}")
    }
}

/// A share (0-1) as a percentage with one decimal.
pub fn percent(share: f64) -> String {
    if share.is_finite() {
        format!("{:.1} %", 100.0 * share)
    } else {
        "-".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_three_significant_places_and_p_two() {
        assert_eq!(num(2.7345), "2.73");
        assert_eq!(num(0.10412), "0.104");
        assert_eq!(num(-0.0339), "-0.0339");
        assert_eq!(num(f64::NAN), "-");
        assert_eq!(signed(0.131), "+0.131");
        assert_eq!(bracket(Some((0.066, 0.197))), "[0.066, 0.197]");
        assert_eq!(p_value(0.28), "0.28");
        assert_eq!(p_value(0.0123), "0.012");
        assert_eq!(p_value(0.0001), "< 0.001");
        assert_eq!(p_value(0.001), "0.0010");
        assert_eq!(p_value(1.0), "1.00");
        assert_eq!(percent(0.2512), "25.1 %");
    }
}
