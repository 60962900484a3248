//! sin and cos together for the moderate arguments of the event search and the
//! step maps (|x| ≤ 2¹⁶ rad): Cody–Waite reduction by π/2 in three 33-bit
//! parts and fdlibm's minimax kernels on [−π/4, π/4], inlined, with no libm
//! call. Larger or non-finite arguments go to the standard library. Absolute
//! error ≲ 2 ulp of 1 (checked against `f64::sin_cos`).

#![allow(clippy::excessive_precision)] // fdlibm's constants, as published

/// Largest |x| of the fast path: the quadrant j ≤ 2¹⁶·2/π < 2²⁰ keeps
/// j·(a 33-bit part of π/2) exact.
const FAST_MAX: f64 = 65536.0;
/// 1.5·2⁵²: adding and subtracting it rounds |y| < 2⁵¹ to an integer.
const ROUND: f64 = 6_755_399_441_055_744.0;
/// The sign bit of an f64.
const SIGN: u64 = 1 << 63;

// π/2 = P1 + P2 + P3 + O(1e-31): fdlibm's pio2_1, pio2_2, pio2_3 (33 bits each).
const P1: f64 = 1.570_796_326_734_125_614_17e+00;
const P2: f64 = 6.077_100_506_303_965_976_60e-11;
const P3: f64 = 2.022_266_248_711_166_455_80e-21;

// fdlibm __kernel_sin and __kernel_cos coefficients.
const S1: f64 = -1.666_666_666_666_663_243_48e-01;
const S2: f64 = 8.333_333_333_322_489_461_24e-03;
const S3: f64 = -1.984_126_982_985_794_931_34e-04;
const S4: f64 = 2.755_731_370_707_006_767_89e-06;
const S5: f64 = -2.505_076_025_340_686_341_95e-08;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
const C1: f64 = 4.166_666_666_666_660_190_37e-02;
const C2: f64 = -1.388_888_888_887_410_957_49e-03;
const C3: f64 = 2.480_158_728_947_672_941_78e-05;
const C4: f64 = -2.755_731_435_139_066_330_35e-07;
const C5: f64 = 2.087_572_321_298_174_827_90e-09;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// (sin x, cos x).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= FAST_MAX {
        reduced(x)
    } else {
        x.sin_cos()
    }
}

/// |x| within the range of [`reduced`].
#[inline(always)]
pub fn in_fast_range(x: f64) -> bool {
    x.abs() <= FAST_MAX
}

/// (sin x, cos x) for |x| ≤ [`FAST_MAX`] (outside it, or NaN, the result is wrong: check with [`in_fast_range`]).
#[inline(always)]
pub fn reduced(x: f64) -> (f64, f64) {
    // Nearest integer by the 1.5·2⁵² shift (ties to even), without a libm call.
    let shifted = x * std::f64::consts::FRAC_2_PI + ROUND;
    let j = shifted - ROUND;
    let r = ((x - j * P1) - j * P2) - j * P3;
    let z = r * r;
    let s = r + z * r * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let q = z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + q);
    // Quadrant j mod 4: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s), selected
    // with bit masks so that a loop over many arguments vectorises. The shifted
    // sum holds 2⁵¹ + j in its mantissa, so its low bits are j mod 4.
    let k = shifted.to_bits();
    let swap = (k & 1).wrapping_neg();
    let flip = (k & 2) << 62;
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sn = (sb & !swap) | (cb & swap);
    let cs = (cb & !swap) | ((sb ^ SIGN) & swap);
    (f64::from_bits(sn ^ flip), f64::from_bits(cs ^ flip))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_standard_library() {
        // A fixed pseudo-random sweep over the fast range, multiples of π/2 and the edges.
        let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut worst: f64 = 0.0;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        };
        for _ in 0..200_000 {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
            check((2.0 * u - 1.0) * FAST_MAX);
            check((2.0 * u - 1.0) * 10.0);
        }
        for j in -2000..2000 {
            let x = f64::from(j) * std::f64::consts::FRAC_PI_2;
            for d in [-1e-9, 0.0, 1e-9] {
                check(x + d);
            }
        }
        for x in [0.0, -0.0, FAST_MAX, -FAST_MAX, 1e-300, std::f64::consts::FRAC_PI_4] {
            check(x);
        }
        assert!(worst <= 4.5e-16, "worst absolute error {worst:e}");
        let (s, c) = sin_cos(1e9);
        assert_eq!((s, c), 1e9f64.sin_cos());
        assert!(sin_cos(f64::NAN).0.is_nan());
    }
}
