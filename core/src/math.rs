//! Scalars and vectors: one engine source for f32 (target) and f64 (host reference).
//!
//! Every transcendental goes through `libm`, never through the platform's libm or
//! nalgebra's trigonometry, so that an f32 run gives the same bits on x86-64 and on
//! Cortex-M (no fused multiply-add is ever requested; Rust does not contract).

use core::fmt::{Debug, Display};
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// 2-D vector (x horizontal, y up). nalgebra is used for arithmetic and dot products only.
pub type Vec2<R> = nalgebra::Vector2<R>;

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// Floating-point scalar of the engine: implemented for `f32` and `f64` only.
pub trait Real:
    sealed::Sealed
    + Send
    + Sync
    + nalgebra::Scalar
    + nalgebra::ClosedAddAssign
    + nalgebra::ClosedSubAssign
    + nalgebra::ClosedMulAssign
    + nalgebra::ClosedDivAssign
    + num_traits::Zero
    + num_traits::One
    + Copy
    + Default
    + PartialOrd
    + Debug
    + Display
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + bytemuck::Pod
    + serde::Serialize
    + serde::de::DeserializeOwned
    + Send
    + Sync
    + 'static
{
    /// 0
    const ZERO: Self;
    /// 1
    const ONE: Self;
    /// 2
    const TWO: Self;
    /// 1/2
    const HALF: Self;
    /// π
    const PI: Self;
    /// 4/3 rounded from f64, the value of `lit(4.0 / 3.0)` (a sphere's volume factor), as a
    /// constant: on a target without a double-precision FPU, `lit` in a hot loop is a
    /// software f64 → f32 conversion.
    const FOUR_THIRDS: Self;
    /// 2/5 rounded from f64, the value of `lit(0.4)` (a solid sphere's inertia factor).
    const TWO_FIFTHS: Self;
    /// Largest finite value.
    const MAX: Self;
    /// Machine epsilon.
    const EPSILON: Self;
    /// Short name, `"f32"` or `"f64"`.
    const NAME: &'static str;

    /// Conversion from f64 (rounded to nearest for f32).
    fn from_f64(x: f64) -> Self;
    /// Widening (exact) conversion to f64.
    fn to_f64(self) -> f64;
    /// Conversion from an integer count.
    fn from_u32(x: u32) -> Self;
    /// Correctly rounded square root.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Four-quadrant arctangent of `self / x`.
    fn atan2(self, x: Self) -> Self;
    /// Arctangent.
    fn atan(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// Exponential.
    fn exp(self) -> Self;
    /// `self` raised to `p`.
    fn powf(self, p: Self) -> Self;
    /// Largest integer not above `self`.
    fn floor(self) -> Self;
    /// True unless NaN or infinite.
    fn is_finite(self) -> bool;
    /// Raw bits widened to u64 (for digests).
    fn bits(self) -> u64;
    /// Saturating conversion to u32 (negative and NaN give 0), without going through f64
    /// (f64 is soft-float on the Cortex-M4F).
    fn to_u32_sat(self) -> u32;

    /// Smaller of two values (NaN-agnostic: returns `other` if `self` is NaN).
    #[inline]
    fn min(self, other: Self) -> Self {
        if self < other { self } else { other }
    }
    /// Larger of two values.
    #[inline]
    fn max(self, other: Self) -> Self {
        if self > other { self } else { other }
    }
    /// Square.
    #[inline]
    fn sq(self) -> Self {
        self * self
    }
    /// Clamp into `[lo, hi]`.
    #[inline]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        self.max(lo).min(hi)
    }
    /// Sign (+1 for positive or zero, -1 for negative).
    #[inline]
    fn signum_or_one(self) -> Self {
        if self < Self::ZERO {
            -Self::ONE
        } else {
            Self::ONE
        }
    }
}

macro_rules! impl_real {
    ($t:ty, $name:literal, $sqrt:path, $sin:path, $cos:path, $atan2:path, $atan:path, $ln:path,
     $exp:path, $pow:path, $floor:path, $fabs:path) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const TWO: Self = 2.0;
            const HALF: Self = 0.5;
            const PI: Self = core::f64::consts::PI as $t;
            const FOUR_THIRDS: Self = (4.0f64 / 3.0) as $t;
            const TWO_FIFTHS: Self = 0.4f64 as $t;
            const MAX: Self = <$t>::MAX;
            const EPSILON: Self = <$t>::EPSILON;
            const NAME: &'static str = $name;
            #[inline]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn from_u32(x: u32) -> Self {
                x as $t
            }
            #[inline]
            fn sqrt(self) -> Self {
                $sqrt(self)
            }
            #[inline]
            fn abs(self) -> Self {
                $fabs(self)
            }
            #[inline]
            fn sin(self) -> Self {
                $sin(self)
            }
            #[inline]
            fn cos(self) -> Self {
                $cos(self)
            }
            #[inline]
            fn atan2(self, x: Self) -> Self {
                $atan2(self, x)
            }
            #[inline]
            fn atan(self) -> Self {
                $atan(self)
            }
            #[inline]
            fn ln(self) -> Self {
                $ln(self)
            }
            #[inline]
            fn exp(self) -> Self {
                $exp(self)
            }
            #[inline]
            fn powf(self, p: Self) -> Self {
                $pow(self, p)
            }
            #[inline]
            fn floor(self) -> Self {
                $floor(self)
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline]
            fn bits(self) -> u64 {
                self.to_bits() as u64
            }
            #[inline]
            fn to_u32_sat(self) -> u32 {
                self as u32
            }
        }
    };
}

impl_real!(
    f32,
    "f32",
    libm::sqrtf,
    libm::sinf,
    libm::cosf,
    libm::atan2f,
    libm::atanf,
    libm::logf,
    libm::expf,
    libm::powf,
    libm::floorf,
    libm::fabsf
);
impl_real!(
    f64,
    "f64",
    libm::sqrt,
    libm::sin,
    libm::cos,
    libm::atan2,
    libm::atan,
    libm::log,
    libm::exp,
    libm::pow,
    libm::floor,
    libm::fabs
);

/// Shorthand: a scalar of type `R` from an f64 literal.
#[inline]
pub fn lit<R: Real>(x: f64) -> R {
    R::from_f64(x)
}

/// z-component of the 2-D cross product a × b.
#[inline]
pub fn cross<R: Real>(a: &Vec2<R>, b: &Vec2<R>) -> R {
    a.x * b.y - a.y * b.x
}

/// ω ẑ × r: the velocity of a point at lever arm `r` on a body spinning at ω about z.
#[inline]
pub fn spin_velocity<R: Real>(omega: R, r: &Vec2<R>) -> Vec2<R> {
    Vec2::new(-omega * r.y, omega * r.x)
}

/// Unit tangent t = ẑ × n (n rotated +90°).
#[inline]
pub fn perp<R: Real>(n: &Vec2<R>) -> Vec2<R> {
    Vec2::new(-n.y, n.x)
}

/// Euclidean length through the engine's sqrt.
#[inline]
pub fn norm<R: Real>(v: &Vec2<R>) -> R {
    (v.x * v.x + v.y * v.y).sqrt()
}

/// FNV-1a digest over a stream of 64-bit words (bit-identity checks across targets).
#[derive(Clone, Copy, Debug)]
pub struct Digest(pub u64);

impl Default for Digest {
    fn default() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
}

impl Digest {
    /// Feed one word, byte by byte, little-endian.
    pub fn push(&mut self, word: u64) {
        for b in word.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    /// Feed a scalar's bits.
    pub fn push_real<R: Real>(&mut self, x: R) {
        self.push(x.bits());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn libm_paths_agree_with_std_on_exact_ops() {
        assert_eq!(<f32 as Real>::sqrt(2.0), 2.0f32.sqrt());
        assert_eq!(<f64 as Real>::sqrt(2.0), 2.0f64.sqrt());
        assert_eq!(cross(&Vec2::new(1.0f64, 0.0), &Vec2::new(0.0, 1.0)), 1.0);
        let v = spin_velocity(2.0f64, &Vec2::new(1.0, 0.0));
        assert_eq!((v.x, v.y), (0.0, 2.0));
    }

    #[test]
    fn constants_are_the_literals_they_replace() {
        fn check<R: Real>() {
            assert_eq!(R::FOUR_THIRDS.to_f64(), lit::<R>(4.0 / 3.0).to_f64());
            assert_eq!(R::TWO_FIFTHS.to_f64(), lit::<R>(0.4).to_f64());
        }
        check::<f32>();
        check::<f64>();
    }
}
