//! Energy of elastic (e = 1) impacts that stick, for each form of the tangential spring
//! (DESIGN §2.2, §7; issue 21 item 1).
//!
//! With e = 1 there is no normal or tangential damping, and with μ large enough the
//! contact never slides: nothing dissipates, and a law whose tangential spring stores
//! only the work done on it gives the bodies back at most the kinetic energy they
//! brought. The total-spring `history` form (F_t = −k_t(δ) ξ) changes its stored energy
//! ½ k_t ξ² with δ while nothing moves tangentially, so it can create energy; the test
//! measures how much, per form, for a sphere on the floor, a pair, and a three-sphere
//! column squeezed from both ends (its middle sphere under two loaded contacts at once).
//!
//! Tolerances: the forms that cannot create energy gain ≤ 10⁻⁶ of the initial energy;
//! `history` is reported and must gain (the defect this test pins down).

use hop_core::World;
use hop_core::contact::damping::DampingModel;
use hop_core::contact::tangential::TangentialModel;
use hop_core::material::Material;
use hop_core::world::TimeStep;
use hop_core::{Real, Vec2};
use hop_tests::{Target, e_star, hertz_prediction, impact_config, record_impact, sphere_mass};

type W = World<f64, 4, 4, 1024>;
const R: f64 = 6.3e-4;
const VN: f64 = 0.1;

fn elastic_sticking(model: TangentialModel) -> Material {
    let mut m = Material::sand(10.0, 0.0);
    m.restitution = 1.0;
    m.tangential = model;
    m
}

fn kinetic<Rl: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    w: &World<Rl, N, K, C, M>,
) -> f64 {
    w.grains().kinetic_energy().to_f64()
}

/// An empty impact world of `model`'s elastic sticking material with Δt = t_c /
/// `steps_per_contact` for a contact of effective mass `m_star` and radius `r_star`.
fn impact_world(
    model: TangentialModel,
    m_star: f64,
    r_star: f64,
    steps_per_contact: f64,
) -> Box<W> {
    let mat = elastic_sticking(model);
    let tc = hertz_prediction(m_star, r_star, e_star(&mat, &mat), VN).contact_time;
    let mut w: Box<W> = bytemuck::zeroed_box();
    w.configure(&impact_config(
        mat,
        R,
        40.0 * R,
        TimeStep::Fixed(tc / steps_per_contact),
        DampingModel::Seed,
    ))
    .unwrap();
    w
}

/// Relative energy change of a sphere hitting the floor at normal speed VN with a
/// tangential speed `ratio` × VN and spin 0.
fn floor_impact(model: TangentialModel, ratio: f64, steps_per_contact: f64) -> f64 {
    let m = sphere_mass(R, elastic_sticking(model).density);
    let mut w = impact_world(model, m, R, steps_per_contact);
    let (dt, size) = (w.dt(), 40.0 * R);
    w.add_sphere(Vec2::new(0.5 * size, R + 3.0 * VN * dt + 1e-4 * R), R)
        .unwrap();
    w.grains_mut().vel[0] = Vec2::new(ratio * VN, -VN);
    let e0 = kinetic(&*w);
    record_impact(&mut *w, 0, Target::Floor, 10_000_000).unwrap();
    kinetic(&*w) / e0 - 1.0
}

/// Relative energy change of a column of `n` spheres whose two ends close on each other
/// at relative normal speed VN, with opposite tangential velocities ± `ratio` × VN / 2 and
/// spins (a middle sphere, if any, spinning the other way), measured when all have
/// separated again. With n = 2 a head-on pair; with n = 3 a column squeezed from both
/// ends, whose middle sphere carries two loaded sticking contacts at once, their overlaps
/// and springs changing together.
fn column_impact(model: TangentialModel, ratio: f64, steps_per_contact: f64, n: usize) -> f64 {
    let m = sphere_mass(R, elastic_sticking(model).density);
    let mut w = impact_world(model, 0.5 * m, 0.5 * R, steps_per_contact);
    let (dt, size) = (w.dt(), 40.0 * R);
    let gap = 2.0 * VN * dt + 1e-4 * R;
    let c = 0.5 * size;
    for k in 0..n {
        let offset = (k as f64 - 0.5 * (n - 1) as f64) * (2.0 * R + gap);
        w.add_sphere(Vec2::new(c, c + offset), R).unwrap();
    }
    let g = w.grains_mut();
    g.vel[0] = Vec2::new(0.5 * ratio * VN, 0.5 * VN);
    g.vel[n - 1] = Vec2::new(-0.5 * ratio * VN, -0.5 * VN);
    for k in 0..n {
        let end = k == 0 || k == n - 1;
        g.omega[k] = if end { 0.2 } else { -0.1 } * ratio * VN / R;
    }
    let e0 = kinetic(&*w);
    let mut touched = false;
    for _ in 0..10_000_000 {
        w.step().unwrap();
        let live = w.contact_count();
        touched |= live > 0;
        if touched && live == 0 {
            return kinetic(&*w) / e0 - 1.0;
        }
    }
    panic!("{}: the column of {n} did not separate", model.name());
}

fn pair_impact(model: TangentialModel, ratio: f64, steps_per_contact: f64) -> f64 {
    column_impact(model, ratio, steps_per_contact, 2)
}

fn stack_impact(model: TangentialModel, ratio: f64, steps_per_contact: f64) -> f64 {
    column_impact(model, ratio, steps_per_contact, 3)
}

/// Tangential speeds of the sweep, as multiples of the normal speed (ψ₁ = κ v_t/(μ v_n)
/// ≤ 0.18 at μ = 10: sticking throughout).
const RATIOS: [f64; 4] = [0.1, 0.5, 1.0, 2.0];

#[test]
fn elastic_sticking_impacts_gain_no_energy_with_the_rescaled_springs() {
    for (what, f) in [
        (
            "floor",
            floor_impact as fn(TangentialModel, f64, f64) -> f64,
        ),
        ("pair", pair_impact),
        ("stack", stack_impact),
    ] {
        for model in TangentialModel::ALL {
            for spc in [400.0, 1600.0] {
                let gains: Vec<f64> = RATIOS.iter().map(|&r| f(model, r, spc)).collect();
                eprintln!(
                    "{what:5} {:13} t_c/{spc:4}: ΔE/E = {:?}",
                    model.name(),
                    gains
                        .iter()
                        .map(|g| format!("{g:+.3e}"))
                        .collect::<Vec<_>>()
                );
                let worst = gains.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                match model {
                    TangentialModel::Rescale | TangentialModel::RescaleForce => assert!(
                        worst <= 1e-6,
                        "{what} {}: gains {worst:.3e} of the initial energy",
                        model.name()
                    ),
                    // The defect: the total spring creates energy, the same at both steps.
                    TangentialModel::History => assert!(
                        gains[2] > 1e-3,
                        "{what} history: gain {:.3e} at v_t = v_n",
                        gains[2]
                    ),
                    // The incremental force without rescale both gains (small v_t) and
                    // loses (large v_t): docs/DESIGN.md §2.2 gives the numbers.
                    TangentialModel::Force => {}
                }
            }
        }
    }
}
