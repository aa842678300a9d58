//! Matching detections to true boxes by intersection over union.

pub use vswarm_render::iou;

/// A detection paired with a true box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Match {
    pub detection: usize,
    pub truth: usize,
    pub iou: f64,
}

/// Greedy matching, best score first: each detection takes the unmatched true box it overlaps
/// most, if that overlap reaches `threshold` (COCO's rule). `detections` are (box, score).
pub fn match_boxes(
    detections: &[([f64; 4], f64)],
    truth: &[[f64; 4]],
    threshold: f64,
) -> Vec<Match> {
    let mut order: Vec<usize> = (0..detections.len()).collect();
    order.sort_by(|&a, &b| detections[b].1.total_cmp(&detections[a].1).then(a.cmp(&b)));
    let mut taken = vec![false; truth.len()];
    let mut matches = Vec::new();
    for d in order {
        let best = (0..truth.len())
            .filter(|&t| !taken[t])
            .map(|t| (t, iou(detections[d].0, truth[t])))
            .filter(|&(_, o)| o >= threshold)
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
        if let Some((t, o)) = best {
            taken[t] = true;
            matches.push(Match {
                detection: d,
                truth: t,
                iou: o,
            });
        }
    }
    matches
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iou_of_known_overlaps() {
        assert_eq!(iou([0.0, 0.0, 2.0, 2.0], [1.0, 0.0, 3.0, 2.0]), 1.0 / 3.0);
        assert_eq!(iou([0.0, 0.0, 1.0, 1.0], [2.0, 2.0, 3.0, 3.0]), 0.0);
        assert_eq!(iou([0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 1.0, 1.0]), 1.0);
    }

    #[test]
    fn the_better_scored_detection_takes_the_box() {
        let truth = [[0.0, 0.0, 10.0, 10.0]];
        let detections = [([0.0, 0.0, 10.0, 9.0], 0.4), ([1.0, 0.0, 10.0, 10.0], 0.9)];
        let m = match_boxes(&detections, &truth, 0.5);
        assert_eq!(m.len(), 1);
        assert_eq!(m[0].detection, 1);
        assert!((m[0].iou - 0.9).abs() < 1e-12);
        assert!(match_boxes(&[([20.0, 0.0, 30.0, 10.0], 0.9)], &truth, 0.5).is_empty());
    }
}
