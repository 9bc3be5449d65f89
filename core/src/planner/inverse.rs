//! Inverse query: the torquer speed for a hop of a given distance.
//!
//! At fixed (μ, μ_r, g), multilinear interpolation makes v_x, v_y and v linear in ω on
//! each ω segment of the table, so the range 2 v_x v_y / g and |v|² are quadratics in the
//! segment's fraction s. The planner walks the segments from the lowest valid ω up and,
//! in each, solves those quadratics exactly for the first s where the range reaches the
//! distance, the speed reaches the cap, or ω reaches the torquer limit — whichever comes
//! first. That is the smallest ω that reaches the distance, so it needs no
//! monotonicity; whether the range does grow monotonically is reported
//! ([`HopPlan::monotone`]).

use super::forward::{Bracket, interpolate, locate};
use super::limits::Limits;
use super::types::{
    HopPlan, HopRequest, Input, Limit, PlanError, RangeSpread, Source, finite, non_negative,
    positive,
};
use crate::table::{Axis, HopValues, MAX_AXIS_LEN, TableView};

/// Smallest s in [0, s_max] with a s² + b s + c ≥ 0, if any.
fn first_root(a: f64, b: f64, c: f64, s_max: f64) -> Option<f64> {
    if c >= 0.0 {
        return Some(0.0);
    }
    let mut best: Option<f64> = None;
    let mut consider = |r: f64| {
        if r.is_finite() && r >= 0.0 && r <= s_max && best.is_none_or(|b| r < b) {
            best = Some(r);
        }
    };
    if a == 0.0 {
        if b > 0.0 {
            consider(-c / b);
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            // Numerically stable pair of roots (Numerical Recipes 5.6).
            let sq = libm::sqrt(disc);
            let q = -0.5 * (b + if b < 0.0 { -sq } else { sq });
            consider(q / a);
            if q != 0.0 {
                consider(c / q);
            }
        }
    }
    best
}

fn range_of(h: &HopValues, g: f32) -> f32 {
    2.0 * h.vx_m_s * h.vy_m_s / g
}

/// Plans a hop from the table.
pub(crate) fn plan_table(
    view: &TableView<'_>,
    limits: &Limits,
    req: &HopRequest,
) -> Result<HopPlan, PlanError> {
    let mu = finite(req.mu.mu, Input::Mu)?;
    let sigma = non_negative(req.mu.sigma, Input::MuSigma)?;
    let g = positive(req.g_m_s2, Input::Gravity)?;
    let d = positive(req.distance_m, Input::Distance)?;
    let omegas = view.axes().omega();
    let n = omegas.len();
    let (Some(&w_first), true) = (omegas.first(), n >= 2) else {
        return Err(PlanError::Uninformative);
    };
    let base = locate(view, w_first, mu, req.mu_r, g)?;

    // The table's prediction at every ω node.
    let mut nodes: [Option<HopValues>; MAX_AXIS_LEN] = [None; MAX_AXIS_LEN];
    let mut first_invalid = None;
    for (k, slot) in nodes.iter_mut().enumerate().take(n) {
        let mut at = base;
        at.b[0] = Bracket {
            lower: k,
            t: 0.0,
            swept: true,
        };
        match interpolate(view, &at) {
            Ok(h) => *slot = Some(h),
            Err(e @ PlanError::InvalidCell { .. }) => {
                first_invalid.get_or_insert(e);
            }
            Err(e) => return Err(e),
        }
    }
    let node = |k: usize| nodes.get(k).copied().flatten();
    // The first contiguous run of valid nodes, start..=end.
    let Some(start) = (0..n).find(|&k| node(k).is_some()) else {
        return Err(first_invalid.unwrap_or(PlanError::Unreachable));
    };
    let end = (start..n)
        .take_while(|&k| node(k).is_some())
        .last()
        .unwrap_or(start);
    let monotone = (start..end).all(|k| match (node(k), node(k + 1)) {
        (Some(a), Some(b)) => range_of(&b, g) > range_of(&a, g) && b.speed_m_s >= a.speed_m_s,
        _ => false,
    });

    let omega_cap = limits.omega_max_rad_s();
    let cap = f64::from(limits.max_speed_m_s());
    let half_dg = f64::from(d) * f64::from(g) / 2.0;
    let omega_at = |k: usize| omegas.get(k).copied().unwrap_or(f32::NAN);
    let a0 = node(start).ok_or(PlanError::Unreachable)?;
    if omega_at(start) > omega_cap {
        return Err(PlanError::Limit(Limit::TorquerOmega));
    }
    if !limits.speed_ok(a0.speed_m_s, a0.vx_m_s, a0.vy_m_s) {
        return Err(PlanError::Limit(Limit::EscapeSpeed));
    }
    let r0 = range_of(&a0, g);
    if r0 > d {
        return Err(PlanError::TooShort { min_range_m: r0 });
    }

    // (ω, limit, index of a node known to be safe at or below ω)
    let mut found: Option<(f32, Option<Limit>, usize)> = None;
    if r0 >= d {
        found = Some((omega_at(start), None, start));
    }
    for k in start..end {
        if found.is_some() {
            break;
        }
        let (Some(a), Some(b)) = (node(k), node(k + 1)) else {
            break;
        };
        let (wa, wb) = (omega_at(k), omega_at(k + 1));
        if wa >= omega_cap {
            found = Some((wa.min(omega_cap), Some(Limit::TorquerOmega), k));
            break;
        }
        let s_max = if wb > omega_cap {
            f64::from(omega_cap - wa) / f64::from(wb - wa)
        } else {
            1.0
        };
        let (ax, ay, asp) = (
            f64::from(a.vx_m_s),
            f64::from(a.vy_m_s),
            f64::from(a.speed_m_s),
        );
        let (dx, dy, dsp) = (
            f64::from(b.vx_m_s) - ax,
            f64::from(b.vy_m_s) - ay,
            f64::from(b.speed_m_s) - asp,
        );
        let s_range = first_root(dx * dy, ax * dy + ay * dx, ax * ay - half_dg, s_max);
        let s_speed = first_root(0.0, dsp, asp - cap, s_max);
        let s_norm = first_root(
            dx * dx + dy * dy,
            2.0 * (ax * dx + ay * dy),
            ax * ax + ay * ay - cap * cap,
            s_max,
        );
        let s_escape = match (s_speed, s_norm) {
            (Some(p), Some(q)) => Some(p.min(q)),
            (p, q) => p.or(q),
        };
        let lerp = |s: f64| (f64::from(wa) + s * f64::from(wb - wa)) as f32;
        found = match (s_range, s_escape) {
            (Some(sr), Some(se)) if se < sr => Some((lerp(se), Some(Limit::EscapeSpeed), k)),
            (None, Some(se)) => Some((lerp(se), Some(Limit::EscapeSpeed), k)),
            (Some(sr), _) => Some((lerp(sr), None, k)),
            (None, None) if s_max < 1.0 => Some((omega_cap, Some(Limit::TorquerOmega), k)),
            (None, None) => None,
        };
    }
    let (mut omega, mut limited_by, safe_node) = match found {
        Some(f) => f,
        None => {
            let w_end = omega_at(end);
            let limit = if omega_cap <= w_end {
                Limit::TorquerOmega
            } else {
                Limit::TableCoverage
            };
            (w_end.min(omega_cap), Some(limit), end)
        }
    };

    let predict_at = |w: f32, m: f32| -> Result<HopValues, PlanError> {
        let at = locate(view, w, m, req.mu_r, g)?;
        interpolate(view, &at)
    };
    let safe = |w: f32| -> bool {
        w <= omega_cap
            && predict_at(w, mu).is_ok_and(|h| limits.speed_ok(h.speed_m_s, h.vx_m_s, h.vy_m_s))
    };
    if !safe(omega) {
        // Rounding put the solution just past a limit: bisect back toward a safe node.
        let mut lo = omega_at(safe_node);
        let mut hi = omega;
        for _ in 0..48 {
            let mid = 0.5 * (lo + hi);
            if safe(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        if !safe(lo) {
            return Err(PlanError::Limit(Limit::EscapeSpeed));
        }
        omega = lo;
        if limited_by.is_none() {
            limited_by = Some(Limit::EscapeSpeed);
        }
    }
    let h = predict_at(omega, mu)?;
    // A saturated plan that still reaches the distance (to f32 rounding) is not limited.
    if limited_by.is_some() && range_of(&h, g) >= d * (1.0 - 4.0 * f32::EPSILON) {
        limited_by = None;
    }

    // Range spread over μ ± σ, clamped to the table.
    let range_spread = {
        let (lo_axis, hi_axis) = view.axes().range(Axis::Mu).unwrap_or((mu, mu));
        let swept = view.axes().is_swept(Axis::Mu);
        let lo = (mu - sigma).max(lo_axis);
        let hi = (mu + sigma).min(hi_axis);
        let mu_clamped = swept && (mu - sigma < lo_axis || mu + sigma > hi_axis);
        match (predict_at(omega, lo), predict_at(omega, hi)) {
            (Ok(l), Ok(u)) => {
                let (r, rl, ru) = (range_of(&h, g), range_of(&l, g), range_of(&u, g));
                Some(RangeSpread {
                    low_m: r.min(rl).min(ru),
                    high_m: r.max(rl).max(ru),
                    mu_clamped,
                })
            }
            _ => None,
        }
    };

    let sign = req.direction.sign();
    Ok(HopPlan {
        omega_rad_s: sign * omega,
        theta_deg: sign * h.theta_deg,
        speed_m_s: h.speed_m_s,
        vx_m_s: sign * h.vx_m_s,
        vy_m_s: h.vy_m_s,
        range_m: range_of(&h, g),
        flight_time_s: 2.0 * h.vy_m_s / g,
        range_spread,
        limited_by,
        monotone,
        source: Source::Table,
    })
}

#[cfg(test)]
mod tests {
    use super::first_root;

    #[test]
    fn first_root_finds_the_first_crossing() {
        // s² − 0.25: crosses at 0.5.
        assert!((first_root(1.0, 0.0, -0.25, 1.0).unwrap() - 0.5).abs() < 1e-12);
        // Linear 2s − 1.
        assert_eq!(first_root(0.0, 2.0, -1.0, 1.0), Some(0.5));
        // Concave: −4s² + 4s − 0.75 has roots 0.25 and 0.75; the first is 0.25.
        assert!((first_root(-4.0, 4.0, -0.75, 1.0).unwrap() - 0.25).abs() < 1e-12);
        // Never reaches zero.
        assert_eq!(first_root(-1.0, 0.0, -1.0, 1.0), None);
        assert_eq!(first_root(0.0, -1.0, -1.0, 1.0), None);
        // Beyond s_max.
        assert_eq!(first_root(0.0, 1.0, -0.8, 0.5), None);
        // Already non-negative at 0.
        assert_eq!(first_root(5.0, 5.0, 0.0, 1.0), Some(0.0));
    }
}
