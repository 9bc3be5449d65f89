//! Per-cell aggregation over seeds.
//!
//! Rule (hop-core's [`hop_core::table::Validity`]; also in the README): θ, v, v_x, v_y
//! are the means over the seeds that hopped, and the spreads are the sample standard
//! deviations over those seeds (0 when one seed hopped). A cell is
//!
//! * **hop** (valid, used by the planner) when every seed hopped;
//! * **mixed** when some seeds hopped and some did not: its means over the hopping seeds
//!   are kept for study, but the planner does not use the cell;
//! * **failed** when no seed hopped, with the most frequent failure reason (ties go to the
//!   earlier of stuck, timeout, numerical, capacity, side_wall, other:
//!   [`FailKind::ALL`]).
//!
//! The table stores a failed cell's reason as its validity through
//! [`hop_core::table::Validity::of_no_hop`].
//!
//! Sums run in seed order, so the result does not depend on the order in which runs
//! finished.

use super::run::{FailKind, LaunchVelocity, RunOutcome};
use serde::{Deserialize, Serialize};

/// Aggregated values of one cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellStats {
    /// Mean θ over hopping seeds, radians (NaN when none hopped).
    pub theta_rad: f64,
    /// Mean hop speed, m/s.
    pub speed_m_s: f64,
    /// Mean v_x, m/s.
    pub vx_m_s: f64,
    /// Mean v_y, m/s.
    pub vy_m_s: f64,
    /// Sample standard deviation of θ, radians.
    pub theta_spread_rad: f64,
    /// Sample standard deviation of the speed, m/s.
    pub speed_spread_m_s: f64,
    /// Sample standard deviation of v_x, m/s.
    pub vx_spread_m_s: f64,
    /// Sample standard deviation of v_y, m/s.
    pub vy_spread_m_s: f64,
    /// Seeds that hopped.
    pub hops: u32,
    /// Seeds in the cell.
    pub seeds: u32,
    /// What the seeds produced.
    pub validity: CellValidity,
}

/// What the seeds of a cell produced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CellValidity {
    /// Every seed hopped.
    Hop,
    /// Some seeds hopped, some did not.
    Mixed,
    /// No seed hopped; the most frequent reason.
    Failed(FailKind),
}

impl CellStats {
    /// Whether the planner may use this cell (every seed hopped).
    pub fn is_valid(&self) -> bool {
        self.validity == CellValidity::Hop
    }

    /// Whether the means mean something (at least one seed hopped).
    pub fn has_values(&self) -> bool {
        self.hops > 0
    }

    /// A short name: `hop`, `mixed`, or the failure reason.
    pub fn validity_name(&self) -> String {
        match self.validity {
            CellValidity::Hop => "hop".into(),
            CellValidity::Mixed => "mixed".into(),
            CellValidity::Failed(k) => k.to_string(),
        }
    }
}

/// Aggregates the results of one cell's seeds, given in seed order.
pub fn aggregate(results: &[&RunOutcome]) -> CellStats {
    let hops: Vec<&LaunchVelocity> = results
        .iter()
        .filter_map(|r| match r {
            RunOutcome::Hop(h) => Some(h),
            RunOutcome::Failed { .. } => None,
        })
        .collect();
    let seeds = results.len() as u32;
    let n_hops = hops.len() as u32;

    let (theta, theta_s) = mean_sd(hops.iter().map(|h| h.theta_rad));
    let (speed, speed_s) = mean_sd(hops.iter().map(|h| h.speed_m_s));
    let (vx, vx_s) = mean_sd(hops.iter().map(|h| h.vx_m_s));
    let (vy, vy_s) = mean_sd(hops.iter().map(|h| h.vy_m_s));

    let validity = validity(n_hops, seeds, || {
        let mut counts = [0u32; FailKind::ALL.len()];
        for r in results {
            if let RunOutcome::Failed { kind, .. } = r {
                // Every kind is in ALL.
                counts[FailKind::ALL.iter().position(|k| k == kind).unwrap_or(0)] += 1;
            }
        }
        // max_by_key returns the last maximum; iterate in reverse so ties go to the
        // earlier kind.
        let best = (0..counts.len())
            .rev()
            .max_by_key(|&i| counts[i])
            .unwrap_or(0);
        FailKind::ALL[best]
    });

    CellStats {
        theta_rad: theta,
        speed_m_s: speed,
        vx_m_s: vx,
        vy_m_s: vy,
        theta_spread_rad: theta_s,
        speed_spread_m_s: speed_s,
        vx_spread_m_s: vx_s,
        vy_spread_m_s: vy_s,
        hops: n_hops,
        seeds,
        validity,
    }
}

/// The validity rule: hop when every seed hopped, mixed when some did, otherwise failed
/// with the reason `failed` gives.
fn validity(hops: u32, seeds: u32, failed: impl FnOnce() -> FailKind) -> CellValidity {
    if hops == seeds && seeds > 0 {
        CellValidity::Hop
    } else if hops > 0 {
        CellValidity::Mixed
    } else {
        CellValidity::Failed(failed())
    }
}

/// Pools the aggregates of disjoint groups of seeds of one cell (e.g. two tables of the
/// same grid, seeds 0–1 and 2–3) into the aggregate of all their seeds: the means
/// weighted by the seeds that hopped, and the pooled sample standard deviation
/// `s² = (Σ (n_i − 1) s_i² + Σ n_i (m_i − m)²) / (N − 1)`, which equals the s.d. over
/// all the seeds' values. Validity follows the rule above over all seeds; a failed
/// result keeps the reason of the first failed part. `None` for no parts.
pub fn pool(parts: &[CellStats]) -> Option<CellStats> {
    if parts.is_empty() {
        return None;
    }
    let seeds: u32 = parts.iter().map(|p| p.seeds).sum();
    let hops: u32 = parts.iter().map(|p| p.hops).sum();
    let with_values = || parts.iter().filter(|p| p.hops > 0);
    let pooled = |mean: fn(&CellStats) -> f64, sd: fn(&CellStats) -> f64| -> (f64, f64) {
        if hops == 0 {
            return (f64::NAN, f64::NAN);
        }
        let n = f64::from(hops);
        let m = with_values()
            .map(|p| f64::from(p.hops) * mean(p))
            .sum::<f64>()
            / n;
        if hops == 1 {
            return (m, 0.0);
        }
        let within: f64 = with_values()
            .map(|p| f64::from(p.hops - 1) * sd(p) * sd(p))
            .sum();
        let between: f64 = with_values()
            .map(|p| f64::from(p.hops) * (mean(p) - m) * (mean(p) - m))
            .sum();
        (m, ((within + between) / (n - 1.0)).sqrt())
    };
    let (theta, theta_s) = pooled(|p| p.theta_rad, |p| p.theta_spread_rad);
    let (speed, speed_s) = pooled(|p| p.speed_m_s, |p| p.speed_spread_m_s);
    let (vx, vx_s) = pooled(|p| p.vx_m_s, |p| p.vx_spread_m_s);
    let (vy, vy_s) = pooled(|p| p.vy_m_s, |p| p.vy_spread_m_s);
    let validity = validity(hops, seeds, || {
        parts
            .iter()
            .find_map(|p| match p.validity {
                CellValidity::Failed(k) => Some(k),
                _ => None,
            })
            .unwrap_or(FailKind::Other)
    });
    Some(CellStats {
        theta_rad: theta,
        speed_m_s: speed,
        vx_m_s: vx,
        vy_m_s: vy,
        theta_spread_rad: theta_s,
        speed_spread_m_s: speed_s,
        vx_spread_m_s: vx_s,
        vy_spread_m_s: vy_s,
        hops,
        seeds,
        validity,
    })
}

/// Mean and sample standard deviation, summed in the given order. `(NaN, NaN)` for no
/// values, `(x, 0)` for one.
fn mean_sd(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = values.clone().count();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.clone().sum::<f64>() / n as f64;
    if n == 1 {
        return (mean, 0.0);
    }
    let ss: f64 = values.map(|v| (v - mean) * (v - mean)).sum();
    (mean, (ss / (n - 1) as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::run::NoHopReason;

    fn hop(vx: f64, vy: f64) -> RunOutcome {
        RunOutcome::Hop(LaunchVelocity::from_velocity(vx, vy))
    }

    #[test]
    fn means_and_spread() {
        let a = hop(1.0, 1.0);
        let b = hop(3.0, 1.0);
        let s = aggregate(&[&a, &b]);
        assert!(s.is_valid());
        assert_eq!(s.vx_m_s, 2.0);
        assert!((s.vx_spread_m_s - 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn mixed_and_failed() {
        let a = hop(1.0, 1.0);
        let st = RunOutcome::failed(NoHopReason::Stuck, "");
        let to = RunOutcome::failed(NoHopReason::Timeout, "");
        // 1 of 2 hopped: mixed, values over the hopping seed.
        let s = aggregate(&[&a, &st]);
        assert_eq!(s.validity, CellValidity::Mixed);
        assert!(!s.is_valid() && s.has_values());
        assert_eq!(s.vx_m_s, 1.0);
        // None hopped: most frequent reason.
        let s = aggregate(&[&st, &to, &to]);
        assert_eq!(
            s.validity,
            CellValidity::Failed(FailKind::NoHop(NoHopReason::Timeout))
        );
        // tie: earlier kind wins.
        let s = aggregate(&[&to, &st]);
        assert_eq!(
            s.validity,
            CellValidity::Failed(FailKind::NoHop(NoHopReason::Stuck))
        );
        assert!(s.theta_rad.is_nan());
    }

    #[test]
    fn pooling_halves_gives_the_aggregate_of_all_seeds() {
        let runs = [
            hop(0.03, 0.07),
            hop(0.04, 0.06),
            hop(0.05, 0.09),
            hop(0.02, 0.08),
            hop(0.06, 0.05),
        ];
        let all: Vec<&RunOutcome> = runs.iter().collect();
        let whole = aggregate(&all);
        for split in 1..runs.len() {
            let (a, b) = all.split_at(split);
            let p = pool(&[aggregate(a), aggregate(b)]).unwrap();
            assert_eq!((p.seeds, p.hops, p.validity), (5, 5, CellValidity::Hop));
            for (x, y) in [
                (p.theta_rad, whole.theta_rad),
                (p.speed_m_s, whole.speed_m_s),
                (p.vx_m_s, whole.vx_m_s),
                (p.theta_spread_rad, whole.theta_spread_rad),
                (p.speed_spread_m_s, whole.speed_spread_m_s),
                (p.vy_spread_m_s, whole.vy_spread_m_s),
            ] {
                assert!((x - y).abs() <= 1e-15 * y.abs().max(1.0), "{x} vs {y}");
            }
        }
    }

    #[test]
    fn pooling_keeps_the_validity_rule() {
        let a = hop(1.0, 1.0);
        let b = hop(3.0, 1.0);
        let st = RunOutcome::failed(NoHopReason::Stuck, "");
        let to = RunOutcome::failed(NoHopReason::Timeout, "");
        // A failed half makes the pool mixed, with the values of the hopping half.
        let p = pool(&[aggregate(&[&a, &b]), aggregate(&[&st])]).unwrap();
        assert_eq!((p.validity, p.hops, p.seeds), (CellValidity::Mixed, 2, 3));
        assert_eq!(p.vx_m_s, 2.0);
        // One hop among failures: its value, spread 0.
        let p = pool(&[aggregate(&[&st]), aggregate(&[&a, &to])]).unwrap();
        assert_eq!(
            (p.validity, p.vx_m_s, p.vx_spread_m_s),
            (CellValidity::Mixed, 1.0, 0.0)
        );
        // Nothing hopped: failed, NaN values.
        let p = pool(&[aggregate(&[&to]), aggregate(&[&st])]).unwrap();
        assert_eq!(
            p.validity,
            CellValidity::Failed(FailKind::NoHop(NoHopReason::Timeout))
        );
        assert!(p.theta_rad.is_nan());
        assert!(pool(&[]).is_none());
    }

    #[test]
    fn side_wall_and_capacity_keep_their_reason() {
        let a = hop(1.0, 1.0);
        let wall = RunOutcome::failed(NoHopReason::SideWall, "the rover struck a side wall");
        let full = RunOutcome::failed(NoHopReason::Capacity, "the contacts needed 201");
        let other = RunOutcome::failed(FailKind::Other, "no bed");
        let side_wall = CellValidity::Failed(FailKind::NoHop(NoHopReason::SideWall));
        let capacity = CellValidity::Failed(FailKind::NoHop(NoHopReason::Capacity));
        let s = aggregate(&[&wall, &wall]);
        assert_eq!(
            (s.validity, s.validity_name().as_str()),
            (side_wall, "side_wall")
        );
        let s = aggregate(&[&full, &wall, &full]);
        assert_eq!(
            (s.validity, s.validity_name().as_str()),
            (capacity, "capacity")
        );
        // Ties: capacity before side_wall, side_wall before other.
        assert_eq!(aggregate(&[&wall, &full]).validity, capacity);
        assert_eq!(aggregate(&[&other, &wall]).validity, side_wall);
        // A side wall among hops is mixed, like any other failure.
        assert_eq!(aggregate(&[&a, &wall]).validity, CellValidity::Mixed);
        // Pooling keeps the first failed part's reason.
        let p = pool(&[aggregate(&[&wall]), aggregate(&[&full])]).unwrap();
        assert_eq!(p.validity, side_wall);
        let p = pool(&[aggregate(&[&full]), aggregate(&[&wall])]).unwrap();
        assert_eq!(p.validity, capacity);
    }
}
