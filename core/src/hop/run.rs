//! The hop procedure on a settled bed (DESIGN §2.5).

use super::outcome::{HopOutcome, HopReport, HopResult, HopSample, NoHop};
use super::release::{HORIZON, ReleaseRule, clear_ahead, clear_for_flight};
use crate::error::{ParamError, SetupError};
use crate::math::{Real, Vec2, lit, norm};
use crate::range::{Range, RangeError};
use crate::rover::{RoverBody, RoverParams, TorquerParams};
use crate::world::{Serial, Stepper, TimeStep, World};

/// A rule of a hop's parameters ([`HopParams`]) broken; the rover's and torquer's are
/// [`crate::rover::RoverError`]'s.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum HopParamError {
    /// The run limits (rest time, maximum time, horizon, stuck speed) must be finite and
    /// ≥ 0, the maximum time > 0.
    RunLimits,
}

impl core::fmt::Display for HopParamError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            HopParamError::RunLimits => {
                "thresholds, durations and factors must be finite and positive"
            }
        })
    }
}

impl core::error::Error for HopParamError {}

/// Rest on the bed before the torquer starts ([`HopParams::rest_time`]): none to 1 s
/// (the study's 5 ms settles the rover's weight; DESIGN §2.8).
pub static REST_TIME: Range = Range::closed("rest time", "s", 0.0, 1.0);
/// The longest a hop is simulated after the torquer starts ([`HopParams::max_time`]):
/// the study's hops release within 0.2 s and its limit is 2 s; beyond a minute a hop
/// that has not released is not a hop of this rover.
pub static MAX_TIME: Range = Range::open_low("maximum simulated time", "s", 0.0, 60.0);
/// Speed below which a rover in contact is `stuck` ([`HopParams::stuck_speed`]; the
/// study's 10⁻⁴ m/s).
pub static STUCK_SPEED: Range = Range::closed("stuck speed", "m/s", 0.0, 0.1);
/// Steps of one hop, rest and maximum time together over Δt: a minute at the study's
/// 3.31 µs step is 1.8 × 10⁷; the bound keeps every hop finite whatever Δt is.
pub static HOP_STEPS: Range = Range::closed(
    "hop steps ((rest time + maximum simulated time) / Δt)",
    "",
    1.0,
    2.0e7,
);

/// Parameters of one hop.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HopParams {
    /// The rover's body.
    pub rover: RoverParams,
    /// The torquer.
    pub torquer: TorquerParams,
    /// Rest on the bed before the torquer starts (s).
    pub rest_time: f64,
    /// End as `timeout` if not released this long after the torquer started (s).
    pub max_time: f64,
    /// The test that decides the launch is final.
    pub release: ReleaseRule,
    /// Look-ahead horizon of the `horizon` release rule (s).
    pub horizon: f64,
    /// After spin-up, a rover in contact slower than this (centre and rim, m/s) is `stuck`.
    pub stuck_speed: f64,
    /// The hop's own time step, from the rest on (`None`: the bed's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_step: Option<TimeStep>,
}

impl HopParams {
    /// The study's rover and torquer at ω, with the default timings.
    pub const fn study(rover: RoverParams, omega: f64) -> Self {
        HopParams {
            rover,
            torquer: TorquerParams::study(omega),
            rest_time: 0.005,
            max_time: 2.0,
            release: ReleaseRule::Horizon,
            horizon: 0.01,
            stuck_speed: 1.0e-4,
            time_step: None,
        }
    }

    /// Check every field.
    ///
    /// # Errors
    /// The first invalid field.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.rover.validate()?;
        self.torquer.validate()?;
        for t in [
            self.rest_time,
            self.max_time,
            self.horizon,
            self.stuck_speed,
        ] {
            if !(t.is_finite() && t >= 0.0) {
                return Err(HopParamError::RunLimits.into());
            }
        }
        if self.max_time <= 0.0 {
            return Err(HopParamError::RunLimits.into());
        }
        if let Some(t) = self.time_step {
            t.check_range()?;
        }
        self.check_limits()?;
        Ok(())
    }

    /// Check the run limits (rest time, maximum time, horizon, stuck speed) against their
    /// ranges; [`Self::validate`] does, so no hop runs without end.
    ///
    /// # Errors
    /// The first limit outside its range.
    pub fn check_limits(&self) -> Result<(), RangeError> {
        REST_TIME.check(self.rest_time)?;
        MAX_TIME.check(self.max_time)?;
        HORIZON.check(self.horizon)?;
        STUCK_SPEED.check(self.stuck_speed)?;
        Ok(())
    }

    /// Check every quantity of the hop against its physical range (DESIGN §2.8): the
    /// rover (side, mass, corner, skin material), the torquer and the run limits.
    /// Stricter than [`Self::validate`], which states what the engine can run.
    ///
    /// # Errors
    /// The first quantity outside its range.
    pub fn check_ranges(&self) -> Result<(), RangeError> {
        self.rover.check_ranges()?;
        self.torquer.check_ranges()?;
        self.check_limits()
    }

    /// Steps of the rest and of the hop's maximum time at time step `dt`, checked against
    /// [`HOP_STEPS`].
    ///
    /// # Errors
    /// Too many steps (or a `dt` that gives no finite count).
    pub fn steps(&self, dt: f64) -> Result<(u64, u64), RangeError> {
        let rest = libm::ceil(self.rest_time / dt);
        let max = libm::ceil(self.max_time / dt);
        HOP_STEPS.check(rest + max)?;
        Ok((rest as u64, max as u64))
    }
}

/// Put the rover face-down, centred, touching the highest sphere under its footprint.
/// Returns the surface height under it.
///
/// # Errors
/// The rover does not fit the box.
pub fn place_rover_on_bed<
    R: Real,
    const N: usize,
    const K: usize,
    const C: usize,
    const M: usize,
>(
    world: &mut World<R, N, K, C, M>,
    body: RoverBody<R>,
) -> Result<R, ParamError> {
    let xc = R::HALF * world.width();
    let half = body.half_inner + body.corner_radius;
    let g = &world.grains();
    let mut surface = R::ZERO;
    for ((p, r), a) in g.pos.iter().zip(&g.radius).zip(&g.active).take(g.len()) {
        if *a && (p.x - xc).abs() < half + *r {
            // Height of the sphere's top at the nearest point of the rover's footprint.
            let dx = ((p.x - xc).abs() - half).max(R::ZERO);
            let top = p.y + (*r * *r - dx * dx).max(R::ZERO).sqrt();
            surface = surface.max(top);
        }
    }
    world.place_rover(body, Vec2::new(xc, surface + half), R::ZERO)?;
    Ok(surface)
}

/// Run one hop in `world` (a settled bed, or an empty world for the rigid ground),
/// with the rover placed by the caller and `surface` the initial surface height under
/// it. `observe` sees every step after the torquer starts.
///
/// # Errors
/// Invalid parameters. A numerical failure during the hop is an outcome, not an error.
pub fn run_placed_hop<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &mut World<R, N, K, C, M>,
    hop: &HopParams,
    surface: R,
    observe: &mut dyn FnMut(&HopSample, &World<R, N, K, C, M>),
) -> Result<HopReport, SetupError> {
    run_placed_hop_with(world, hop, surface, observe, &mut Serial)
}

/// [`run_placed_hop`], each step taken by `stepper` ([`crate::world::Staged`] spreads
/// the force evaluation over threads; the hop is the same, bit for bit).
///
/// # Errors
/// As [`run_placed_hop`].
pub fn run_placed_hop_with<
    R: Real,
    const N: usize,
    const K: usize,
    const C: usize,
    const M: usize,
>(
    world: &mut World<R, N, K, C, M>,
    hop: &HopParams,
    surface: R,
    observe: &mut dyn FnMut(&HopSample, &World<R, N, K, C, M>),
    stepper: &mut impl Stepper<R>,
) -> Result<HopReport, SetupError> {
    hop.validate()?;
    if let Some(t) = hop.time_step {
        world.set_time_step(t)?;
    }
    let dt = world.dt().to_f64();
    let start_step = world.steps();
    let start_ejected = world.ejected();
    let slab = world.rover.slab_factor.to_f64();
    let report = |world: &World<R, N, K, C, M>, outcome| HopReport {
        outcome,
        steps: world.steps() - start_step,
        simulated_time: (world.steps() - start_step) as f64 * dt,
        surface: surface.to_f64(),
        ejected: world.ejected() - start_ejected,
        slab_factor: slab,
    };
    let (rest_steps, max_steps) = hop.steps(dt)?;
    for _ in 0..rest_steps {
        if let Err(e) = stepper.step(world) {
            return Ok(report(world, HopOutcome::NoHop(NoHop::Numerical(e))));
        }
    }
    world.start_torquer(&hop.torquer)?;
    let t0_step = world.steps();
    let angle0 = world.rover.angle.to_f64();
    let spin_steps = world.rover.torquer_steps;
    let swept: R = lit(hop.rover.side * core::f64::consts::FRAC_1_SQRT_2 + hop.rover.corner_radius);
    let horizon: R = lit(hop.horizon);
    let impulse_full = hop.torquer.angular_impulse();

    let mut in_contact = world.rover.contacts > 0;
    let mut strikes = u32::from(in_contact);
    let mut launch: Option<(u64, RoverBody<R>)> = None;
    let mut sinkage = 0.0f64;
    let mut impulse = Vec2::<f64>::zeros();
    let mut work = 0.0f64;
    loop {
        let running_before = world.torquer_running_next();
        let drive = if running_before {
            world.rover.torquer_torque.to_f64()
        } else {
            0.0
        };
        let omega_before = world.rover.omega.to_f64();
        if let Err(e) = stepper.step(world) {
            return Ok(report(world, HopOutcome::NoHop(NoHop::Numerical(e))));
        }
        let r = world.rover;
        let k = world.steps() - t0_step;
        // Trapezoid for the torquer's work on the body.
        work += drive * 0.5 * (omega_before + r.omega.to_f64()) * dt;
        impulse += Vec2::new(r.contact_force.x.to_f64(), r.contact_force.y.to_f64()) * dt;
        let sink = (surface - r.lowest_point()).to_f64();
        sinkage = sinkage.max(sink);
        let touching = r.contacts > 0;
        if touching && !in_contact {
            strikes += 1;
        }
        if touching {
            launch = None;
        } else if in_contact {
            launch = Some((k, r));
        }
        in_contact = touching;
        observe(
            &HopSample {
                time: k as f64 * dt,
                x: r.pos.x.to_f64(),
                y: r.pos.y.to_f64(),
                angle: r.angle.to_f64(),
                vx: r.vel.x.to_f64(),
                vy: r.vel.y.to_f64(),
                omega: r.omega.to_f64(),
                contacts: r.contacts,
                contact_force: norm(&r.contact_force).to_f64() / slab,
                sinkage: sink,
            },
            world,
        );
        let released = |world: &World<R, N, K, C, M>| match hop.release {
            ReleaseRule::Horizon => clear_ahead(world, swept, horizon),
            // The proof needs a free body: no contact (a launch state exists) and the
            // torquer off.
            ReleaseRule::Flight => {
                !world.torquer_running_next()
                    && clear_for_flight(world, lit(max_steps.saturating_sub(k) as f64 * dt))
            }
        };
        if let Some((kl, l)) = launch
            && l.vel.y > R::ZERO
            && k.is_multiple_of(8)
            && released(world)
        {
            let (vx, vy) = (l.vel.x.to_f64(), l.vel.y.to_f64());
            let speed = libm::sqrt(vx * vx + vy * vy);
            let ke = l.kinetic_energy().to_f64() / slab;
            let result = HopResult {
                vx,
                vy,
                speed,
                theta_deg: libm::atan2(vx, vy).to_degrees(),
                omega_body: l.omega.to_f64(),
                spin_ratio: -(l.inertia.to_f64() / slab) * l.omega.to_f64() / impulse_full,
                strikes,
                rotation_in_contact: l.angle.to_f64() - angle0,
                release_time: kl as f64 * dt,
                sinkage,
                contact_impulse: norm(&impulse) / slab,
                torquer_energy: work / slab,
                kinetic_energy: ke,
                slab_factor: slab,
            };
            return Ok(report(world, HopOutcome::Hop(result)));
        }
        if r.touches_side_wall() {
            return Ok(report(world, HopOutcome::NoHop(NoHop::SideWall)));
        }
        if touching && k > spin_steps {
            let rim = (r.omega * r.bound_radius).abs();
            let stuck: R = lit(hop.stuck_speed);
            if norm(&r.vel) < stuck && rim < stuck {
                return Ok(report(world, HopOutcome::NoHop(NoHop::Stuck)));
            }
        }
        if k >= max_steps {
            return Ok(report(world, HopOutcome::NoHop(NoHop::Timeout)));
        }
    }
}

/// Place the rover on the settled bed in `world` and run one hop.
///
/// # Errors
/// Invalid parameters or a rover wider than the bed.
pub fn run_hop<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &mut World<R, N, K, C, M>,
    hop: &HopParams,
    mean_radius: f64,
    observe: &mut dyn FnMut(&HopSample, &World<R, N, K, C, M>),
) -> Result<HopReport, SetupError> {
    run_hop_with(world, hop, mean_radius, observe, &mut Serial)
}

/// [`run_hop`], each step taken by `stepper` (as [`run_placed_hop_with`]).
///
/// # Errors
/// As [`run_hop`].
pub fn run_hop_with<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &mut World<R, N, K, C, M>,
    hop: &HopParams,
    mean_radius: f64,
    observe: &mut dyn FnMut(&HopSample, &World<R, N, K, C, M>),
    stepper: &mut impl Stepper<R>,
) -> Result<HopReport, SetupError> {
    hop.validate()?;
    let (sand, wall, damping) = world.materials();
    let coarse = world.coarse_sand();
    let body = crate::rover::rover_slab(&hop.rover, &sand, &coarse, &wall, damping, mean_radius)?;
    let surface = place_rover_on_bed(world, body)?;
    run_placed_hop_with(world, hop, surface, observe, stepper)
}
