//! The clumped rover (DESIGN §2.1): the rover's contact surface as N rigidly joined spheres
//! of the sand's mean radius r on its outline, beside the smooth rounded square.
//!
//! The sphere centres lie on the *centre path*, the cube's outline moved inwards by r: a
//! square of half side h_p = a/2 − max(r_c, r) whose corners are rounded with radius
//! ρ = max(r_c − r, 0). The spheres' outer envelope is then the rounded square of half
//! inner side h_p and corner radius ρ + r = max(r_c, r): the cube's outline whenever
//! r ≤ r_c (the study's r = 0.63 mm, r_c = 1 mm).
//!
//! Sphere k sits at arc length k Δ along the path, Δ = P/N with P = 8 h_p + 2πρ, starting
//! at the diagonal of the bottom-left corner and running counter-clockwise. N is a multiple
//! of 4, so every corner carries a sphere on its diagonal and the clump has the square's
//! symmetry (a hop with −ω mirrors one with ω). No position is stored: a centre is
//! computed from k when it is needed ([`Clump::centre`]), and a sand sphere finds the few
//! clump spheres it may touch from its nearest path parameter ([`Clump::nearest`]).

use super::RoverParams;
use crate::contact::ContactHistory;
use crate::contact::store::MAX_ROVER_SPHERES;
use crate::error::{Capacity, CapacityError, ParamError};
use crate::math::{Real, Vec2, lit};

/// The rover's contact surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[serde(rename_all = "snake_case")]
pub enum RoverShape {
    /// The rounded square with a smooth surface (the default).
    #[default]
    Smooth,
    /// N spheres of the sand's mean radius on the outline; `spheres: None` picks the count
    /// at which neighbours touch ([`ClumpLayout::default_count`]).
    Clump {
        /// N, a multiple of 4 (or `None` for the default).
        spheres: Option<u32>,
    },
}

impl RoverShape {
    /// True for the smooth rover.
    pub fn is_smooth(&self) -> bool {
        *self == RoverShape::Smooth
    }
}

/// Fewest and most sphere centres per sphere radius of spacing along the centre path:
/// Δ ∈ [r, 3 r]. At 3 r (1.5 diameters) the gap between neighbours is one radius, narrower
/// than the smallest sand sphere (diameter 1.8 r̄), so the skin stays closed; below r
/// neighbours would overlap by more than a radius and a grain could touch many at once.
pub const CLUMP_SPACING: (f64, f64) = (1.0, 3.0);

/// The clump's layout in full precision (what a rover with [`RoverShape::Clump`] and a
/// sand of mean radius r is made of).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClumpLayout {
    /// Number of spheres N.
    pub count: u32,
    /// Sphere radius r (m): the sand's mean radius.
    pub radius: f64,
    /// Half side of the square the centre path rounds, h_p = a/2 − max(r_c, r) (m).
    pub half_inner: f64,
    /// Radius of the centre path's corner arcs, ρ = max(r_c − r, 0) (m).
    pub arc_radius: f64,
    /// Length of the centre path, P = 8 h_p + 2πρ (m).
    pub perimeter: f64,
    /// Spacing of neighbouring centres along the path, Δ = P/N (m).
    pub spacing: f64,
}

impl ClumpLayout {
    /// The centre path of `rover` for spheres of radius `radius`: (h_p, ρ, P).
    fn path(rover: &RoverParams, radius: f64) -> (f64, f64, f64) {
        let h = 0.5 * rover.side - rover.corner_radius.max(radius);
        let rho = (rover.corner_radius - radius).max(0.0);
        (h, rho, 8.0 * h + 2.0 * core::f64::consts::PI * rho)
    }

    /// The default count: the smallest multiple of 4 whose spacing is at most one
    /// diameter (neighbours touch, or overlap by a few µm), 4 ⌈P / (8 r)⌉.
    pub fn default_count(rover: &RoverParams, radius: f64) -> f64 {
        let (_, _, p) = Self::path(rover, radius);
        4.0 * libm::ceil(p / (8.0 * radius))
    }

    /// The layout of `rover` on sand of mean radius `radius`, or `None` for a smooth rover.
    ///
    /// # Errors
    /// [`crate::rover::RoverError::SandRadius`] for a bad radius; [`crate::rover::RoverError::ClumpSpheres`] for a count
    /// that is not a positive multiple of 4, above [`MAX_ROVER_SPHERES`], or spacing the
    /// spheres outside [`CLUMP_SPACING`] radii, or spheres too large for the rover
    /// (r ≥ a/2); the rover's own errors first.
    pub fn new(rover: &RoverParams, radius: f64) -> Result<Option<Self>, ParamError> {
        rover.validate()?;
        let RoverShape::Clump { spheres } = rover.shape else {
            return Ok(None);
        };
        if !(radius.is_finite() && radius > 0.0) {
            return Err(super::RoverError::SandRadius.into());
        }
        let (h, rho, p) = Self::path(rover, radius);
        if !(h > 0.0 && p.is_finite()) {
            return Err(ParamError::Rover(super::RoverError::ClumpSpheres));
        }
        let n = match spheres {
            Some(n) => n as f64,
            None => Self::default_count(rover, radius),
        };
        let spacing = p / n;
        let (lo, hi) = CLUMP_SPACING;
        let fits = n >= 4.0
            && n <= MAX_ROVER_SPHERES as f64
            && libm::fmod(n, 4.0) == 0.0
            && spacing >= lo * radius
            && spacing <= hi * radius;
        if !fits {
            return Err(ParamError::Rover(super::RoverError::ClumpSpheres));
        }
        Ok(Some(ClumpLayout {
            count: n as u32,
            radius,
            half_inner: h,
            arc_radius: rho,
            perimeter: p,
            spacing,
        }))
    }

    /// Body-frame centre of sphere `k` (f64; the engine's [`Clump::centre`] in full
    /// precision), for plots and tests.
    pub fn centre(&self, k: u32) -> Vec2<f64> {
        Clump::<f64>::from_layout(self).centre(k)
    }
}

/// The clump as a rover body carries it, in the engine's precision (all zero: no clump,
/// the smooth rover).
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable)]
pub struct Clump<R: Real> {
    /// Number of spheres N (0: the smooth rover).
    pub count: u32,
    /// Spheres per quarter of the path, N/4.
    pub per_quarter: u32,
    /// Sphere radius r (m).
    pub radius: R,
    /// Half side h_p of the square the centre path rounds (m).
    pub half_inner: R,
    /// Radius ρ of the path's corner arcs (m).
    pub arc_radius: R,
    /// Arc length of half a corner arc, ρπ/4 (m).
    pub half_arc: R,
    /// Length of a quarter of the path, from one corner's diagonal to the next, P/4 (m).
    pub quarter: R,
    /// Spacing Δ of neighbouring centres along the path (m).
    pub spacing: R,
}

impl<R: Real> Clump<R> {
    /// No clump.
    pub const NONE: Self = Clump {
        count: 0,
        per_quarter: 0,
        radius: R::ZERO,
        half_inner: R::ZERO,
        arc_radius: R::ZERO,
        half_arc: R::ZERO,
        quarter: R::ZERO,
        spacing: R::ZERO,
    };

    /// The clump of `layout` in precision `R` (every constant rounded once from f64).
    pub fn from_layout(layout: &ClumpLayout) -> Self {
        let per_quarter = layout.count / 4;
        let quarter = 0.25 * layout.perimeter;
        Clump {
            count: per_quarter * 4,
            per_quarter,
            radius: lit(layout.radius),
            half_inner: lit(layout.half_inner),
            arc_radius: lit(layout.arc_radius),
            half_arc: lit(layout.arc_radius * core::f64::consts::FRAC_PI_4),
            quarter: lit(quarter),
            spacing: lit(quarter / per_quarter.max(1) as f64),
        }
    }

    /// True for a clumped rover.
    #[inline]
    pub fn is_clump(&self) -> bool {
        self.count > 0
    }

    /// Body-frame centre of sphere `k` (taken modulo N): the point at arc length
    /// (k mod N/4) Δ along quarter ⌊k / (N/4)⌋ of the path. Quarter 0 runs from the
    /// bottom-left corner's diagonal along the bottom side to the bottom-right corner's
    /// diagonal; quarter q is quarter 0 turned by q × 90° counter-clockwise.
    pub fn centre(&self, k: u32) -> Vec2<R> {
        let m = self.per_quarter.max(1);
        let q = (k / m) % 4;
        let u = R::from_u32(k % m) * self.spacing;
        let (h, rho) = (self.half_inner, self.arc_radius);
        let straight = self.half_arc + R::TWO * h;
        let p = if u < self.half_arc {
            // On the bottom-left corner's arc, from its diagonal (225°) towards 270°.
            let phi = lit::<R>(1.25 * core::f64::consts::PI) + u / rho;
            Vec2::new(-h + rho * phi.cos(), -h + rho * phi.sin())
        } else if u < straight {
            Vec2::new(-h + (u - self.half_arc), -h - rho)
        } else {
            // On the bottom-right corner's arc, from 270° towards its diagonal (315°).
            let phi = lit::<R>(1.5 * core::f64::consts::PI) + (u - straight) / rho;
            Vec2::new(h + rho * phi.cos(), -h + rho * phi.sin())
        };
        match q {
            0 => p,
            1 => Vec2::new(-p.y, p.x),
            2 => Vec2::new(-p.x, -p.y),
            _ => Vec2::new(p.y, -p.x),
        }
    }

    /// Index of the clump sphere nearest along the path to the body-frame point `q`, from
    /// q's projection on its quarter's straight side (clamped to the quarter; on a corner
    /// arc the parameter is off by at most ρπ/4, which [`Self::window`] allows for).
    pub fn nearest(&self, q: &Vec2<R>) -> u32 {
        // The quarter whose side faces q (bottom, right, top, left), and q's coordinate
        // along that side in the direction of travel.
        let (quarter, along) = if q.y <= -q.x.abs() {
            (0u32, q.x)
        } else if q.x >= q.y.abs() {
            (1, q.y)
        } else if q.y >= q.x.abs() {
            (2, -q.x)
        } else {
            (3, -q.y)
        };
        let u = (along + self.half_inner + self.half_arc).clamp_to(R::ZERO, self.quarter);
        let s = R::from_u32(quarter * self.per_quarter) + u / self.spacing;
        (s + R::HALF).floor().to_u32_sat() % self.count.max(1)
    }

    /// How many clump spheres on each side of [`Self::nearest`] can touch a body within
    /// `reach` (= r + its radius) of their centres: a sphere within reach of q lies within
    /// 2 × reach of q's nearest path point, and the path turns by at most 90° at a corner,
    /// so within 2√2 × reach of it along the path; plus the parameter's error ρπ/4 and
    /// half a spacing for the rounding. At most (N − 1)/2, so no sphere is visited twice.
    pub fn window(&self, reach: R) -> u32 {
        let along = lit::<R>(2.0 * core::f64::consts::SQRT_2) * reach + self.half_arc;
        let w = (along / self.spacing + R::HALF).floor().to_u32_sat() + 1;
        w.min(self.count.saturating_sub(1) / 2)
    }

    /// Distance² from the body-frame point `q` to the square of half side h_p the path
    /// rounds, and whether q lies inside the path (a sand centre there has passed through
    /// the skin).
    #[inline]
    pub fn path_distance_sq(&self, q: &Vec2<R>) -> (R, bool) {
        let h = self.half_inner;
        let e = Vec2::new(q.x - q.x.clamp_to(-h, h), q.y - q.y.clamp_to(-h, h));
        let d2 = e.dot(&e);
        let inside = (q.x.abs() <= h && q.y.abs() <= h) || d2 < self.arc_radius * self.arc_radius;
        (d2, inside)
    }
}

/// Most wall contacts a clumped rover's spheres may hold at once: a face resting on the
/// floor touches it with one side's spheres (≈ 2 h_p / Δ + 1: 39 for the default clump,
/// 76 at the smallest spacing), a few more at the corners. More is
/// [`Capacity::RoverContacts`].
pub const CLUMP_WALL_CONTACTS: usize = 96;

/// Histories of a clumped rover's wall contacts, in fixed memory: the live contacts of
/// the last evaluation in increasing code order, code = k × 3 + wall index (the order in
/// which the evaluation visits them).
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Zeroable)]
pub struct ClumpWalls<R: Real> {
    /// Contacts in use.
    pub len: u32,
    /// Code of each contact, k × 3 + wall index.
    pub codes: [u16; CLUMP_WALL_CONTACTS],
    /// History of each contact.
    pub history: [ContactHistory<R>; CLUMP_WALL_CONTACTS],
}

impl<R: Real> Default for ClumpWalls<R> {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl<R: Real> ClumpWalls<R> {
    /// No contacts.
    pub const EMPTY: Self = ClumpWalls {
        len: 0,
        codes: [0; CLUMP_WALL_CONTACTS],
        history: [ContactHistory::NEW; CLUMP_WALL_CONTACTS],
    };

    /// The live contacts as (code, history).
    pub fn iter(&self) -> impl Iterator<Item = (u16, &ContactHistory<R>)> + '_ {
        self.codes
            .iter()
            .copied()
            .zip(self.history.iter())
            .take(self.len as usize)
    }

    /// True if any sphere touches a side wall (wall index 1 or 2).
    pub fn touches_side_wall(&self) -> bool {
        self.iter().any(|(c, _)| c % 3 != 0)
    }

    /// Append a contact (codes must come in increasing order) and return its history.
    ///
    /// # Errors
    /// [`Capacity::RoverContacts`] when the table is full.
    pub fn push(
        &mut self,
        code: u16,
        history: ContactHistory<R>,
    ) -> Result<&mut ContactHistory<R>, CapacityError> {
        let full = CapacityError {
            what: Capacity::RoverContacts,
            limit: CLUMP_WALL_CONTACTS as u32,
        };
        let i = self.len as usize;
        let (Some(c), Some(h)) = (self.codes.get_mut(i), self.history.get_mut(i)) else {
            return Err(full);
        };
        *c = code;
        *h = history;
        self.len += 1;
        Ok(h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;

    fn study_clump(spheres: Option<u32>) -> RoverParams {
        RoverParams {
            shape: RoverShape::Clump { spheres },
            ..RoverParams::study(Material::sand(0.5, 0.2))
        }
    }

    #[test]
    fn the_default_clump_has_touching_neighbours_and_a_sphere_on_every_corner() {
        let l = ClumpLayout::new(&study_clump(None), 6.3e-4)
            .unwrap()
            .unwrap();
        assert_eq!(l.count, 156);
        assert!((l.half_inner - 0.024).abs() < 1e-15);
        assert!((l.arc_radius - 3.7e-4).abs() < 1e-15);
        assert!(l.spacing <= 2.0 * l.radius && l.spacing > 0.98 * 2.0 * l.radius);
        // Corner spheres on the diagonals, at r from the cube's corner arc.
        let c = Clump::<f64>::from_layout(&l);
        let d = 0.024 + 3.7e-4 * core::f64::consts::FRAC_1_SQRT_2;
        for (k, (sx, sy)) in [
            (0, (-1.0, -1.0)),
            (39, (1.0, -1.0)),
            (78, (1.0, 1.0)),
            (117, (-1.0, 1.0)),
        ] {
            let p = c.centre(k);
            assert!(
                (p.x - sx * d).abs() < 1e-12 && (p.y - sy * d).abs() < 1e-12,
                "{k}: {p:?}"
            );
        }
        assert!(
            ClumpLayout::new(&RoverParams::study(Material::sand(0.5, 0.2)), 6.3e-4)
                .unwrap()
                .is_none()
        );
    }

    #[test]
    fn bad_counts_are_refused() {
        for n in [0, 3, 101, 102, 100, 312, 2048] {
            assert_eq!(
                ClumpLayout::new(&study_clump(Some(n)), 6.3e-4),
                Err(ParamError::Rover(crate::rover::RoverError::ClumpSpheres)),
                "{n}"
            );
        }
        for n in [104, 156, 200, 308] {
            assert!(
                ClumpLayout::new(&study_clump(Some(n)), 6.3e-4).is_ok(),
                "{n}"
            );
        }
        assert_eq!(
            ClumpLayout::new(&study_clump(None), f64::NAN),
            Err(ParamError::Rover(crate::rover::RoverError::SandRadius))
        );
        assert_eq!(
            ClumpLayout::new(&study_clump(None), 0.03),
            Err(ParamError::Rover(crate::rover::RoverError::ClumpSpheres))
        );
    }

    /// The candidate window holds every clump sphere within reach, for points all round the
    /// rover (brute force over all N).
    #[test]
    fn the_window_finds_every_sphere_within_reach() {
        for n in [None, Some(104), Some(308)] {
            let l = ClumpLayout::new(&study_clump(n), 6.3e-4).unwrap().unwrap();
            let c = Clump::<f64>::from_layout(&l);
            for ri in [0.9 * 6.3e-4, 1.1 * 6.3e-4, 3.3 * 6.3e-4] {
                let reach = c.radius + ri;
                let w = c.window(reach);
                for a in 0..3600 {
                    let t = a as f64 * core::f64::consts::PI / 1800.0;
                    for rr in [0.0245, 0.025, 0.0255, 0.026, 0.0262, 0.0345, 0.0352, 0.036] {
                        let q = Vec2::new(rr * t.cos(), rr * t.sin());
                        let k0 = c.nearest(&q);
                        for k in 0..c.count {
                            let d = c.centre(k) - q;
                            if crate::math::norm(&d) < reach {
                                let off = (k + c.count - k0) % c.count;
                                let off = off.min(c.count - off);
                                assert!(off <= w, "n={n:?} k={k} k0={k0} w={w} q={q:?}");
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_wall_table_is_full_at_its_capacity() {
        let mut t = ClumpWalls::<f32>::EMPTY;
        for k in 0..CLUMP_WALL_CONTACTS {
            t.push(k as u16 * 3, ContactHistory::NEW).unwrap();
        }
        assert!(!t.touches_side_wall());
        assert_eq!(
            t.push(9999, ContactHistory::NEW).unwrap_err(),
            CapacityError {
                what: Capacity::RoverContacts,
                limit: CLUMP_WALL_CONTACTS as u32
            }
        );
        let mut side = ClumpWalls::<f64>::EMPTY;
        side.push(3 * 7 + 2, ContactHistory::NEW).unwrap();
        assert!(side.touches_side_wall());
    }
}
