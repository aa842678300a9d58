//! The reference files' tolerances.

/// Real values agree when `|a - b| <= max(1e-9 max(|a|, |b|), 1e-12)`.
pub fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= (1e-9 * a.abs().max(b.abs())).max(1e-12)
}

/// A field as half-open runs `[start, end)` of set samples, ascending.
pub fn runs(field: &[bool]) -> Vec<[usize; 2]> {
    let mut runs = Vec::new();
    let mut start = None;
    for (i, &set) in field.iter().enumerate() {
        match (set, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                runs.push([s, i]);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push([s, field.len()]);
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_are_half_open() {
        assert_eq!(runs(&[true, true, false, true]), vec![[0, 2], [3, 4]]);
        assert!(runs(&[false; 3]).is_empty());
    }

    #[test]
    fn closeness_is_relative_with_an_absolute_floor() {
        assert!(close(1.0, 1.0 + 1e-10));
        assert!(!close(1.0, 1.0 + 1e-8));
        assert!(close(0.0, 1e-13));
        assert!(!close(0.0, 1e-11));
    }
}
