//! Per-cell aggregation over seeds.
//!
//! Rule (also in the README): a cell is **valid** when at least half of its seeds hopped
//! (`2 · hops ≥ seeds`). Its θ, v, v_x, v_y are then the means over the seeds that hopped,
//! and the spreads are the sample standard deviations over those seeds (0 when one seed
//! hopped). A cell where fewer than half hopped is **invalid**, with the most frequent
//! failure reason (ties go to the earlier of stuck, timeout, numerical, capacity, other);
//! its means are still reported over the seeds that did hop, if any, for diagnosis, but a
//! planner must not use them. Sums run in seed order, so the result does not depend on the
//! order in which runs finished.

use super::run::{FailKind, HopOutcome, RunResult};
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
    /// `None` when valid, else the reason.
    pub invalid: Option<FailKind>,
}

impl CellStats {
    /// Whether the planner may use this cell.
    pub fn is_valid(&self) -> bool {
        self.invalid.is_none()
    }
}

/// Aggregates the results of one cell's seeds, given in seed order.
pub fn aggregate(results: &[&RunResult]) -> CellStats {
    let hops: Vec<&HopOutcome> = results
        .iter()
        .filter_map(|r| match r {
            RunResult::Hop(h) => Some(h),
            RunResult::Failed { .. } => None,
        })
        .collect();
    let seeds = results.len() as u32;
    let n_hops = hops.len() as u32;

    let (theta, theta_s) = mean_sd(hops.iter().map(|h| h.theta_rad));
    let (speed, speed_s) = mean_sd(hops.iter().map(|h| h.speed_m_s));
    let (vx, vx_s) = mean_sd(hops.iter().map(|h| h.vx_m_s));
    let (vy, vy_s) = mean_sd(hops.iter().map(|h| h.vy_m_s));

    let invalid = if 2 * n_hops >= seeds && n_hops > 0 {
        None
    } else {
        let mut counts = [0u32; FailKind::ALL.len()];
        for r in results {
            if let RunResult::Failed { kind, .. } = r {
                counts[FailKind::ALL.iter().position(|k| k == kind).unwrap_or(0)] += 1;
            }
        }
        // max_by_key returns the last maximum; iterate in reverse so ties go to the
        // earlier kind.
        let best = (0..counts.len())
            .rev()
            .max_by_key(|&i| counts[i])
            .unwrap_or(0);
        Some(FailKind::ALL[best])
    };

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
        invalid,
    }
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

    fn hop(vx: f64, vy: f64) -> RunResult {
        RunResult::Hop(HopOutcome::from_velocity(vx, vy))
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
        let st = RunResult::failed(FailKind::Stuck, "");
        let to = RunResult::failed(FailKind::Timeout, "");
        // 1 of 2 hopped: valid.
        assert!(aggregate(&[&a, &st]).is_valid());
        // 1 of 3 hopped: invalid, most frequent reason.
        let s = aggregate(&[&a, &to, &to]);
        assert_eq!(s.invalid, Some(FailKind::Timeout));
        assert_eq!(s.hops, 1);
        // tie: earlier kind wins.
        let s = aggregate(&[&to, &st]);
        assert_eq!(s.invalid, Some(FailKind::Stuck));
        assert!(s.theta_rad.is_nan());
    }
}
