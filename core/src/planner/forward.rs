//! Forward query: multilinear interpolation of the table (no extrapolation).

use super::types::{ForwardQuery, Input, PlanError, Prediction, Source, finite, positive};
use crate::table::{Axis, GridIndex, HopValues, TableView};

/// Position of a query on one axis: lower index and fraction toward the next value.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bracket {
    pub(crate) lower: usize,
    pub(crate) t: f32,
    /// False for an unswept axis (one value): only the lower corner exists.
    pub(crate) swept: bool,
}

/// Finds the bracket of `x` on an axis; an unswept axis ignores `x`.
///
/// At a grid value the fraction is exactly 0 (or exactly 1 at the last value), so
/// interpolation there returns the cell's value bit for bit.
pub(crate) fn bracket(view: &TableView<'_>, axis: Axis, x: f32) -> Result<Bracket, PlanError> {
    let v = view.axes().values(axis);
    let (Some(&lo), Some(&hi)) = (v.first(), v.last()) else {
        return Err(PlanError::Uninformative);
    };
    if v.len() == 1 {
        return Ok(Bracket {
            lower: 0,
            t: 0.0,
            swept: false,
        });
    }
    if !(x >= lo && x <= hi) {
        return Err(PlanError::OutOfRange {
            axis,
            value: x,
            min: lo,
            max: hi,
        });
    }
    // Largest i ≤ n − 2 with v[i] ≤ x (partition_point: the first index with v > x).
    let above = v.partition_point(|&a| a <= x);
    let lower = above.saturating_sub(1).min(v.len() - 2);
    let (Some(&a), Some(&b)) = (v.get(lower), v.get(lower + 1)) else {
        return Err(PlanError::Uninformative);
    };
    let t = if x == a { 0.0 } else { (x - a) / (b - a) };
    Ok(Bracket {
        lower,
        t,
        swept: true,
    })
}

/// A point on the grid as brackets on the four axes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Locus {
    pub(crate) b: [Bracket; 4],
}

/// Brackets a (|ω|, μ, μ_r, g) query; μ_r `None` is allowed on an unswept axis.
pub(crate) fn locate(
    view: &TableView<'_>,
    omega_abs: f32,
    mu: f32,
    mu_r: Option<f32>,
    g: f32,
) -> Result<Locus, PlanError> {
    let mu_r = match mu_r {
        Some(r) => finite(r, Input::MuR)?,
        None if view.axes().is_swept(Axis::MuR) => return Err(PlanError::MissingInput(Axis::MuR)),
        None => 0.0,
    };
    Ok(Locus {
        b: [
            bracket(view, Axis::Omega, omega_abs)?,
            bracket(view, Axis::Mu, mu)?,
            bracket(view, Axis::MuR, mu_r)?,
            bracket(view, Axis::G, g)?,
        ],
    })
}

/// Interpolates θ, v, v_x, v_y at a locus (table frame, ω > 0).
///
/// Corners of zero weight are skipped, so a query on a grid line does not need the
/// cells beyond it. A corner with weight that holds no hop is reported.
pub(crate) fn interpolate(view: &TableView<'_>, at: &Locus) -> Result<HopValues, PlanError> {
    let mut acc = HopValues {
        theta_deg: 0.0,
        speed_m_s: 0.0,
        vx_m_s: 0.0,
        vy_m_s: 0.0,
    };
    for corner in 0u32..16 {
        let mut w = 1.0f32;
        let mut idx = [0usize; 4];
        let mut skip = false;
        for ((k, br), slot) in at.b.iter().enumerate().zip(idx.iter_mut()) {
            let upper = corner & (1 << k) != 0;
            if upper && !br.swept {
                skip = true;
                break;
            }
            w *= if upper { br.t } else { 1.0 - br.t };
            *slot = br.lower + usize::from(upper);
        }
        if skip || w == 0.0 {
            continue;
        }
        let [omega, mu, mu_r, g] = idx;
        let gi = GridIndex { omega, mu, mu_r, g };
        let cell = view.cell_at(gi).ok_or(PlanError::Uninformative)?;
        let Some(h) = cell.hop_values() else {
            let index = view
                .axes()
                .flat_index(gi)
                .and_then(|i| u32::try_from(i).ok())
                .unwrap_or(u32::MAX);
            return Err(PlanError::InvalidCell {
                index,
                validity: cell.validity,
            });
        };
        acc.theta_deg += w * h.theta_deg;
        acc.speed_m_s += w * h.speed_m_s;
        acc.vx_m_s += w * h.vx_m_s;
        acc.vy_m_s += w * h.vy_m_s;
    }
    Ok(acc)
}

/// Forward prediction from the table, mirrored for ω < 0.
pub(crate) fn predict(view: &TableView<'_>, q: &ForwardQuery) -> Result<Prediction, PlanError> {
    let omega = finite(q.omega_rad_s, Input::Omega)?;
    let mu = finite(q.mu, Input::Mu)?;
    let g = positive(q.g_m_s2, Input::Gravity)?;
    let locus = locate(view, libm::fabsf(omega), mu, q.mu_r, g)?;
    let h = interpolate(view, &locus)?;
    let sign = if omega < 0.0 { -1.0 } else { 1.0 };
    Ok(Prediction {
        omega_rad_s: omega,
        theta_deg: sign * h.theta_deg,
        speed_m_s: h.speed_m_s,
        vx_m_s: sign * h.vx_m_s,
        vy_m_s: h.vy_m_s,
        source: Source::Table,
    })
}
