//! Ground-truth boxes from an instance buffer: the tight box around each object's visible pixels.

use std::collections::BTreeMap;

use crate::Instance;

/// An object's visible box in a frame, px (`xmax`, `ymax` exclusive: one past the last pixel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthBox {
    pub instance: Instance,
    pub xmin: f64,
    pub ymin: f64,
    pub xmax: f64,
    pub ymax: f64,
    /// Visible pixels of the object.
    pub pixels: usize,
    /// Whether the object touches the frame's border (it may continue outside the frame).
    pub truncated: bool,
}

/// Intersection over union of two boxes `[xmin, ymin, xmax, ymax]`: how labelled boxes and
/// detections are matched.
pub fn iou(a: [f64; 4], b: [f64; 4]) -> f64 {
    let w = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let h = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = w * h;
    let area = |r: [f64; 4]| (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0);
    let union = area(a) + area(b) - inter;
    if union > 0.0 { inter / union } else { 0.0 }
}

/// The boxes of every robot and distractor visible in `instances` (`width` x `height`,
/// row-major codes of [`Instance::code`]), ordered by instance.
pub fn boxes_from_instances(instances: &[u16], width: usize, height: usize) -> Vec<TruthBox> {
    let mut extents: BTreeMap<u16, (usize, usize, usize, usize, usize)> = BTreeMap::new();
    for (y, row) in instances.chunks_exact(width).take(height).enumerate() {
        // Objects cover runs of pixels along a row: one update per run.
        let mut x = 0;
        while x < width {
            let code = row[x];
            let run = row[x..].iter().take_while(|&&c| c == code).count();
            if code != 0 {
                let e = extents.entry(code).or_insert((x, y, x, y, 0));
                e.0 = e.0.min(x);
                e.1 = e.1.min(y);
                e.2 = e.2.max(x + run - 1);
                e.3 = e.3.max(y);
                e.4 += run;
            }
            x += run;
        }
    }
    extents
        .into_iter()
        .map(|(code, (x0, y0, x1, y1, pixels))| TruthBox {
            instance: Instance::from_code(code),
            xmin: x0 as f64,
            ymin: y0 as f64,
            xmax: (x1 + 1) as f64,
            ymax: (y1 + 1) as f64,
            pixels,
            truncated: x0 == 0 || y0 == 0 || x1 + 1 == width || y1 + 1 == height,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_are_tight_and_flag_the_border() {
        let (w, h) = (6, 4);
        let mut buffer = vec![0u16; w * h];
        buffer[w + 2] = 1;
        buffer[2 * w + 3] = 1;
        buffer[5] = 0x8001;
        let boxes = boxes_from_instances(&buffer, w, h);
        assert_eq!(boxes.len(), 2);
        assert_eq!(boxes[0].instance, Instance::Robot(0));
        assert_eq!(
            (boxes[0].xmin, boxes[0].ymin, boxes[0].xmax, boxes[0].ymax),
            (2.0, 1.0, 4.0, 3.0)
        );
        assert_eq!(boxes[0].pixels, 2);
        assert!(!boxes[0].truncated);
        assert_eq!(boxes[1].instance, Instance::Feet(1));
        assert!(boxes[1].truncated);
    }
}
