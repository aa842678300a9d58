//! The reference files' tolerances.

/// Real values agree when `|a - b| <= max(1e-9 max(|a|, |b|), 1e-12)`.
pub fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= (1e-9 * a.abs().max(b.abs())).max(1e-12)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closeness_is_relative_with_an_absolute_floor() {
        assert!(close(1.0, 1.0 + 1e-10));
        assert!(!close(1.0, 1.0 + 1e-8));
        assert!(close(0.0, 1e-13));
        assert!(!close(0.0, 1e-11));
    }
}
