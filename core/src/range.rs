//! Physical ranges of the scenario's quantities (docs/DESIGN.md §2.8).
//!
//! Each quantity states its range once, as a [`Range`] beside the parameter it bounds
//! (`material::FRICTION`, `rover::TORQUER_SPEED`, `hop::MAX_TIME`, …). [`Range::check`]
//! refuses a value outside it with a [`RangeError`] that names the quantity, prints its
//! range and the value. The ranges are those of this mission — a 5 cm, 1 kg rover on
//! regolith-like sand at g from 10⁻⁶ to 10 m/s² — and are narrower than what the engine
//! can integrate (the rules of [`crate::World::configure`], which theory tests use with
//! μ = 0 or e = 1). Hosts and presets check a scenario against them before any work
//! ([`crate::hop::check_scenario`]); the hop procedure itself refuses run limits outside
//! theirs, so no hop runs without end.
//!
//! A value is inside a range when it is finite, not a subnormal (zero, or at least
//! `f32::MIN_POSITIVE` in magnitude: the target computes in f32) and between the bounds,
//! each bound inclusive or exclusive as stated.

use core::fmt;

/// The physical range of one quantity: name, unit, bounds and whether each bound belongs
/// to the range. An upper bound of `f64::INFINITY` leaves the range open above.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Range {
    /// The quantity, as messages name it (`"sand friction μ"`).
    pub name: &'static str,
    /// Its unit (`"m/s²"`), empty for a dimensionless quantity.
    pub unit: &'static str,
    /// Lower bound.
    pub low: f64,
    /// The lower bound belongs to the range.
    pub low_inclusive: bool,
    /// Upper bound.
    pub high: f64,
    /// The upper bound belongs to the range.
    pub high_inclusive: bool,
}

impl Range {
    /// `[low, high]`.
    pub const fn closed(name: &'static str, unit: &'static str, low: f64, high: f64) -> Self {
        Range {
            name,
            unit,
            low,
            low_inclusive: true,
            high,
            high_inclusive: true,
        }
    }

    /// `(low, high]`.
    pub const fn open_low(name: &'static str, unit: &'static str, low: f64, high: f64) -> Self {
        Range {
            low_inclusive: false,
            ..Self::closed(name, unit, low, high)
        }
    }

    /// `[low, high)`.
    pub const fn open_high(name: &'static str, unit: &'static str, low: f64, high: f64) -> Self {
        Range {
            high_inclusive: false,
            ..Self::closed(name, unit, low, high)
        }
    }

    /// True if `v` lies in the range (finite, not subnormal, within the bounds).
    pub fn contains(&self, v: f64) -> bool {
        let normal = v == 0.0 || libm::fabs(v) >= f64::from(f32::MIN_POSITIVE);
        let above = if self.low_inclusive {
            v >= self.low
        } else {
            v > self.low
        };
        let below = if self.high_inclusive {
            v <= self.high
        } else {
            v < self.high
        };
        v.is_finite() && normal && above && below
    }

    /// `v` if it lies in the range.
    ///
    /// # Errors
    /// A [`RangeError`] naming this quantity and the value.
    pub fn check(&'static self, v: f64) -> Result<f64, RangeError> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(RangeError {
                range: self,
                value: v,
            })
        }
    }

    /// The bounds as text, e.g. `[0.01, 2]` or `(0, 60] s` (the unit included).
    pub fn bounds(&self) -> Bounds<'_> {
        Bounds(self)
    }
}

/// Display of a range's bounds and unit ([`Range::bounds`]).
#[derive(Debug, Clone, Copy)]
pub struct Bounds<'a>(&'a Range);

impl fmt::Display for Bounds<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = self.0;
        f.write_str(if r.low_inclusive { "[" } else { "(" })?;
        Num(r.low).fmt(f)?;
        f.write_str(", ")?;
        Num(r.high).fmt(f)?;
        f.write_str(if r.high_inclusive && r.high.is_finite() {
            "]"
        } else {
            ")"
        })?;
        if !r.unit.is_empty() {
            write!(f, " {}", r.unit)?;
        }
        Ok(())
    }
}

/// A number as messages print it: plain between 10⁻³ and 10⁶, else in exponent form
/// (`1e300`, `5e-324`), so that no message carries hundreds of digits; a number whose
/// shortest form has more than 10 digits (a computed one) is rounded to 5.
#[derive(Debug, Clone, Copy)]
pub struct Num(pub f64);

/// Counts the digits a value's shortest form writes.
struct Digits(usize);

impl fmt::Write for Digits {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.0 += s.bytes().filter(u8::is_ascii_digit).count();
        Ok(())
    }
}

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let m = libm::fabs(v);
        if v.is_infinite() {
            return f.write_str(if v > 0.0 { "∞" } else { "-∞" });
        }
        if v.is_nan() || m == 0.0 {
            return write!(f, "{v}");
        }
        let plain = (1.0e-3..1.0e6).contains(&m);
        let mut digits = Digits(0);
        if plain {
            fmt::write(&mut digits, format_args!("{v}"))?;
        } else {
            fmt::write(&mut digits, format_args!("{v:e}"))?;
        }
        // Leading zeros of a plain number below 1 and an exponent's digits count too;
        // 10 leaves room for them.
        match (plain, digits.0 > 10) {
            (true, false) => write!(f, "{v}"),
            (false, false) => write!(f, "{v:e}"),
            (_, true) => write!(f, "{v:.4e}"),
        }
    }
}

/// A value outside its quantity's physical range.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RangeError {
    /// The quantity and its range.
    pub range: &'static Range,
    /// The value refused.
    pub value: f64,
}

impl fmt::Display for RangeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} must lie in {}, got {}",
            self.range.name,
            self.range.bounds(),
            Num(self.value)
        )?;
        if self.value != 0.0 && self.value.is_finite() && !self.value.is_normal() {
            f.write_str(" (a subnormal number)")?;
        } else if self.value != 0.0
            && self.value.is_finite()
            && libm::fabs(self.value) < f64::from(f32::MIN_POSITIVE)
        {
            f.write_str(" (below the smallest normal f32)")?;
        }
        Ok(())
    }
}

impl core::error::Error for RangeError {}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::ToString;

    static CLOSED: Range = Range::closed("closed q", "m", 0.01, 2.0);
    static OPEN_LOW: Range = Range::open_low("open-low q", "s", 0.0, 60.0);
    static OPEN_HIGH: Range = Range::open_high("open-high q", "", 0.0, 0.5);
    static ABOVE: Range = Range::closed("unbounded q", "", 3.0, f64::INFINITY);

    #[test]
    fn boundaries_are_inclusive_or_exclusive_as_stated() {
        assert_eq!(CLOSED.check(0.01), Ok(0.01));
        assert_eq!(CLOSED.check(2.0), Ok(2.0));
        assert!(CLOSED.check(0.01 * (1.0 - f64::EPSILON)).is_err());
        assert!(CLOSED.check(2.0 * (1.0 + f64::EPSILON)).is_err());
        assert!(OPEN_LOW.check(0.0).is_err());
        assert!(OPEN_LOW.check(-0.0).is_err());
        assert_eq!(OPEN_LOW.check(60.0), Ok(60.0));
        assert!(OPEN_LOW.check(60.000_001).is_err());
        assert_eq!(OPEN_HIGH.check(0.0), Ok(0.0));
        assert_eq!(OPEN_HIGH.check(-0.0), Ok(-0.0));
        assert!(OPEN_HIGH.check(0.5).is_err());
        assert!(OPEN_HIGH.check(0.499_999).is_ok());
        assert!(ABOVE.check(3.0).is_ok());
        assert!(ABOVE.check(1.0e300).is_ok());
        assert!(ABOVE.check(2.999).is_err());
    }

    #[test]
    fn nan_infinities_and_subnormals_are_refused() {
        for r in [&CLOSED, &OPEN_LOW, &OPEN_HIGH, &ABOVE] {
            for v in [f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert!(!r.contains(v), "{} {v}", r.name);
            }
        }
        // The smallest f64 subnormal, the largest one, and an f64 normal that is an f32
        // subnormal: refused even where 0 is allowed.
        for v in [
            4.9e-324,
            f64::MIN_POSITIVE * (1.0 - f64::EPSILON),
            1.0e-40,
            -1.0e-40,
        ] {
            assert!(!OPEN_HIGH.contains(v), "{v}");
            assert!(!CLOSED.contains(v), "{v}");
        }
        assert!(OPEN_HIGH.contains(f64::from(f32::MIN_POSITIVE)));
    }

    #[test]
    fn the_message_names_the_quantity_its_range_and_the_value() {
        let e = CLOSED.check(0.0).unwrap_err();
        assert_eq!(e.range, &CLOSED);
        assert_eq!(e.to_string(), "closed q must lie in [0.01, 2] m, got 0");
        assert_eq!(
            OPEN_LOW.check(1.0e300).unwrap_err().to_string(),
            "open-low q must lie in (0, 60] s, got 1e300"
        );
        assert_eq!(
            OPEN_HIGH.check(f64::NAN).unwrap_err().to_string(),
            "open-high q must lie in [0, 0.5), got NaN"
        );
        assert_eq!(
            CLOSED.check(4.9e-324).unwrap_err().to_string(),
            "closed q must lie in [0.01, 2] m, got 5e-324 (a subnormal number)"
        );
        assert_eq!(
            OPEN_HIGH.check(-1.0e-40).unwrap_err().to_string(),
            "open-high q must lie in [0, 0.5), got -1e-40 (below the smallest normal f32)"
        );
        assert_eq!(
            ABOVE.check(f64::NEG_INFINITY).unwrap_err().to_string(),
            "unbounded q must lie in [3, ∞), got -∞"
        );
        assert_eq!(Num(1.0e-6).to_string(), "1e-6");
        assert_eq!(Num(5.0e7).to_string(), "5e7");
        assert_eq!(Num(2650.0).to_string(), "2650");
        assert_eq!(Num(0.0070921985815602835).to_string(), "7.0922e-3");
        assert_eq!(Num(0.001234).to_string(), "0.001234");
        assert_eq!(Num(1.0e-7).to_string(), "1e-7");
    }
}
