//! Rigid-ground reference (DESIGN §2.6): the same rover slab and torquer on a flat rigid
//! floor with friction μ. While the contact corner slips, v_x / v_y = μ, θ = atan μ.

use super::outcome::{HopReport, HopSample};
use super::run::{HopParams, run_placed_hop};
use crate::contact::damping::DampingModel;
use crate::error::SetupError;
use crate::material::Material;
use crate::math::{Real, Vec2, lit};
use crate::rover::rover_slab;
use crate::world::{TimeStep, World, WorldConfig};

/// The rigid ground: its material (friction μ, restitution, moduli) and the gravity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RigidGround {
    /// Ground material; its friction is the μ of the reference.
    pub ground: Material,
    /// Gravity (m/s²).
    pub gravity: f64,
    /// Mean sphere radius of the sand it stands in for (sets the slab and Δt).
    pub mean_radius: f64,
}

impl RigidGround {
    /// Ground of the study's sand material with friction `mu`, at gravity `g`.
    pub fn study(mu: f64, g: f64) -> Self {
        RigidGround {
            ground: Material::sand(mu, 0.0),
            gravity: g,
            mean_radius: 6.3e-4,
        }
    }

    /// World configuration: a 0.6 m wide, 0.3 m high empty box whose floor is the ground.
    pub fn world_config(&self) -> WorldConfig {
        WorldConfig {
            sand: self.ground,
            wall: self.ground,
            damping: DampingModel::Seed,
            width: 0.6,
            height: 0.3,
            gravity: self.gravity,
            min_radius: 0.9 * self.mean_radius,
            // No spheres: a coarse grid (2 cm cells) is enough.
            max_radius: 0.01,
            time_step: TimeStep::RayleighFraction(0.15),
            max_speed: 50.0,
            coarse_grain: 1.0,
        }
    }
}

/// Run the hop on rigid ground. The world needs C ≥ 450 cells; N and K may be tiny.
///
/// # Errors
/// Invalid parameters or a capacity too small.
pub fn run_rigid_hop<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &mut World<R, N, K, C, M>,
    ground: &RigidGround,
    hop: &HopParams,
    observe: &mut dyn FnMut(&HopSample, &World<R, N, K, C, M>),
) -> Result<HopReport, SetupError> {
    hop.validate()?;
    let cfg = ground.world_config();
    world.configure(&cfg)?;
    let body = rover_slab::<R>(
        &hop.rover,
        &cfg.sand,
        &cfg.sand,
        &cfg.wall,
        cfg.damping,
        ground.mean_radius,
    )?;
    let half = body.half_inner + body.corner_radius;
    world.place_rover(body, Vec2::new(lit(0.5 * cfg.width), half), R::ZERO)?;
    run_placed_hop(world, hop, R::ZERO, observe)
}
