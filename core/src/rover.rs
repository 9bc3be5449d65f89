//! The rover: a rigid rounded square of side a (corners of radius r_c) simulated as its
//! slab one mean sphere diameter d thick (DESIGN §2.1), and its torquer (DESIGN §2.5).
//!
//! Inputs are the full rover's values; the slab carries M d/a, I = (M d/a) a²/6 and a
//! wheel of inertia I_w d/a. Velocities and angles are those of the full cube.
//!
//! The contact surface is the smooth rounded square, or ([`RoverShape::Clump`]) N spheres
//! of the sand's size on the outline ([`clump`]); mass, inertia and torquer are the same.

pub mod clump;

pub use clump::{CLUMP_WALL_CONTACTS, Clump, ClumpLayout, ClumpWalls, RoverShape};

use crate::contact::geometry::RoundedSquare;
use crate::contact::{ContactHistory, PairLaw};
use crate::error::ParamError;
use crate::material::Material;
use crate::math::{Real, Vec2, lit};
use crate::range::{Range, RangeError};

/// Side a of the rover's cube: the mission's 5 cm rover, and bodies from 2 to 20 cm
/// (DESIGN §2.8); the bed must also be wider than the circle it sweeps.
pub static ROVER_SIDE: Range = Range::closed("rover side a", "m", 0.02, 0.2);
/// Mass M of the rover: 0.1 to 10 kg about the mission's 1 kg.
pub static ROVER_MASS: Range = Range::closed("rover mass M", "kg", 0.1, 10.0);
/// Corner radius r_c of the rover (the mission's 1 mm); it must also stay below a/2.
pub static CORNER_RADIUS: Range = Range::closed("rover corner radius r_c", "m", 1.0e-4, 0.01);
/// Magnitude |ω| of the commanded wheel speed (its sign is the hop direction): from a
/// wheel that barely turns the rover at 10⁻⁶ m/s² (10 rad/s) to beyond any reaction
/// wheel of its size (10⁴ rad/s, 95 000 rpm; the study sweeps 500–2000).
pub static TORQUER_SPEED: Range = Range::closed("torquer speed |ω|", "rad/s", 10.0, 1.0e4);
/// Wheel inertia I_w (the mission's 5 × 10⁻⁵ kg m²).
pub static WHEEL_INERTIA: Range = Range::closed("wheel inertia I_w", "kg m²", 1.0e-7, 1.0e-2);
/// Spin-up time t_s of the wheel (the mission's 10 ms): from 0.1 ms to 1 s.
pub static SPIN_UP_TIME: Range = Range::closed("spin-up time t_s", "s", 1.0e-4, 1.0);

/// Bits of [`RoverBody::wall_live`] for corner contacts with the left or right wall
/// (index corner × 3 + wall, walls 1 and 2).
pub const SIDE_WALL_CONTACTS: u32 = 0b110_110_110_110;

/// An invalid rover, torquer or rover placement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum RoverError {
    /// The rover's dimensions or mass are invalid (non-positive, NaN, corner too large).
    Dimensions,
    /// A clumped rover's sphere count is refused: it must be a positive multiple of 4, at
    /// most [`crate::contact::store::MAX_ROVER_SPHERES`], and space the spheres' centres
    /// between one radius and three radii (1.5 diameters) apart along the outline
    /// (DESIGN §2.1); the spheres must also be smaller than half the side.
    ClumpSpheres,
    /// The torquer's parameters are invalid (zero or NaN ω, non-positive inertia or
    /// spin-up time).
    Torquer,
    /// The radius of the sand the rover is built for must be finite and > 0.
    SandRadius,
    /// The rover does not fit in the bed's box.
    WiderThanBed,
    /// The call needs a placed rover and none is (e.g. starting the torquer).
    NotPlaced,
    /// The call needs a world without a rover and one is placed (e.g. mirroring a bed).
    Placed,
}

impl core::fmt::Display for RoverError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            RoverError::Dimensions => {
                "rover side, mass and corner radius must be finite and positive"
            }
            RoverError::ClumpSpheres => {
                "clumped rover: the sphere count must be a multiple of 4 (at most 1024) spacing the spheres between 0.5 and 1.5 diameters apart along the outline"
            }
            RoverError::Torquer => {
                "torquer speed must be finite and non-zero, inertia and spin-up time positive"
            }
            RoverError::SandRadius => "sphere radius must be finite and positive",
            RoverError::WiderThanBed => "the rover is wider than the bed",
            RoverError::NotPlaced => "no rover is placed",
            RoverError::Placed => "a rover is placed (mirror the bed before placing it)",
        })
    }
}

impl core::error::Error for RoverError {}

/// The rover's body, full-size values (DESIGN §2.7).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RoverParams {
    /// Side a of the cube (m).
    pub side: f64,
    /// Mass M of the cube (kg).
    pub mass: f64,
    /// Radius r_c of the rounded corners (m).
    pub corner_radius: f64,
    /// Surface material (default: the sand's).
    pub material: Material,
    /// Contact surface: smooth (the default) or a clump of spheres. Left out of the JSON
    /// form when smooth, so that the smooth rover's parameters keep their form (and the
    /// hashes made of it).
    #[serde(default, skip_serializing_if = "RoverShape::is_smooth")]
    pub shape: RoverShape,
}

impl RoverParams {
    /// The study's rover: a = 0.05 m, M = 1 kg, r_c = 1 mm, skin of the given material.
    pub const fn study(material: Material) -> Self {
        RoverParams {
            side: 0.05,
            mass: 1.0,
            corner_radius: 1.0e-3,
            material,
            shape: RoverShape::Smooth,
        }
    }

    /// This rover with the contact surface `shape`.
    #[must_use]
    pub const fn with_shape(self, shape: RoverShape) -> Self {
        RoverParams { shape, ..self }
    }

    /// Radius of the rover's circumscribed circle, (a/2 − r_c)√2 + r_c (m): it fits a box
    /// of width W, centred, when W ≥ 2 × this.
    pub fn bound_radius(&self) -> f64 {
        (0.5 * self.side - self.corner_radius) * core::f64::consts::SQRT_2 + self.corner_radius
    }

    /// Check the body.
    ///
    /// # Errors
    /// [`crate::rover::RoverError::Dimensions`] for non-positive or non-finite values or r_c ≥ a/2.
    pub fn validate(&self) -> Result<(), ParamError> {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if !(ok(self.side)
            && ok(self.mass)
            && ok(self.corner_radius)
            && self.corner_radius < 0.5 * self.side)
        {
            return Err(ParamError::Rover(RoverError::Dimensions));
        }
        if let RoverShape::Clump { spheres: Some(n) } = self.shape
            && !(n >= 4 && n % 4 == 0 && n as usize <= crate::contact::store::MAX_ROVER_SPHERES)
        {
            return Err(ParamError::Rover(RoverError::ClumpSpheres));
        }
        Ok(self.material.validate()?)
    }

    /// Check side, mass, corner radius and skin material against their ranges
    /// (DESIGN §2.8).
    ///
    /// # Errors
    /// The first quantity outside its range.
    pub fn check_ranges(&self) -> Result<(), RangeError> {
        ROVER_SIDE.check(self.side)?;
        ROVER_MASS.check(self.mass)?;
        CORNER_RADIUS.check(self.corner_radius)?;
        self.material.check_ranges()
    }
}

/// The internal torquer (reaction wheel), full-size values.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TorquerParams {
    /// Wheel inertia I_w (kg m²).
    pub wheel_inertia: f64,
    /// Spin-up time t_s (s).
    pub spin_up_time: f64,
    /// Commanded wheel speed ω (rad/s); its sign sets the hop direction.
    pub omega: f64,
}

impl TorquerParams {
    /// DESIGN §2.7: I_w = 5e-5 kg m², t_s = 10 ms, at speed `omega`.
    pub const fn study(omega: f64) -> Self {
        TorquerParams {
            wheel_inertia: 5.0e-5,
            spin_up_time: 0.01,
            omega,
        }
    }

    /// Check the torquer.
    ///
    /// # Errors
    /// [`crate::rover::RoverError::Torquer`] for ω = 0 or non-finite, or non-positive I_w or t_s.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(self.omega.is_finite() && self.omega != 0.0) {
            return Err(ParamError::Rover(RoverError::Torquer));
        }
        if !(self.wheel_inertia.is_finite() && self.wheel_inertia > 0.0) {
            return Err(ParamError::Rover(RoverError::Torquer));
        }
        if !(self.spin_up_time.is_finite() && self.spin_up_time > 0.0) {
            return Err(ParamError::Rover(RoverError::Torquer));
        }
        Ok(())
    }

    /// Check |ω|, I_w and t_s against their ranges (DESIGN §2.8).
    ///
    /// # Errors
    /// The first quantity outside its range (for ω, the error carries the signed value).
    pub fn check_ranges(&self) -> Result<(), RangeError> {
        TORQUER_SPEED
            .check(libm::fabs(self.omega))
            .map_err(|e| RangeError {
                value: self.omega,
                ..e
            })?;
        WHEEL_INERTIA.check(self.wheel_inertia)?;
        SPIN_UP_TIME.check(self.spin_up_time)?;
        Ok(())
    }

    /// Total angular impulse the wheel takes, I_w ω (full rover, N m s).
    pub fn angular_impulse(&self) -> f64 {
        self.wheel_inertia * self.omega
    }
}

/// The rover slab in a world: rigid-body state, derived constants and torquer state.
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Zeroable)]
pub struct RoverBody<R: Real> {
    /// Present in the world.
    pub enabled: bool,
    /// Centre of mass (m).
    pub pos: Vec2<R>,
    /// Velocity of the centre of mass (m/s).
    pub vel: Vec2<R>,
    /// Rotation angle about z (rad).
    pub angle: R,
    /// Angular velocity of the body (rad/s).
    pub omega: R,
    /// Force of the last evaluation (N, slab).
    pub force: Vec2<R>,
    /// Torque of the last evaluation (N m, slab).
    pub torque: R,
    /// Slab mass M d/a (kg).
    pub mass: R,
    /// Slab moment of inertia (M d/a) a²/6 (kg m²).
    pub inertia: R,
    /// Half side of the inner square, a/2 − r_c (m).
    pub half_inner: R,
    /// Corner radius r_c (m).
    pub corner_radius: R,
    /// Radius of the circumscribed circle, (a/2 − r_c)√2 + r_c (m).
    pub bound_radius: R,
    /// Slab factor d/a.
    pub slab_factor: R,
    /// Reaction torque on the body while the torquer spins up (N m, slab).
    pub torquer_torque: R,
    /// First step whose force evaluation carries the torquer torque.
    pub torquer_start: u64,
    /// Number of evaluations carrying it (t_s / Δt, rounded).
    pub torquer_steps: u64,
    /// Rover–sphere contact law.
    pub sand_law: PairLaw<R>,
    /// Rover–sphere contact law for the coarse species of a graded bed.
    pub coarse_sand_law: PairLaw<R>,
    /// Rover–wall contact law.
    pub wall_law: PairLaw<R>,
    /// Histories of the corner–wall contacts: index corner × 3 + wall.
    pub wall_contacts: [ContactHistory<R>; 12],
    /// Live corner–wall contacts (bit mask over `wall_contacts`).
    pub wall_live: u32,
    /// The clump of a clumped rover ([`Clump::NONE`] for the smooth one). Half inner side,
    /// corner radius and bound radius above are then those of the clump's envelope.
    pub clump: Clump<R>,
    /// Wall contacts of a clumped rover's spheres.
    pub clump_walls: ClumpWalls<R>,
    /// Contacts with spheres and walls at the last evaluation.
    pub contacts: u32,
    /// Sum of contact forces on the rover at the last evaluation (N, slab).
    pub contact_force: Vec2<R>,
    /// Sum of contact torques on the rover at the last evaluation (N m, slab).
    pub contact_torque: R,
    /// cos and sin of the angle at the last drift.
    pub(crate) rot: (R, R),
}

impl<R: Real> RoverBody<R> {
    /// An absent rover.
    pub const ABSENT: Self = RoverBody {
        enabled: false,
        pos: Vec2::new(R::ZERO, R::ZERO),
        vel: Vec2::new(R::ZERO, R::ZERO),
        angle: R::ZERO,
        omega: R::ZERO,
        force: Vec2::new(R::ZERO, R::ZERO),
        torque: R::ZERO,
        mass: R::ZERO,
        inertia: R::ZERO,
        half_inner: R::ZERO,
        corner_radius: R::ZERO,
        bound_radius: R::ZERO,
        slab_factor: R::ZERO,
        torquer_torque: R::ZERO,
        torquer_start: 0,
        torquer_steps: 0,
        sand_law: PairLaw::ZERO,
        coarse_sand_law: PairLaw::ZERO,
        wall_law: PairLaw::ZERO,
        wall_contacts: [ContactHistory::NEW; 12],
        wall_live: 0,
        clump: Clump::NONE,
        clump_walls: ClumpWalls::EMPTY,
        contacts: 0,
        contact_force: Vec2::new(R::ZERO, R::ZERO),
        contact_torque: R::ZERO,
        rot: (R::ZERO, R::ZERO),
    };

    /// True if a corner (smooth rover) or a sphere (clumped rover) touched a side wall at
    /// the last evaluation.
    pub fn touches_side_wall(&self) -> bool {
        self.wall_live & SIDE_WALL_CONTACTS != 0 || self.clump_walls.touches_side_wall()
    }

    /// World-frame centre of clump sphere `k` (meaningful for a clumped rover).
    #[inline]
    pub fn clump_centre(&self, k: u32) -> Vec2<R> {
        let b = self.clump.centre(k);
        let (c, s) = self.rot;
        self.pos + Vec2::new(c * b.x - s * b.y, s * b.x + c * b.y)
    }

    /// Rolling inertia of the slab about a contact at `lever` from its centre, I + M |l|²
    /// ([`crate::contact::rolling::body_rolling_inertia`]).
    #[inline]
    pub fn rolling_inertia(&self, lever: &Vec2<R>) -> R {
        crate::contact::rolling::body_rolling_inertia(
            self.inertia,
            self.mass,
            crate::math::norm(lever),
        )
    }

    /// Resolve one contact of the rover (body i, a corner or a clump sphere) with a wall
    /// (body j, immovable) of geometry `geom`, updating `history`.
    #[inline]
    pub(crate) fn wall_contact(
        &self,
        geom: &crate::contact::geometry::ContactGeometry<R>,
        history: &mut ContactHistory<R>,
        dt: R,
    ) -> crate::contact::ContactOutput<R> {
        let kin = crate::contact::Kinematics {
            v_i: self.vel,
            omega_i: self.omega,
            v_j: Vec2::zeros(),
            omega_j: R::ZERO,
        };
        let law = &self.wall_law;
        let i_r = if law.rolling.is_damped() {
            crate::contact::rolling::pair_rolling_inertia(self.rolling_inertia(&geom.lever_i), None)
        } else {
            R::ZERO
        };
        crate::contact::resolve(geom, self.mass, i_r, &kin, law, history, dt)
    }

    /// Kinetic energy of the slab (J).
    pub fn kinetic_energy(&self) -> R {
        R::HALF * (self.mass * self.vel.dot(&self.vel) + self.inertia * self.omega * self.omega)
    }

    /// Height of the rover's lowest point (m).
    pub fn lowest_point(&self) -> R {
        let (c, s) = (self.angle.cos(), self.angle.sin());
        self.pos.y - self.half_inner * (c.abs() + s.abs()) - self.corner_radius
    }

    /// Centre of corner `k` (0..4) of the inner square, in the world frame.
    pub fn corner(&self, k: usize) -> Vec2<R> {
        let h = self.half_inner;
        let (sx, sy) = match k {
            0 => (-h, -h),
            1 => (h, -h),
            2 => (h, h),
            _ => (-h, h),
        };
        let (c, s) = self.rot;
        self.pos + Vec2::new(c * sx - s * sy, s * sx + c * sy)
    }

    /// The rover's cross-section at its current pose (for
    /// [`crate::contact::geometry::sphere_rounded_square`]).
    #[inline]
    pub fn shape(&self) -> RoundedSquare<R> {
        RoundedSquare {
            centre: self.pos,
            rot: self.rot,
            half_inner: self.half_inner,
            corner_radius: self.corner_radius,
        }
    }
}

impl<R: Real> Default for RoverBody<R> {
    fn default() -> Self {
        Self::ABSENT
    }
}

/// Build the rover slab for a world whose (fine) spheres have mean radius `mean_radius`;
/// `coarse_sand` is the coarse species' material of a graded bed (pass `sand` otherwise).
/// A clumped rover's spheres have radius `mean_radius`.
///
/// # Errors
/// Invalid rover or torquer parameters; [`crate::rover::RoverError::ClumpSpheres`] for a clump layout
/// [`ClumpLayout::new`] refuses.
pub fn rover_slab<R: Real>(
    rover: &RoverParams,
    sand: &Material,
    coarse_sand: &Material,
    wall: &Material,
    damping: crate::contact::damping::DampingModel,
    mean_radius: f64,
) -> Result<RoverBody<R>, ParamError> {
    rover.validate()?;
    if !(mean_radius.is_finite() && mean_radius > 0.0) {
        return Err(RoverError::SandRadius.into());
    }
    let slab = 2.0 * mean_radius / rover.side;
    let mass = rover.mass * slab;
    let layout = ClumpLayout::new(rover, mean_radius)?;
    // The outline: the cube's, or the clump's envelope (the same when r <= r_c).
    let (h, r_c) = match &layout {
        None => (0.5 * rover.side - rover.corner_radius, rover.corner_radius),
        Some(l) => (l.half_inner, l.arc_radius + l.radius),
    };
    let bound = match &layout {
        None => rover.bound_radius(),
        Some(_) => h * core::f64::consts::SQRT_2 + r_c,
    };
    Ok(RoverBody {
        enabled: true,
        mass: lit(mass),
        inertia: lit(mass * rover.side * rover.side / 6.0),
        half_inner: lit(h),
        corner_radius: lit(r_c),
        bound_radius: lit(bound),
        clump: layout.as_ref().map_or(Clump::NONE, Clump::from_layout),
        slab_factor: lit(slab),
        sand_law: PairLaw::between(sand, &rover.material, damping)?,
        coarse_sand_law: PairLaw::between(coarse_sand, &rover.material, damping)?,
        wall_law: PairLaw::between(&rover.material, wall, damping)?,
        ..RoverBody::ABSENT
    })
}
