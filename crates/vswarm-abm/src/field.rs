//! A binary visual field stored one bit per sample, so that drawing a blob sets whole words and the
//! terms cost the set samples instead of the whole retina.

use vswarm_controller::vision::{Axis, VisualTerms};

use crate::retina::Blob;

/// The samples of a circular retina that see another agent.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BitField {
    words: Vec<u64>,
    len: usize,
}

impl BitField {
    /// An empty field of `len` samples.
    pub fn new(len: usize) -> Self {
        Self {
            words: vec![0; len.div_ceil(64)],
            len,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the field has no samples.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Unsets every sample.
    pub fn clear(&mut self) {
        self.words.fill(0);
    }

    /// Whether sample `i` is set.
    pub fn get(&self, i: usize) -> bool {
        self.words[i / 64] >> (i % 64) & 1 == 1
    }

    /// Sets the samples of `blob`, wrapping past the last sample.
    pub fn draw(&mut self, blob: Blob) {
        let end = blob.first + blob.samples;
        if end <= self.len {
            self.set_span(blob.first, end);
        } else {
            self.set_span(blob.first, self.len);
            self.set_span(0, end - self.len);
        }
    }

    /// Sets samples `start..end`.
    fn set_span(&mut self, start: usize, end: usize) {
        let mut i = start;
        while i < end {
            let (word, bit) = (i / 64, i % 64);
            let count = (64 - bit).min(end - i);
            let ones = if count == 64 {
                u64::MAX
            } else {
                ((1u64 << count) - 1) << bit
            };
            self.words[word] |= ones;
            i += count;
        }
    }

    /// The field as one flag per sample.
    pub fn to_bools(&self, out: &mut Vec<bool>) {
        out.clear();
        out.extend((0..self.len).map(|i| self.get(i)));
    }

    /// The set samples in increasing order.
    pub fn set_samples(&self) -> impl Iterator<Item = usize> + '_ {
        ones(self.words.iter().copied())
    }

    /// The samples `i` whose successor (circularly) differs, in increasing order: the forward edges.
    pub fn forward_edges(&self) -> impl Iterator<Item = usize> + '_ {
        let last_word = self.words.len().saturating_sub(1);
        let last_bit = (self.len + 63) % 64;
        let first_sample = self.words.first().map_or(0, |w| w & 1);
        ones((0..self.words.len()).map(move |k| {
            let word = self.words[k];
            let mut successors = word >> 1;
            if k < last_word {
                successors |= self.words[k + 1] << 63;
            } else {
                successors |= first_sample << last_bit;
            }
            let edges = word ^ successors;
            if k == last_word && last_bit < 63 {
                edges & ((1u64 << (last_bit + 1)) - 1)
            } else {
                edges
            }
        }))
    }

    /// The vision terms of the field on `axis` (forward edges), bit for bit those of
    /// [`VisualTerms::of`] on the same field.
    pub fn terms(&self, axis: &Axis) -> VisualTerms {
        VisualTerms::from_samples(axis, self.set_samples(), self.forward_edges())
    }
}

/// The indices of the set bits of consecutive 64-bit words, in increasing order.
fn ones(words: impl Iterator<Item = u64>) -> impl Iterator<Item = usize> {
    words.enumerate().flat_map(|(k, mut word)| {
        std::iter::from_fn(move || {
            (word != 0).then(|| {
                let bit = word.trailing_zeros() as usize;
                word &= word - 1;
                64 * k + bit
            })
        })
    })
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use vswarm_controller::vision::EdgeRule;

    use super::*;

    fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        }
    }

    #[test]
    fn blobs_set_the_samples_they_cover_and_wrap() {
        for len in [1usize, 7, 63, 64, 65, 128, 320, 427] {
            let mut next = xorshift(len as u64 + 1);
            for _ in 0..50 {
                let mut bits = BitField::new(len);
                let mut flags = vec![false; len];
                for _ in 0..(next() % 6) {
                    let blob = Blob {
                        first: (next() as usize) % len,
                        samples: 1 + (next() as usize) % len,
                    };
                    bits.draw(blob);
                    for k in 0..blob.samples {
                        flags[(blob.first + k) % len] = true;
                    }
                }
                let mut seen = Vec::new();
                bits.to_bools(&mut seen);
                assert_eq!(seen, flags, "len {len}");
                let set: Vec<usize> = bits.set_samples().collect();
                assert_eq!(set, (0..len).filter(|&i| flags[i]).collect::<Vec<_>>());
                let edges: Vec<usize> = bits.forward_edges().collect();
                let want: Vec<usize> = (0..len)
                    .filter(|&i| flags[i] != flags[(i + 1) % len])
                    .collect();
                assert_eq!(edges, want, "len {len}");
                let axis = Axis::linspace(-PI, PI, len);
                let (fast, scan) = (
                    bits.terms(&axis),
                    VisualTerms::of(&axis, &flags, EdgeRule::Forward),
                );
                assert_eq!(
                    [fast.mass_cos, fast.mass_sin, fast.edges_cos, fast.edges_sin]
                        .map(f64::to_bits),
                    [scan.mass_cos, scan.mass_sin, scan.edges_cos, scan.edges_sin]
                        .map(f64::to_bits)
                );
            }
        }
    }

    #[test]
    fn a_cleared_field_is_empty() {
        let mut bits = BitField::new(100);
        bits.draw(Blob {
            first: 90,
            samples: 20,
        });
        assert!(bits.get(95) && bits.get(5) && !bits.get(10));
        bits.clear();
        assert_eq!(bits.set_samples().count(), 0);
        assert_eq!(bits.forward_edges().count(), 0);
    }
}
