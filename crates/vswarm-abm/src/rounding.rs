//! `f64::round` without the libm call it compiles to on the baseline x86-64 target (no SSE4.1):
//! the model rounds a few times per pair of agents.

/// `x.round()` (half away from zero), bit for bit, for every `x`.
pub fn round(x: f64) -> f64 {
    // From 2^52 on every f64 is a whole number (and NaN and infinities round to themselves).
    if x.is_nan() || x.abs() >= 4_503_599_627_370_496.0 {
        return x;
    }
    let magnitude = x.abs();
    let whole = magnitude as i64 as f64;
    let rounded = if magnitude - whole >= 0.5 {
        whole + 1.0
    } else {
        whole
    };
    rounded.copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equals_std_round_at_the_halves_and_the_edges() {
        let awkward = [
            0.0,
            -0.0,
            0.49999999999999994,
            -0.49999999999999994,
            0.5,
            -0.5,
            1.5,
            -2.5,
            4503599627370495.5,
            -4503599627370495.5,
            4503599627370496.0,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            -5e-324,
        ];
        for x in awkward {
            assert_eq!(round(x).to_bits(), x.round().to_bits(), "{x}");
        }
        assert!(round(f64::NAN).is_nan());
        let mut x: f64 = 1e-3;
        while x < 1e7 {
            for y in [
                x,
                x.next_up(),
                x.next_down(),
                x + 0.5,
                (x + 0.5).next_down(),
            ] {
                for y in [y, -y] {
                    assert_eq!(round(y).to_bits(), y.round().to_bits(), "{y}");
                }
            }
            x *= 1.0137;
        }
    }
}
