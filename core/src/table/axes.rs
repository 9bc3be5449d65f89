//! The table's four axes and the mapping between cell indices and coordinates.
//!
//! **Cell order.** Cells are stored with ω varying fastest, then μ, then μ_r, then g:
//!
//! `flat = i_ω + n_ω · (i_μ + n_μ · (i_μr + n_μr · i_g))`
//!
//! so consecutive cells share a settled bed (one bed per μ, μ_r, g and seed; DESIGN 4, issue 4).

use super::error::{AxesError, Axis, TableError};
use serde::{Deserialize, Serialize};

/// Longest axis a table may have.
pub const MAX_AXIS_LEN: usize = 32;

/// Values of one axis: strictly increasing, finite, non-empty.
pub type AxisValues = heapless::Vec<f32, MAX_AXIS_LEN>;

/// The validated axes of a table: torquer ω (rad/s), sand friction μ, rolling friction
/// μ_r and gravity g (m/s²).
///
/// Each axis is non-empty, finite and strictly increasing; an axis of length 1 is
/// "not swept": the table asserts that the result does not depend on it. ω > 0 (the
/// table covers hops toward +x; a negative ω is the mirror image), μ ≥ 0, μ_r ≥ 0, g > 0.
/// Once built, no lookup can panic.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Axes {
    omega: AxisValues,
    mu: AxisValues,
    mu_r: AxisValues,
    g: AxisValues,
}

/// The axes as they come off the wire, not yet validated.
#[derive(Deserialize)]
pub(crate) struct AxesWire {
    omega: AxisValues,
    mu: AxisValues,
    mu_r: AxisValues,
    g: AxisValues,
}

impl AxesWire {
    pub(crate) fn validate(self) -> Result<Axes, TableError> {
        Axes::new(&self.omega, &self.mu, &self.mu_r, &self.g)
    }
}

/// Integer position of a cell on the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct GridIndex {
    /// Index on the ω axis.
    pub omega: usize,
    /// Index on the μ axis.
    pub mu: usize,
    /// Index on the μ_r axis.
    pub mu_r: usize,
    /// Index on the g axis.
    pub g: usize,
}

/// Coordinates of a point of the grid (or of a query).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct GridPoint {
    /// Torquer speed, rad/s.
    pub omega_rad_s: f32,
    /// Sand friction.
    pub mu: f32,
    /// Rolling friction.
    pub mu_r: f32,
    /// Gravity, m/s².
    pub g_m_s2: f32,
}

fn check_axis(axis: Axis, v: &[f32]) -> Result<(), AxesError> {
    if v.is_empty() {
        return Err(AxesError::Empty(axis));
    }
    if v.len() > MAX_AXIS_LEN {
        return Err(AxesError::TooLong {
            axis,
            len: super::error::len_u32(v.len()),
        });
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(AxesError::NonFinite(axis));
    }
    if v.windows(2).any(|w| matches!(w, [a, b] if b <= a)) {
        return Err(AxesError::NotIncreasing(axis));
    }
    let lowest = v.first().copied().unwrap_or(0.0);
    let ok = match axis {
        Axis::Omega | Axis::G => lowest > 0.0,
        Axis::Mu | Axis::MuR => lowest >= 0.0,
    };
    if ok {
        Ok(())
    } else {
        Err(AxesError::OutOfDomain(axis))
    }
}

fn to_vec(v: &[f32]) -> AxisValues {
    // Length was checked against MAX_AXIS_LEN before, so nothing is dropped.
    v.iter().copied().take(MAX_AXIS_LEN).collect()
}

impl Axes {
    /// Validates and builds the axes.
    ///
    /// # Errors
    /// [`TableError::BadAxes`] naming the first offending axis (ω, μ, μ_r, g in order).
    ///
    /// # Examples
    /// ```
    /// use hop_core::table::Axes;
    /// let axes = Axes::new(&[500.0, 1000.0], &[0.1, 0.4, 0.7], &[0.2], &[1e-4]).unwrap();
    /// assert_eq!(axes.cell_count(), 6);
    /// assert!(Axes::new(&[1000.0, 500.0], &[0.1], &[0.2], &[1e-4]).is_err());
    /// ```
    pub fn new(omega: &[f32], mu: &[f32], mu_r: &[f32], g: &[f32]) -> Result<Axes, TableError> {
        check_axis(Axis::Omega, omega)?;
        check_axis(Axis::Mu, mu)?;
        check_axis(Axis::MuR, mu_r)?;
        check_axis(Axis::G, g)?;
        Ok(Axes {
            omega: to_vec(omega),
            mu: to_vec(mu),
            mu_r: to_vec(mu_r),
            g: to_vec(g),
        })
    }

    /// The empty placeholder of [`crate::table::Table::empty`]; not a valid set of axes.
    pub(crate) const fn empty() -> Axes {
        Axes {
            omega: heapless::Vec::new(),
            mu: heapless::Vec::new(),
            mu_r: heapless::Vec::new(),
            g: heapless::Vec::new(),
        }
    }

    /// The values of one axis.
    pub fn values(&self, axis: Axis) -> &[f32] {
        match axis {
            Axis::Omega => &self.omega,
            Axis::Mu => &self.mu,
            Axis::MuR => &self.mu_r,
            Axis::G => &self.g,
        }
    }

    /// Torquer speeds ω, rad/s.
    pub fn omega(&self) -> &[f32] {
        &self.omega
    }
    /// Sand frictions μ.
    pub fn mu(&self) -> &[f32] {
        &self.mu
    }
    /// Rolling frictions μ_r.
    pub fn mu_r(&self) -> &[f32] {
        &self.mu_r
    }
    /// Gravities g, m/s².
    pub fn g(&self) -> &[f32] {
        &self.g
    }

    /// Number of values on one axis.
    pub fn len(&self, axis: Axis) -> usize {
        self.values(axis).len()
    }

    /// True if the axis is swept (has more than one value).
    pub fn is_swept(&self, axis: Axis) -> bool {
        self.len(axis) > 1
    }

    /// Number of cells: the product of the four axis lengths (at most 32⁴, fits u32).
    pub fn cell_count(&self) -> usize {
        self.omega.len() * self.mu.len() * self.mu_r.len() * self.g.len()
    }

    /// Flat index of a grid position (ω fastest, see the module doc), or `None` if any
    /// index is out of its axis.
    pub fn flat_index(&self, i: GridIndex) -> Option<usize> {
        let (no, nm, nr, ng) = (
            self.omega.len(),
            self.mu.len(),
            self.mu_r.len(),
            self.g.len(),
        );
        if i.omega >= no || i.mu >= nm || i.mu_r >= nr || i.g >= ng {
            return None;
        }
        Some(i.omega + no * (i.mu + nm * (i.mu_r + nr * i.g)))
    }

    /// Grid position of a flat index, or `None` past the last cell.
    pub fn grid_index(&self, flat: usize) -> Option<GridIndex> {
        if flat >= self.cell_count() {
            return None;
        }
        let (no, nm, nr) = (self.omega.len(), self.mu.len(), self.mu_r.len());
        // The axes are non-empty here (cell_count > flat >= 0), so no division by zero.
        Some(GridIndex {
            omega: flat % no,
            mu: (flat / no) % nm,
            mu_r: (flat / (no * nm)) % nr,
            g: flat / (no * nm * nr),
        })
    }

    /// Coordinates of a grid position, or `None` if any index is out of its axis.
    pub fn point(&self, i: GridIndex) -> Option<GridPoint> {
        Some(GridPoint {
            omega_rad_s: *self.omega.get(i.omega)?,
            mu: *self.mu.get(i.mu)?,
            mu_r: *self.mu_r.get(i.mu_r)?,
            g_m_s2: *self.g.get(i.g)?,
        })
    }

    /// Lowest and highest value of an axis (`None` only for the empty placeholder).
    pub fn range(&self, axis: Axis) -> Option<(f32, f32)> {
        let v = self.values(axis);
        Some((*v.first()?, *v.last()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes() -> Axes {
        Axes::new(
            &[100.0, 200.0, 300.0],
            &[0.1, 0.5],
            &[0.1, 0.2, 0.3, 0.4],
            &[1e-4],
        )
        .unwrap()
    }

    #[test]
    fn flat_index_is_omega_fastest_and_inverts() {
        let a = axes();
        assert_eq!(a.cell_count(), 24);
        let i = GridIndex {
            omega: 1,
            mu: 0,
            mu_r: 0,
            g: 0,
        };
        assert_eq!(a.flat_index(i), Some(1));
        let i = GridIndex {
            omega: 0,
            mu: 1,
            mu_r: 0,
            g: 0,
        };
        assert_eq!(a.flat_index(i), Some(3));
        let i = GridIndex {
            omega: 0,
            mu: 0,
            mu_r: 1,
            g: 0,
        };
        assert_eq!(a.flat_index(i), Some(6));
        for flat in 0..24 {
            let gi = a.grid_index(flat).unwrap();
            assert_eq!(a.flat_index(gi), Some(flat));
        }
        assert_eq!(a.grid_index(24), None);
        let off = GridIndex {
            omega: 3,
            mu: 0,
            mu_r: 0,
            g: 0,
        };
        assert_eq!(a.flat_index(off), None);
        assert_eq!(a.point(off), None);
        let p = a
            .point(GridIndex {
                omega: 2,
                mu: 1,
                mu_r: 3,
                g: 0,
            })
            .unwrap();
        assert_eq!(
            (p.omega_rad_s, p.mu, p.mu_r, p.g_m_s2),
            (300.0, 0.5, 0.4, 1e-4)
        );
    }

    #[test]
    fn bad_axes_are_refused_with_the_axis_named() {
        let ok = [1.0f32];
        let e = |o: &[f32], m: &[f32], r: &[f32], g: &[f32]| Axes::new(o, m, r, g).unwrap_err();
        assert_eq!(
            e(&[], &ok, &ok, &ok),
            TableError::BadAxes(AxesError::Empty(Axis::Omega))
        );
        assert_eq!(
            e(&ok, &[0.5, 0.5], &ok, &ok),
            TableError::BadAxes(AxesError::NotIncreasing(Axis::Mu))
        );
        assert_eq!(
            e(&ok, &[0.5, 0.2], &ok, &ok),
            TableError::BadAxes(AxesError::NotIncreasing(Axis::Mu))
        );
        assert_eq!(
            e(&ok, &ok, &[f32::NAN], &ok),
            TableError::BadAxes(AxesError::NonFinite(Axis::MuR))
        );
        assert_eq!(
            e(&ok, &ok, &ok, &[0.0]),
            TableError::BadAxes(AxesError::OutOfDomain(Axis::G))
        );
        assert_eq!(
            e(&[-5.0, 1.0], &ok, &ok, &ok),
            TableError::BadAxes(AxesError::OutOfDomain(Axis::Omega))
        );
        let long = [0.0f32; 33].map(|_| 0.0);
        let mut inc = long;
        for (k, x) in inc.iter_mut().enumerate() {
            *x = k as f32 + 1.0;
        }
        assert_eq!(
            e(&ok, &inc, &ok, &ok),
            TableError::BadAxes(AxesError::TooLong {
                axis: Axis::Mu,
                len: 33
            })
        );
    }
}
