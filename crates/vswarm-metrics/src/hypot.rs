//! The Euclidean length `sqrt(x^2 + y^2)` by Borges' corrected algorithm ("An Improved Algorithm
//! for hypot(a, b)", arXiv:1904.09481, 2019, the correction without fused multiply-adds), which is
//! also what the GNU C library computes from version 2.35 on: the same value, bit for bit, here
//! with no call into the platform's libm, so that distances do not depend on it, and in a loop
//! over many pairs that the compiler vectorises.

/// Below this the squares could underflow: both inputs are scaled up first.
const TINY: f64 = f64::from_bits(0x2340_0000_0000_0000); // 2^-459
/// Above this the squares could overflow: both inputs are scaled down first.
const LARGE: f64 = f64::from_bits(0x5fe0_0000_0000_0000); // 2^511
/// The scale of both cases.
const SCALE: f64 = f64::from_bits(0x1a70_0000_0000_0000); // 2^-600
/// A smaller input below this fraction of the larger changes nothing but the rounding.
const EPS: f64 = f64::from_bits(0x3c90_0000_0000_0000); // 2^-54

/// The length of `(x, y)`, correctly rounded in all but rare cases (about 0.79 ulp at worst).
#[inline(always)]
pub fn hypot(x: f64, y: f64) -> f64 {
    if !x.is_finite() || !y.is_finite() {
        return if x.is_infinite() || y.is_infinite() {
            f64::INFINITY
        } else {
            x + y
        };
    }
    let (x, y) = (x.abs(), y.abs());
    let (large, small) = if x < y { (y, x) } else { (x, y) };
    if large > LARGE {
        if small <= large * EPS {
            return large + small;
        }
        return corrected(large * SCALE, small * SCALE) / SCALE;
    }
    if small < TINY {
        if large >= small / EPS {
            return large + small;
        }
        return corrected(large / SCALE, small / SCALE) * SCALE;
    }
    if small <= large * EPS {
        return large + small;
    }
    corrected(large, small)
}

/// `sqrt(a^2 + b^2)` for `a >= b >= 0` whose squares neither overflow nor underflow, with
/// Borges' one-step correction of the rounded square root.
#[inline(always)]
fn corrected(a: f64, b: f64) -> f64 {
    let h = (a * a + b * b).sqrt();
    let (t1, t2) = if h <= 2.0 * b {
        let delta = h - b;
        (a * (2.0 * delta - a), (delta - 2.0 * (a - b)) * delta)
    } else {
        let delta = h - a;
        (
            2.0 * delta * (a - 2.0 * b),
            (4.0 * delta - b) * b + delta * delta,
        )
    };
    h - (t1 + t2) / (2.0 * h)
}

/// `out[k] = hypot(dx[k], dy[k])` for slices of one length.
///
/// The common case (finite inputs of moderate size) is computed without branches, lane by lane,
/// which the compiler turns into vector instructions (wider ones where the processor has AVX2:
/// the same operations in the same order, so the same bits); any element outside it is computed
/// again by [`hypot`].
pub fn hypot_into(dx: &[f64], dy: &[f64], out: &mut [f64]) {
    assert!(dx.len() == dy.len() && dy.len() == out.len());
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2, checked just above.
        return unsafe { hypot_into_avx2(dx, dy, out) };
    }
    hypot_lanes(dx, dy, out);
}

/// [`hypot_lanes`] compiled for AVX2 (and not for fused multiply-adds, which would round
/// differently).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn hypot_into_avx2(dx: &[f64], dy: &[f64], out: &mut [f64]) {
    hypot_lanes(dx, dy, out);
}

#[inline(always)]
fn hypot_lanes(dx: &[f64], dy: &[f64], out: &mut [f64]) {
    let mut unusual = false;
    for ((&x, &y), o) in dx.iter().zip(dy).zip(out.iter_mut()) {
        let (x, y) = (x.abs(), y.abs());
        let large = if x < y { y } else { x };
        let small = if x < y { x } else { y };
        // Both branches of the correction are worked and one kept, which vectorises.
        let h = (large * large + small * small).sqrt();
        let near = h - small;
        let t_near = large * (2.0 * near - large) + (near - 2.0 * (large - small)) * near;
        let far = h - large;
        let t_far = 2.0 * far * (large - 2.0 * small) + ((4.0 * far - small) * small + far * far);
        let t = if h <= 2.0 * small { t_near } else { t_far };
        let value = h - t / (2.0 * h);
        *o = if small <= large * EPS {
            large + small
        } else {
            value
        };
        unusual |= !(large <= LARGE && small >= TINY);
    }
    if unusual {
        for ((&x, &y), o) in dx.iter().zip(dy).zip(out.iter_mut()) {
            *o = hypot(x, y);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A xorshift stream of f64 bit patterns and of scaled uniform values.
    struct Stream(u64);

    impl Stream {
        fn bits(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }

        fn uniform(&mut self, scale: f64) -> f64 {
            ((self.bits() >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * scale
        }
    }

    /// Special and boundary values, with both signs.
    fn specials() -> Vec<f64> {
        let base = [
            0.0,
            f64::MIN_POSITIVE,
            f64::from_bits(1),
            TINY,
            TINY * 0.5,
            LARGE,
            LARGE * 2.0,
            f64::MAX,
            1.0,
            EPS,
            f64::INFINITY,
            f64::NAN,
            3.0,
            4.0,
        ];
        base.iter().flat_map(|&v| [v, -v]).collect()
    }

    /// Where the platform's libm is the GNU C library's (2.35 and later, the version that moved
    /// to this algorithm), it gives the same bits; `f64::hypot` calls it.
    #[test]
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    fn the_same_bits_as_the_c_library() {
        let same = |x: f64, y: f64| {
            let (ours, libm) = (hypot(x, y), x.hypot(y));
            ours.to_bits() == libm.to_bits() || (ours.is_nan() && libm.is_nan())
        };
        let specials = specials();
        for &x in &specials {
            for &y in &specials {
                assert!(
                    same(x, y),
                    "hypot({x:e}, {y:e}): {} vs {}",
                    hypot(x, y),
                    x.hypot(y)
                );
            }
        }
        let mut stream = Stream(0x9e37_79b9_7f4a_7c15);
        for _ in 0..2_000_000 {
            // Arena-sized displacements, and any finite bit patterns.
            let (x, y) = (stream.uniform(120.0), stream.uniform(80.0));
            assert!(same(x, y), "hypot({x:e}, {y:e})");
            let (x, y) = (f64::from_bits(stream.bits()), f64::from_bits(stream.bits()));
            assert!(same(x, y), "hypot({x:e}, {y:e})");
            let x = stream.uniform(2.0);
            let y = x * (1.0 + stream.uniform(1e-6));
            assert!(same(x, y), "hypot({x:e}, {y:e})");
        }
    }

    #[test]
    fn a_row_gives_what_each_pair_gives() {
        let mut stream = Stream(0x2545_f491_4f6c_dd1d);
        let specials = specials();
        for len in [0usize, 1, 2, 3, 7, 64, 1001] {
            for unusual in [false, true] {
                let mut dx: Vec<f64> = (0..len).map(|_| stream.uniform(100.0)).collect();
                let mut dy: Vec<f64> = (0..len).map(|_| stream.uniform(60.0)).collect();
                if len > 0 {
                    dy[len / 2] = 0.0;
                    dx[0] = dy[0];
                }
                if unusual && len > 0 {
                    let k = (stream.bits() as usize) % len;
                    dx[k] = specials[(stream.bits() as usize) % specials.len()];
                }
                let mut out = vec![0.0; len];
                hypot_into(&dx, &dy, &mut out);
                let mut portable = vec![0.0; len];
                hypot_lanes(&dx, &dy, &mut portable);
                assert_eq!(
                    out.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    portable.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                );
                for k in 0..len {
                    let want = hypot(dx[k], dy[k]);
                    assert!(
                        out[k].to_bits() == want.to_bits() || (out[k].is_nan() && want.is_nan()),
                        "({}, {}): {} vs {want}",
                        dx[k],
                        dy[k],
                        out[k]
                    );
                }
            }
        }
    }

    #[test]
    fn known_lengths() {
        assert_eq!(hypot(3.0, 4.0), 5.0);
        assert_eq!(hypot(-5.0, 12.0), 13.0);
        assert_eq!(hypot(0.0, -0.0), 0.0);
        assert_eq!(hypot(f64::NAN, f64::INFINITY), f64::INFINITY);
        assert!(hypot(f64::NAN, 1.0).is_nan());
        assert_eq!(hypot(f64::MAX, f64::MAX), f64::INFINITY);
        assert_eq!(hypot(1e300, 1e300), 1e300 * 2f64.sqrt());
    }
}
