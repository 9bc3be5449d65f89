//! Sweep axes: parsing `0.1,0.3,0.5` lists and `A:B:N` ranges, and checking them.

use serde::{Deserialize, Serialize};
use std::fmt;

/// The most values an axis may have (hop-core's table format).
pub const MAX_AXIS_LEN: usize = hop_core::table::MAX_AXIS_LEN;

/// Which physical quantity an axis sweeps. The order of the variants is the table's axis
/// order (ω varies slowest in the cell index, g fastest).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AxisKind {
    /// Torquer speed ω, rad/s.
    Omega,
    /// Sand friction μ (sand–sand and sand–rover), dimensionless.
    Mu,
    /// Rolling friction μ_r, dimensionless.
    MuR,
    /// Scenario gravity g, m/s².
    G,
}

impl AxisKind {
    /// All axes, in table order.
    pub const ALL: [AxisKind; 4] = [AxisKind::Omega, AxisKind::Mu, AxisKind::MuR, AxisKind::G];

    /// The command-line flag that sets this axis.
    pub fn flag(self) -> &'static str {
        match self {
            AxisKind::Omega => "--omega",
            AxisKind::Mu => "--mu",
            AxisKind::MuR => "--mu-r",
            AxisKind::G => "--g",
        }
    }

    /// Name with unit, for messages and plot labels.
    pub fn label(self) -> &'static str {
        match self {
            AxisKind::Omega => "torquer speed ω (rad/s)",
            AxisKind::Mu => "sand friction μ",
            AxisKind::MuR => "rolling friction μ_r",
            AxisKind::G => "gravity g (m/s²)",
        }
    }

    /// The quantity's physical range in core (for ω, its value: a table's ω is positive).
    pub fn range(self) -> &'static hop_core::Range {
        match self {
            AxisKind::Omega => &hop_core::rover::TORQUER_SPEED,
            AxisKind::Mu => &hop_core::material::FRICTION,
            AxisKind::MuR => &hop_core::material::ROLLING_FRICTION,
            AxisKind::G => &hop_core::world::GRAVITY,
        }
    }

    /// Checks one value against the quantity's physical range in core.
    fn check_domain(self, v: f64) -> Result<(), AxisError> {
        self.range()
            .check(v)
            .map(|_| ())
            .map_err(|error| AxisError::OutOfDomain { axis: self, error })
    }
}

impl fmt::Display for AxisKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            AxisKind::Omega => "omega",
            AxisKind::Mu => "mu",
            AxisKind::MuR => "mu_r",
            AxisKind::G => "g",
        })
    }
}

/// Why an axis specification was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AxisError {
    /// No values at all.
    #[error("{axis} axis is empty: give at least one value ({flag} 0.1,0.3 or {flag} A:B:N)", flag = axis.flag())]
    Empty {
        /// The axis.
        axis: AxisKind,
    },
    /// A token that is not a number.
    #[error("{axis} axis: `{token}` is not a number")]
    NotANumber {
        /// The axis.
        axis: AxisKind,
        /// The offending text.
        token: String,
    },
    /// NaN or infinity.
    #[error("{axis} axis: value {value} is not finite")]
    NotFinite {
        /// The axis.
        axis: AxisKind,
        /// The value.
        value: f64,
    },
    /// Values must increase strictly.
    #[error(
        "{axis} axis is not sorted: {prev} is followed by {next} (give values in increasing order)"
    )]
    Unsorted {
        /// The axis.
        axis: AxisKind,
        /// The earlier value.
        prev: f64,
        /// The later, smaller value.
        next: f64,
    },
    /// The same value twice.
    #[error("{axis} axis has the duplicate value {value}")]
    Duplicate {
        /// The axis.
        axis: AxisKind,
        /// The repeated value.
        value: f64,
    },
    /// A malformed `A:B:N` range.
    #[error(
        "{axis} axis: bad range `{spec}`: {why} (the form is A:B:N, N ≥ 2 points from A to B inclusive)"
    )]
    BadRange {
        /// The axis.
        axis: AxisKind,
        /// The range text.
        spec: String,
        /// What is wrong.
        why: &'static str,
    },
    /// A value the table's f32 cannot hold (it would become infinite, or lose all but a
    /// few bits as an f32 subnormal or zero).
    #[error(
        "{axis} axis: value {value:e} is out of range for the table's f32 values (|v| at most {max:e}, and 0 or at least {min:e})",
        max = f32::MAX,
        min = f32::MIN_POSITIVE
    )]
    NotF32 {
        /// The axis.
        axis: AxisKind,
        /// The value.
        value: f64,
    },
    /// More values than a table axis holds.
    #[error(
        "{axis} axis: {count} values, more than the {max} a table axis holds",
        max = MAX_AXIS_LEN
    )]
    TooLong {
        /// The axis.
        axis: AxisKind,
        /// The number of values asked for (as text: it may not fit any integer type).
        count: String,
    },
    /// A value outside the quantity's physical range (hop-core's, DESIGN §2.8).
    #[error("{axis} axis: out of range: {error}")]
    OutOfDomain {
        /// The axis.
        axis: AxisKind,
        /// The quantity, its range and the value.
        error: hop_core::RangeError,
    },
}

/// A checked axis: finite values in strictly increasing order, at least one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The quantity.
    pub kind: AxisKind,
    /// Its values, strictly increasing.
    pub values: Vec<f64>,
}

impl Axis {
    /// Builds a checked axis from values.
    pub fn new(kind: AxisKind, values: Vec<f64>) -> Result<Self, AxisError> {
        if values.is_empty() {
            return Err(AxisError::Empty { axis: kind });
        }
        if values.len() > MAX_AXIS_LEN {
            return Err(AxisError::TooLong {
                axis: kind,
                count: values.len().to_string(),
            });
        }
        for &v in &values {
            if !v.is_finite() {
                return Err(AxisError::NotFinite {
                    axis: kind,
                    value: v,
                });
            }
            kind.check_domain(v)?;
            let m = v.abs();
            if m > f64::from(f32::MAX) || (m != 0.0 && m < f64::from(f32::MIN_POSITIVE)) {
                return Err(AxisError::NotF32 {
                    axis: kind,
                    value: v,
                });
            }
        }
        for w in values.windows(2) {
            let (prev, next) = (w[0], w[1]);
            if next == prev {
                return Err(AxisError::Duplicate {
                    axis: kind,
                    value: next,
                });
            }
            if next < prev {
                return Err(AxisError::Unsorted {
                    axis: kind,
                    prev,
                    next,
                });
            }
        }
        Ok(Axis { kind, values })
    }

    /// Parses `0.1,0.3,0.5` or `A:B:N` (N evenly spaced points from A to B inclusive).
    pub fn parse(kind: AxisKind, text: &str) -> Result<Self, AxisError> {
        Self::new(kind, parse_values(kind, text)?)
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Always false: a checked axis has at least one value.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// Parses the text of an axis into raw values (not yet checked for order).
fn parse_values(kind: AxisKind, text: &str) -> Result<Vec<f64>, AxisError> {
    let text = text.trim();
    if text.is_empty() {
        return Err(AxisError::Empty { axis: kind });
    }
    if text.contains(':') {
        return parse_range(kind, text);
    }
    // Counted before anything is allocated.
    let count = text.split(',').count();
    if count > MAX_AXIS_LEN {
        return Err(AxisError::TooLong {
            axis: kind,
            count: count.to_string(),
        });
    }
    let mut out = Vec::with_capacity(count);
    for tok in text.split(',') {
        let tok = tok.trim();
        if tok.is_empty() {
            // `0.1,,0.3` or a trailing comma: treat as a typo, not as nothing.
            return Err(AxisError::NotANumber {
                axis: kind,
                token: String::new(),
            });
        }
        out.push(parse_number(kind, tok)?);
    }
    Ok(out)
}

fn parse_number(kind: AxisKind, tok: &str) -> Result<f64, AxisError> {
    tok.parse::<f64>().map_err(|_| AxisError::NotANumber {
        axis: kind,
        token: tok.to_string(),
    })
}

fn parse_range(kind: AxisKind, spec: &str) -> Result<Vec<f64>, AxisError> {
    let bad = |why| AxisError::BadRange {
        axis: kind,
        spec: spec.to_string(),
        why,
    };
    let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
    let [a, b, n] = parts.as_slice() else {
        return Err(bad("expected three parts"));
    };
    let a = parse_number(kind, a)?;
    let b = parse_number(kind, b)?;
    if n.is_empty() || !n.bytes().all(|c| c.is_ascii_digit()) {
        return Err(bad("N is not a whole number"));
    }
    // N is checked against the axis limit before any value is made (a number too large
    // for any integer type is too many, too).
    let n: usize = match n.parse::<usize>() {
        Ok(n) if n <= MAX_AXIS_LEN => n,
        _ => {
            return Err(AxisError::TooLong {
                axis: kind,
                count: n.trim_start_matches('0').to_string(),
            });
        }
    };
    if !a.is_finite() || !b.is_finite() {
        return Err(bad("A and B must be finite"));
    }
    match n {
        0 => Err(AxisError::Empty { axis: kind }),
        1 if a == b => Ok(vec![a]),
        1 => Err(bad("N = 1 needs A = B")),
        _ if b <= a => Err(bad("B must be greater than A")),
        _ => Ok(linspace(a, b, n)),
    }
}

/// `n ≥ 2` evenly spaced points from `a` to `b`, both ends exact.
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    let last = (n - 1) as f64;
    (0..n)
        .map(|i| {
            if i == n - 1 {
                b
            } else {
                a + (b - a) * (i as f64 / last)
            }
        })
        .collect()
}

/// An axis as written in a sweep file: either a list of numbers or the same text the
/// command line takes (`"0.1:0.7:4"`, `"0.1,0.3"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum AxisSpec {
    /// `[0.1, 0.3, 0.5]`
    List(Vec<f64>),
    /// `"0.1:0.7:4"` or `"0.1,0.3"`
    Text(String),
}

impl AxisSpec {
    /// Resolves the spec into a checked axis.
    pub fn resolve(&self, kind: AxisKind) -> Result<Axis, AxisError> {
        match self {
            AxisSpec::List(v) => Axis::new(kind, v.clone()),
            AxisSpec::Text(t) => Axis::parse(kind, t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn list_and_range() {
        let a = Axis::parse(AxisKind::Mu, "0.1, 0.3,0.5").unwrap();
        assert_eq!(a.values, vec![0.1, 0.3, 0.5]);
        let r = Axis::parse(AxisKind::Omega, "500:2000:4").unwrap();
        assert_eq!(r.values, vec![500.0, 1000.0, 1500.0, 2000.0]);
        let one = Axis::parse(AxisKind::G, "1e-4:1e-4:1").unwrap();
        assert_eq!(one.values, vec![1e-4]);
    }

    #[test]
    fn refusals() {
        use AxisError::*;
        let k = AxisKind::Mu;
        assert!(matches!(Axis::parse(k, ""), Err(Empty { .. })));
        assert!(matches!(Axis::parse(k, "0.1:0.5:0"), Err(Empty { .. })));
        assert!(matches!(Axis::parse(k, "0.3,0.1"), Err(Unsorted { .. })));
        assert!(matches!(Axis::parse(k, "0.1,0.1"), Err(Duplicate { .. })));
        assert!(matches!(Axis::parse(k, "0.1,x"), Err(NotANumber { .. })));
        assert!(matches!(Axis::parse(k, "0.1,"), Err(NotANumber { .. })));
        assert!(matches!(Axis::parse(k, "0.5:0.1:3"), Err(BadRange { .. })));
        assert!(matches!(Axis::parse(k, "0.1:0.5"), Err(BadRange { .. })));
        assert!(matches!(Axis::parse(k, "0.1,inf"), Err(NotFinite { .. })));
        assert!(matches!(
            Axis::parse(k, "-0.1,0.2"),
            Err(OutOfDomain { .. })
        ));
        assert!(Axis::parse(AxisKind::MuR, "0,0.1").is_ok());
    }

    #[test]
    fn range_count_checked_before_allocation() {
        use AxisError::*;
        let k = AxisKind::Omega;
        // These would ask for 2^64 - 1 and 10^9 values (a capacity overflow panic, and
        // 15.6 GB for a minute, before this check).
        for n in [
            "18446744073709551615",
            "1000000000",
            "99999999999999999999999",
            "33",
        ] {
            let e = Axis::parse(k, &format!("1:2:{n}")).unwrap_err();
            assert!(
                matches!(&e, TooLong { count, .. } if count == n),
                "{n}: {e:?}"
            );
            assert!(e.to_string().contains("more than the 32"), "{e}");
        }
        assert_eq!(Axis::parse(k, "10:20:32").unwrap().len(), 32);
        let list = vec!["1"; 33].join(",");
        assert!(matches!(Axis::parse(k, &list), Err(TooLong { .. })));
        assert!(matches!(
            AxisSpec::List((1..=33).map(f64::from).collect()).resolve(k),
            Err(TooLong { .. })
        ));
        assert!(matches!(Axis::parse(k, "1:2:-3"), Err(BadRange { .. })));
    }
}
