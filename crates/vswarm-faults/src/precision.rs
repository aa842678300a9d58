//! The precision at which status quantities are recorded, shared by the recorder and the fault
//! monitor so that a run and its recording see the same numbers.

fn round_to(x: f64, scale: f64) -> f64 {
    (x * scale).round() / scale
}

/// A speed in m/s as recorded: mm/s to 0.001 mm/s.
pub fn speed_mm_s(m_s: f64) -> f64 {
    round_to(m_s * 1000.0, 1e3)
}

/// A controller value (v, dv, dpsi) as recorded: to 1e-6.
pub fn controller_value(x: f64) -> f64 {
    round_to(x, 1e6)
}

/// A position in m as recorded: to the micrometre.
pub fn position_m(x: f64) -> f64 {
    round_to(x, 1e6)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_twice_changes_nothing() {
        for x in [0.123_456_789, -1.0e-4, 2.718_281_9, 8.999_999_5, 0.0] {
            assert_eq!(speed_mm_s(speed_mm_s(x) / 1000.0), speed_mm_s(x), "{x}");
            assert_eq!(controller_value(controller_value(x)), controller_value(x));
            assert_eq!(position_m(position_m(x)), position_m(x));
        }
        assert_eq!(speed_mm_s(0.012_345_67), 12.346);
        assert!(controller_value(f64::NAN).is_nan());
    }
}
