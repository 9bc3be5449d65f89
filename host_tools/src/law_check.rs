//! Single-contact experiments that check the contact law's forms against published
//! references (docs/DESIGN.md §2.2, §7): Chung & Ooi (2011) test 5, the oblique impact of
//! an elastic sphere on a plane at a constant normal speed and growing tangential speeds,
//! against Maw, Barber & Fawcett's finite-element curve.
//!
//! The experiment is dimensionless: the rebound spin R ω′/(μ V_n) against the incidence
//! V_t/(μ V_n) depends on the law and on ν only. Here a steel-like sphere (R = 2.5 mm,
//! E = 200 GPa, ν = 0.3, ρ = 7 800 kg/m³, μ = 0.4, e = 1) meets a wall of the same material
//! (the engine's walls have the sand's elasticity, not a rigid one: the FEM reference is a
//! sphere on a half-space of its own material) at V_n = 5 m/s, Δt = t_c/400.

use hop_core::World;
use hop_core::contact::damping::DampingModel;
use hop_core::contact::tangential::TangentialModel;
use hop_core::material::Material;
use hop_core::world::{TimeStep, WorldConfig};
use hop_core::{Real, Vec2};

/// The FEM curve of test 5 (Maw, Barber & Fawcett, as plotted by Chung & Ooi 2011 and
/// digitised for Kratos' DEM benchmarks): (V_t/(μ V_n), R ω′/(μ V_n)).
pub const TEST5_FEM: [(f64, f64); 17] = [
    (0.005780, 0.0),
    (0.317919, -0.186570),
    (0.595376, -0.405635),
    (0.890173, -0.665286),
    (1.184971, -0.981770),
    (1.531792, -1.355060),
    (1.895954, -1.793294),
    (2.277457, -2.320827),
    (2.763006, -2.856424),
    (3.300578, -3.440706),
    (3.890173, -4.041199),
    (4.687861, -4.568508),
    (5.658960, -4.941460),
    (7.028902, -4.940718),
    (9.040462, -4.972106),
    (12.335260, -4.970322),
    (18.803468, -4.974940),
];

/// Incidence below which the FEM contact sticks over part of the impact (MBF's
/// 4χ − 1 for ν = 0.3, over κ = 2(1−ν)/(2−ν): 5.8; the FEM points up to 1.2 are the
/// mostly-sticking ones the seed's law misses).
pub const TEST5_STICKING: f64 = 1.2;

type ImpactWorld = World<f64, 4, 4, 1024>;

/// The test-5 sphere's material with the tangential form `model`.
pub fn test5_material(model: TangentialModel) -> Material {
    Material {
        young: 2.0e11,
        poisson: 0.3,
        density: 7800.0,
        restitution: 1.0,
        friction: 0.4,
        rolling_friction: 0.0,
        rolling_damping: 0.0,
        tangential: model,
    }
}

/// Hertz contact time of a sphere of mass `m`, radius `r` on a half-space of effective
/// modulus `e_star` at speed `v`: 2.868 (m²/(R E*² v))^{1/5}.
fn hertz_contact_time(m: f64, r: f64, e_star: f64, v: f64) -> f64 {
    2.868 * (m * m / (r * e_star * e_star * v)).powf(0.2)
}

/// R ω′/(μ V_n) after a test-5 impact at incidence `x` = V_t/(μ V_n) with the
/// tangential form `model`.
///
/// # Errors
/// A failed step, or no rebound within 10⁶ steps.
pub fn test5_spin(model: TangentialModel, x: f64) -> anyhow::Result<f64> {
    let mat = test5_material(model);
    let (r, vn) = (2.5e-3, 5.0);
    let m = 4.0 / 3.0 * core::f64::consts::PI * r * r * r * mat.density;
    let e_star = 1.0 / (2.0 * (1.0 - mat.poisson * mat.poisson) / mat.young);
    let tc = hertz_contact_time(m, r, e_star, vn);
    let size = 40.0 * r;
    let cfg = WorldConfig {
        sand: mat,
        wall: mat,
        damping: DampingModel::Seed,
        width: size,
        height: size,
        gravity: 0.0,
        min_radius: r,
        max_radius: r,
        time_step: TimeStep::Fixed(tc / 400.0),
        max_speed: 100.0,
        coarse_grain: 1.0,
    };
    let mut w: Box<ImpactWorld> = bytemuck::zeroed_box();
    w.configure(&cfg)?;
    let dt = w.dt().to_f64();
    w.add_sphere(Vec2::new(0.5 * size, r + 3.0 * vn * dt + 1e-4 * r), r)?;
    w.grains_mut().vel[0] = Vec2::new(x * mat.friction * vn, -vn);
    let mut touched = false;
    for _ in 0..1_000_000 {
        w.step()?;
        let overlap = r - w.grains().pos[0].y;
        if overlap > 0.0 {
            touched = true;
        } else if touched {
            return Ok(r * w.grains().omega[0] / (mat.friction * vn));
        }
    }
    anyhow::bail!("no rebound within 10⁶ steps (x = {x})")
}

/// The engine's test-5 curve for `model` at the FEM's incidences, and its summed relative
/// error Σ|y − y_FEM| / Σ|y_FEM| over the points with incidence ≤ `up_to`.
///
/// # Errors
/// As [`test5_spin`].
pub fn test5_curve(model: TangentialModel, up_to: f64) -> anyhow::Result<(Vec<f64>, f64)> {
    let ys = TEST5_FEM
        .iter()
        .map(|&(x, _)| test5_spin(model, x))
        .collect::<anyhow::Result<Vec<f64>>>()?;
    let (mut num, mut den) = (0.0, 0.0);
    for (&(x, y_ref), y) in TEST5_FEM.iter().zip(&ys) {
        if x <= up_to {
            num += (y - y_ref).abs();
            den += y_ref.abs();
        }
    }
    Ok((ys, num / den))
}
