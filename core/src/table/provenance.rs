//! Where a table came from: the scenario that every cell shares.

use serde::{Deserialize, Serialize};

/// Longest engine version string a table can carry, bytes of UTF-8.
pub const ENGINE_VERSION_LEN: usize = 32;

/// The scenario a table was computed for (full-rover values, SI units; DESIGN 2.1, 2.7).
///
/// Fixed size, no allocation. The sweep axes themselves are in [`crate::table::Axes`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Provenance {
    /// Rover side a, m.
    pub rover_side_m: f32,
    /// Rover mass M, kg.
    pub rover_mass_kg: f32,
    /// Rover corner radius r_c, m.
    pub corner_radius_m: f32,
    /// Torquer wheel inertia I_w, kg m².
    pub wheel_inertia_kg_m2: f32,
    /// Torquer spin-up time t_s, s.
    pub spin_up_s: f32,
    /// Sphere Young's modulus E, Pa.
    pub youngs_modulus_pa: f32,
    /// Sphere Poisson's ratio ν.
    pub poisson_ratio: f32,
    /// Particle density ρ, kg/m³.
    pub density_kg_m3: f32,
    /// Coefficient of restitution e.
    pub restitution: f32,
    /// Mean sphere radius r, m.
    pub mean_radius_m: f32,
    /// Relative radius spread (0.1 for ±10 %).
    pub radius_spread: f32,
    /// Number of spheres in the bed.
    pub bed_spheres: u32,
    /// Bed width W, m.
    pub bed_width_m: f32,
    /// Slab factor d / a (DESIGN 2.1).
    pub slab_factor: f32,
    /// Seeds averaged per cell.
    pub seeds_per_cell: u8,
    /// Version of the engine that computed the table (e.g. `"hop-core 0.1.0"`).
    pub engine_version: heapless::String<ENGINE_VERSION_LEN>,
    /// Hash of the full scenario (host-defined; 0 if unknown).
    pub scenario_hash: u64,
}

impl Provenance {
    /// The DESIGN 2.7 defaults: a 5 cm, 1 kg rover with the default torquer on the
    /// study's 16 081-sphere bed of sand, 1 seed per cell, engine version of this crate.
    pub fn design_defaults() -> Provenance {
        let mut engine_version = heapless::String::new();
        // "hop-core " plus a semver fits easily in 32 bytes; on overflow it stays empty.
        if engine_version.push_str("hop-core ").is_err()
            || engine_version.push_str(env!("CARGO_PKG_VERSION")).is_err()
        {
            engine_version.clear();
        }
        let mean_radius_m = 6.3e-4;
        let rover_side_m = 0.05;
        Provenance {
            rover_side_m,
            rover_mass_kg: 1.0,
            corner_radius_m: 1e-3,
            wheel_inertia_kg_m2: 5e-5,
            spin_up_s: 0.01,
            youngs_modulus_pa: 5e7,
            poisson_ratio: 0.2,
            density_kg_m3: 2650.0,
            restitution: 0.5,
            mean_radius_m,
            radius_spread: 0.1,
            bed_spheres: 16_081,
            bed_width_m: 0.40,
            slab_factor: 2.0 * mean_radius_m / rover_side_m,
            seeds_per_cell: 1,
            engine_version,
            scenario_hash: 0,
        }
    }
}
