//! Planner tests against synthetic tables built from smooth functions.

extern crate std;
use std::vec;

use super::*;
use crate::table::{Axes, Axis, Cell, HopValues, Provenance, Table, Validity};
use proptest::prelude::*;

const G: f32 = 1e-4;

/// θ(μ, μ_r) in degrees, increasing in μ.
fn theta_fn(mu: f32, mu_r: f32) -> f32 {
    8.0 + 30.0 * mu + 10.0 * mu_r - 5.0 * mu * mu
}

/// v(ω, μ, μ_r) in m/s, increasing in ω.
fn speed_fn(omega: f32, mu: f32, mu_r: f32) -> f32 {
    2e-5 * omega * (1.0 + omega / 4000.0) * (0.6 + 0.5 * mu) * (1.0 - 0.3 * mu_r)
}

fn smooth_cell(omega: f32, mu: f32, mu_r: f32) -> Cell {
    let th = theta_fn(mu, mu_r);
    let v = speed_fn(omega, mu, mu_r);
    let t = th.to_radians();
    Cell::hop(
        HopValues {
            theta_deg: th,
            speed_m_s: v,
            vx_m_s: v * t.sin(),
            vy_m_s: v * t.cos(),
        },
        1.0,
        0.03 * v,
        4,
    )
}

/// A 6 × 6 × 2 × 1 table of smooth functions; with `stuck`, the (ω = 200, μ = 0.1)
/// cells hold no hop.
fn synthetic(stuck: bool) -> Table<128> {
    let axes = Axes::new(
        &[200.0, 400.0, 700.0, 1000.0, 1500.0, 2000.0],
        &[0.1, 0.2, 0.35, 0.5, 0.7, 0.9],
        &[0.1, 0.3],
        &[G],
    )
    .unwrap();
    Table::from_fn(axes, Provenance::design_defaults(), |i, p| {
        if stuck && i.omega == 0 && i.mu == 0 {
            Cell::no_hop(Validity::Stuck, 4)
        } else {
            smooth_cell(p.omega_rad_s, p.mu, p.mu_r)
        }
    })
    .unwrap()
}

fn limits() -> Limits {
    Limits::new(2500.0, 10.0, 0.5).unwrap()
}

fn rigid() -> RigidModel {
    RigidModel::from_rover(1.0, 0.05, 5e-5, 0.5).unwrap()
}

fn q(omega: f32, mu: f32, mu_r: f32) -> ForwardQuery {
    ForwardQuery {
        omega_rad_s: omega,
        mu,
        mu_r: Some(mu_r),
        g_m_s2: G,
    }
}

fn req(mu: f32, sigma: f32, d: f32, dir: Direction) -> HopRequest {
    HopRequest {
        mu: MuEstimate { mu, sigma },
        mu_r: Some(0.1),
        g_m_s2: G,
        distance_m: d,
        direction: dir,
    }
}

#[test]
fn interpolation_is_exact_at_grid_points() {
    let t = synthetic(true);
    let p = Planner::from_table(&t, rigid(), limits());
    let axes = t.axes();
    for flat in 0..axes.cell_count() {
        let i = axes.grid_index(flat).unwrap();
        let pt = axes.point(i).unwrap();
        let cell = t.cells()[flat];
        let r = p.forward(&q(pt.omega_rad_s, pt.mu, pt.mu_r));
        match cell.hop_values() {
            Some(h) => {
                let r = r.unwrap();
                assert_eq!(r.theta_deg.to_bits(), h.theta_deg.to_bits(), "cell {flat}");
                assert_eq!(r.speed_m_s.to_bits(), h.speed_m_s.to_bits());
                assert_eq!(r.vx_m_s.to_bits(), h.vx_m_s.to_bits());
                assert_eq!(r.vy_m_s.to_bits(), h.vy_m_s.to_bits());
                assert_eq!(r.source, Source::Table);
                // Mirror image for −ω.
                let m = p.forward(&q(-pt.omega_rad_s, pt.mu, pt.mu_r)).unwrap();
                assert_eq!(m.theta_deg, -h.theta_deg);
                assert_eq!(m.vx_m_s, -h.vx_m_s);
                assert_eq!(m.speed_m_s, h.speed_m_s);
            }
            None => assert_eq!(
                r,
                Err(PlanError::InvalidCell {
                    index: flat as u32,
                    validity: Validity::Stuck
                })
            ),
        }
    }
}

#[test]
fn interpolation_is_linear_between_grid_points() {
    let t = synthetic(false);
    let p = Planner::from_table(&t, rigid(), limits());
    // Midpoint on ω between 400 and 700, at a grid μ and μ_r.
    let a = p.forward(&q(400.0, 0.35, 0.1)).unwrap();
    let b = p.forward(&q(700.0, 0.35, 0.1)).unwrap();
    let m = p.forward(&q(550.0, 0.35, 0.1)).unwrap();
    assert!((m.speed_m_s - 0.5 * (a.speed_m_s + b.speed_m_s)).abs() <= 1e-7);
    assert!((m.theta_deg - 0.5 * (a.theta_deg + b.theta_deg)).abs() <= 1e-5);
    // A quarter of the way along μ.
    let a = p.forward(&q(1000.0, 0.5, 0.3)).unwrap();
    let b = p.forward(&q(1000.0, 0.7, 0.3)).unwrap();
    let m = p.forward(&q(1000.0, 0.55, 0.3)).unwrap();
    let lin = 0.75 * a.vx_m_s + 0.25 * b.vx_m_s;
    assert!(
        (m.vx_m_s - lin).abs() <= 1e-6 * lin.abs(),
        "{} vs {}",
        m.vx_m_s,
        lin
    );
}

/// A table of a multilinear function is reproduced exactly everywhere.
fn multilinear(o: f32, m: f32, r: f32) -> f32 {
    1.0 + 0.002 * o + 3.0 * m - 2.0 * r + 0.001 * o * m - 0.5 * m * r + 1e-4 * o * m * r
}

fn multilinear_table() -> Table<128> {
    let axes = Axes::new(
        &[100.0, 300.0, 800.0, 2000.0],
        &[0.0, 0.3, 0.9],
        &[0.1, 0.2, 0.4],
        &[G],
    )
    .unwrap();
    Table::from_fn(axes, Provenance::design_defaults(), |_, p| {
        let f = multilinear(p.omega_rad_s, p.mu, p.mu_r);
        Cell::hop(
            HopValues {
                theta_deg: f,
                speed_m_s: f,
                vx_m_s: -f,
                vy_m_s: 2.0 * f,
            },
            0.0,
            0.0,
            1,
        )
    })
    .unwrap()
}

proptest! {
    #[test]
    fn multilinear_functions_are_reproduced(o in 100.0f32..=2000.0, m in 0.0f32..=0.9, r in 0.1f32..=0.4) {
        let t = multilinear_table();
        let p = Planner::from_table(&t, rigid(), limits());
        let f = multilinear(o, m, r);
        let got = p.forward(&q(o, m, r)).unwrap();
        prop_assert!((got.speed_m_s - f).abs() <= 2e-5 * f.abs().max(1.0), "{} vs {}", got.speed_m_s, f);
        prop_assert!((got.vy_m_s - 2.0 * f).abs() <= 4e-5 * f.abs().max(1.0));
    }

    #[test]
    fn interpolation_is_exact_at_random_grid_points(io in 0usize..4, im in 0usize..3, ir in 0usize..3) {
        let t = multilinear_table();
        let p = Planner::from_table(&t, rigid(), limits());
        let pt = t.axes().point(crate::table::GridIndex { omega: io, mu: im, mu_r: ir, g: 0 }).unwrap();
        let got = p.forward(&q(pt.omega_rad_s, pt.mu, pt.mu_r)).unwrap();
        prop_assert_eq!(got.theta_deg, t.cell(io, im, ir, 0).unwrap().theta_deg);
    }
}

#[test]
fn out_of_range_and_bad_inputs_are_errors() {
    let t = synthetic(false);
    let p = Planner::from_table(&t, rigid(), limits());
    assert_eq!(
        p.forward(&q(2100.0, 0.5, 0.1)),
        Err(PlanError::OutOfRange {
            axis: Axis::Omega,
            value: 2100.0,
            min: 200.0,
            max: 2000.0
        })
    );
    assert!(matches!(
        p.forward(&q(150.0, 0.5, 0.1)),
        Err(PlanError::OutOfRange {
            axis: Axis::Omega,
            ..
        })
    ));
    assert!(matches!(
        p.forward(&q(0.0, 0.5, 0.1)),
        Err(PlanError::OutOfRange {
            axis: Axis::Omega,
            ..
        })
    ));
    assert!(matches!(
        p.forward(&q(1000.0, 0.95, 0.1)),
        Err(PlanError::OutOfRange { axis: Axis::Mu, .. })
    ));
    assert!(matches!(
        p.forward(&q(1000.0, 0.5, 0.05)),
        Err(PlanError::OutOfRange {
            axis: Axis::MuR,
            ..
        })
    ));
    assert_eq!(
        p.forward(&q(f32::NAN, 0.5, 0.1)),
        Err(PlanError::InvalidInput(Input::Omega))
    );
    assert_eq!(
        p.forward(&q(1000.0, f32::INFINITY, 0.1)),
        Err(PlanError::InvalidInput(Input::Mu))
    );
    let mut nq = q(1000.0, 0.5, 0.1);
    nq.mu_r = None;
    assert_eq!(p.forward(&nq), Err(PlanError::MissingInput(Axis::MuR)));
    nq.mu_r = Some(0.1);
    nq.g_m_s2 = 0.0;
    assert_eq!(p.forward(&nq), Err(PlanError::InvalidInput(Input::Gravity)));
    // The table's g axis is not swept: any positive g is accepted for the lookup.
    nq.g_m_s2 = 1e-3;
    assert!(p.forward(&nq).is_ok());
}

#[test]
fn invalid_corners_are_reported() {
    let t = synthetic(true);
    let p = Planner::from_table(&t, rigid(), limits());
    // Between ω 200–400 and μ 0.1–0.2 one corner is stuck.
    assert_eq!(
        p.forward(&q(300.0, 0.15, 0.1)),
        Err(PlanError::InvalidCell {
            index: 0,
            validity: Validity::Stuck
        })
    );
    // On the grid line ω = 400, the stuck ω = 200 cells carry zero weight.
    assert!(p.forward(&q(400.0, 0.15, 0.1)).is_ok());
}

fn assert_inverse_reproduces(p: &Planner<'_>, mu: f32, d: f32, dir: Direction) {
    let plan = p.plan(&req(mu, 0.05, d, dir)).unwrap();
    assert_eq!(plan.limited_by, None, "{plan:?}");
    assert_eq!(plan.omega_rad_s.signum(), dir.sign());
    let fwd = p.forward(&q(plan.omega_rad_s, mu, 0.1)).unwrap();
    let range = dir.sign() * fwd.range_m(G);
    assert!(
        ((range - d) / d).abs() < 0.01,
        "μ {mu} d {d}: forward range {range} vs {d} ({plan:?})"
    );
    assert!(((plan.range_m - d) / d).abs() < 0.01);
    assert!((plan.flight_time_s - 2.0 * fwd.vy_m_s / G).abs() <= 1e-3 * plan.flight_time_s);
    let s = plan.range_spread.unwrap();
    assert!(s.low_m <= plan.range_m && plan.range_m <= s.high_m);
    assert!(plan.monotone);
}

#[test]
fn inverse_omega_fed_forward_gives_the_range() {
    let t = synthetic(true);
    let p = Planner::from_table(&t, rigid(), limits());
    // Ranges in this table: ~2 m at ω = 400 up to a few hundred m at 2000 (g = 1e-4).
    for &mu in &[0.2, 0.27, 0.5, 0.63, 0.9] {
        let min = p.forward(&q(400.0, mu, 0.1)).unwrap().range_m(G);
        let max = p.forward(&q(2000.0, mu, 0.1)).unwrap().range_m(G);
        for k in 0..=20 {
            let d = min + (max - min) * k as f32 / 20.0;
            assert_inverse_reproduces(&p, mu, d, Direction::Positive);
            assert_inverse_reproduces(&p, mu, d, Direction::Negative);
        }
    }
}

#[test]
fn limits_saturate_and_say_which() {
    let t = synthetic(false);
    // Beyond the table: capped at its last ω.
    let p = Planner::from_table(&t, rigid(), limits());
    let plan = p.plan(&req(0.5, 0.05, 1e6, Direction::Positive)).unwrap();
    assert_eq!(plan.limited_by, Some(Limit::TableCoverage));
    assert_eq!(plan.omega_rad_s, 2000.0);
    // Torquer limit inside the table.
    let l = Limits::new(900.0, 10.0, 0.5).unwrap();
    let p = Planner::from_table(&t, rigid(), l);
    let plan = p.plan(&req(0.5, 0.05, 1e6, Direction::Negative)).unwrap();
    assert_eq!(plan.limited_by, Some(Limit::TorquerOmega));
    assert_eq!(plan.omega_rad_s, -900.0);
    // Escape speed: cap the speed at 0.5 × 0.06 = 0.03 m/s.
    let l = Limits::new(2500.0, 0.06, 0.5).unwrap();
    let p = Planner::from_table(&t, rigid(), l);
    let plan = p.plan(&req(0.5, 0.05, 1e6, Direction::Positive)).unwrap();
    assert_eq!(plan.limited_by, Some(Limit::EscapeSpeed));
    assert!(
        plan.speed_m_s <= 0.03 && plan.speed_m_s > 0.0299,
        "{plan:?}"
    );
    // No safe hop at all.
    let l = Limits::new(2500.0, 0.001, 0.5).unwrap();
    let p = Planner::from_table(&t, rigid(), l);
    assert_eq!(
        p.plan(&req(0.5, 0.05, 10.0, Direction::Positive)),
        Err(PlanError::Limit(Limit::EscapeSpeed))
    );
    let l = Limits::new(100.0, 10.0, 0.5).unwrap();
    let p = Planner::from_table(&t, rigid(), l);
    assert_eq!(
        p.plan(&req(0.5, 0.05, 10.0, Direction::Positive)),
        Err(PlanError::Limit(Limit::TorquerOmega))
    );
    // Too short a hop.
    let p = Planner::from_table(&t, rigid(), limits());
    assert!(matches!(
        p.plan(&req(0.5, 0.05, 0.01, Direction::Positive)),
        Err(PlanError::TooShort { .. })
    ));
}

#[test]
fn stuck_low_omega_cells_move_the_start_of_the_table() {
    let t = synthetic(true);
    let p = Planner::from_table(&t, rigid(), limits());
    // μ = 0.1: the ω = 200 node is stuck; the smallest hop is the ω = 400 one.
    let min = p.forward(&q(400.0, 0.1, 0.1)).unwrap().range_m(G);
    assert_eq!(
        p.plan(&req(0.1, 0.0, min * 0.5, Direction::Positive)),
        Err(PlanError::TooShort { min_range_m: min })
    );
    let plan = p
        .plan(&req(0.1, 0.0, min * 3.0, Direction::Positive))
        .unwrap();
    assert!(plan.omega_rad_s > 400.0);
}

fn absurd_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(0.0f32),
        Just(-0.0f32),
        Just(f32::MIN_POSITIVE),
        Just(f32::MAX),
        Just(1e-30f32),
        Just(1e30f32),
        -1e3f32..1e3,
        0.0f32..2.0,
        any::<f32>(),
    ]
}

fn check_limits(p: &Planner<'_>, r: &HopRequest) -> Result<(), TestCaseError> {
    let l = p.limits();
    let res = p.plan(r);
    if let Ok(plan) = res {
        let cap = l.max_speed_m_s();
        prop_assert!(plan.omega_rad_s.abs() <= l.omega_max_rad_s(), "{plan:?}");
        prop_assert!(plan.speed_m_s <= cap, "{plan:?} cap {cap}");
        prop_assert!(
            plan.vx_m_s.hypot(plan.vy_m_s) <= cap * (1.0 + 1e-6),
            "{plan:?}"
        );
        // The forward prediction at the commanded ω agrees.
        let f = p
            .forward(&ForwardQuery {
                omega_rad_s: plan.omega_rad_s,
                mu: r.mu.mu,
                mu_r: r.mu_r,
                g_m_s2: r.g_m_s2,
            })
            .unwrap();
        prop_assert!(f.speed_m_s <= cap);
        prop_assert!(
            plan.omega_rad_s.is_finite() && plan.range_m.is_finite() || plan.range_m.is_infinite()
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn limits_are_never_exceeded(
        mu in absurd_f32(), sigma in absurd_f32(), g in absurd_f32(), d in absurd_f32(),
        mu_r in proptest::option::of(absurd_f32()), neg in any::<bool>(),
        omega_max in 50.0f32..3000.0, v_esc in 1e-4f32..5.0, frac in 0.01f32..=1.0,
    ) {
        let t = synthetic(true);
        let l = Limits::new(omega_max, v_esc, frac).unwrap();
        let r = HopRequest {
            mu: MuEstimate { mu, sigma },
            mu_r,
            g_m_s2: g,
            distance_m: d,
            direction: if neg { Direction::Negative } else { Direction::Positive },
        };
        check_limits(&Planner::from_table(&t, rigid(), l), &r)?;
        check_limits(&Planner::rigid_only(rigid(), l, FallbackReason::NoTable), &r)?;
        // Also with plausible values in range, which mostly succeed.
        let r2 = HopRequest {
            mu: MuEstimate { mu: 0.1 + (mu.abs() % 0.8), sigma: 0.05 },
            mu_r: Some(0.2),
            g_m_s2: G,
            distance_m: 1.0 + d.abs() % 1000.0,
            ..r
        };
        if r2.mu.mu.is_finite() && r2.distance_m.is_finite() {
            check_limits(&Planner::from_table(&t, rigid(), l), &r2)?;
            check_limits(&Planner::rigid_only(rigid(), l, FallbackReason::NoTable), &r2)?;
        }
    }
}

/// A deterministic normal generator for the tests: Box–Muller over the beds' PRNG
/// (`Xoshiro256PlusPlus`).
struct Noise(rand_xoshiro::Xoshiro256PlusPlus);

impl Noise {
    fn new(seed: u64) -> Self {
        use rand_core::SeedableRng;
        Noise(rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed))
    }
    fn uniform(&mut self) -> f64 {
        let bits = rand_core::Rng::next_u64(&mut self.0);
        ((bits >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f32 {
        let (u, v) = (self.uniform(), self.uniform());
        ((-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()) as f32
    }
}

#[test]
fn ground_learning_converges_to_the_true_mu() {
    let t = synthetic(true);
    let p = Planner::from_table(&t, rigid(), limits());
    let mut noise = Noise::new(0x9E37_79B9_7F4A_7C15);
    for &mu_true in &[0.18f32, 0.42, 0.77] {
        let mut est = GroundEstimator::<16>::new(MuEstimate {
            mu: 0.5,
            sigma: 0.3,
        })
        .unwrap();
        let mut sigmas = std::vec::Vec::new();
        for hop in 0..12 {
            let omega = [600.0f32, -900.0, 1300.0, -1700.0][hop % 4];
            let truth = p.forward(&q(omega, mu_true, 0.1)).unwrap();
            let (st, sv) = (1.0f32, 0.03 * truth.speed_m_s);
            let obs = HopObservation {
                omega_rad_s: omega,
                theta_deg: truth.theta_deg + st * noise.normal(),
                speed_m_s: truth.speed_m_s + sv * noise.normal(),
                theta_sigma_deg: st,
                speed_sigma_m_s: sv,
                mu_r: Some(0.1),
                g_m_s2: G,
            };
            let m = p.observe(&obs).unwrap();
            assert_eq!(m.source, Source::Table);
            let e = est.update(&m).unwrap();
            sigmas.push(e.sigma);
        }
        let e = est.estimate();
        assert!(
            (e.mu - mu_true).abs() < 0.03 && (e.mu - mu_true).abs() < 3.0 * e.sigma,
            "μ_true {mu_true}: estimate {e:?}"
        );
        assert!(e.sigma < 0.03, "{e:?}");
        assert!(sigmas.last().unwrap() < &sigmas[0], "{sigmas:?}");
    }
}

#[test]
fn one_noise_free_observation_recovers_mu() {
    let t = synthetic(false);
    let p = Planner::from_table(&t, rigid(), limits());
    for &mu_true in &[0.1f32, 0.25, 0.6, 0.9] {
        let truth = p.forward(&q(1200.0, mu_true, 0.3)).unwrap();
        let m = p
            .observe(&HopObservation {
                omega_rad_s: 1200.0,
                theta_deg: truth.theta_deg,
                speed_m_s: truth.speed_m_s,
                theta_sigma_deg: 1.0,
                speed_sigma_m_s: 0.01,
                mu_r: Some(0.3),
                g_m_s2: G,
            })
            .unwrap();
        assert!((m.mu - mu_true).abs() < 1e-3, "{mu_true}: {m:?}");
        assert!(m.chi2 < 1e-4);
        assert_eq!(m.at_bound, mu_true == 0.1 || mu_true == 0.9);
    }
    // An observation far outside the table: μ at the bound, σ inflated.
    let m = p
        .observe(&HopObservation {
            omega_rad_s: 1200.0,
            theta_deg: 60.0,
            speed_m_s: 0.01,
            theta_sigma_deg: 1.0,
            speed_sigma_m_s: 0.001,
            mu_r: Some(0.3),
            g_m_s2: G,
        })
        .unwrap();
    assert!(m.at_bound && m.chi2 > 100.0, "{m:?}");
}

#[test]
fn a_corrupted_table_makes_the_planner_fall_back() {
    let t = synthetic(true);
    let mut bytes = std::vec![0u8; t.encoded_len().unwrap()];
    t.encode(&mut bytes).unwrap();
    bytes[200] ^= 0x40;
    let decoded = Table::<128>::decode(&bytes);
    let Err(err @ crate::table::TableError::Crc { .. }) = decoded else {
        panic!("expected a CRC error, got {decoded:?}");
    };
    let p = Planner::from_decoded(decoded.as_ref(), rigid(), limits());
    let reason = FallbackReason::Rejected(err);
    assert_eq!(p.source(), Source::RigidFallback { reason });
    let plan = p.plan(&req(0.5, 0.05, 5.0, Direction::Positive)).unwrap();
    assert_eq!(plan.source, Source::RigidFallback { reason });
    assert!((plan.theta_deg - 0.5f32.atan().to_degrees()).abs() < 1e-4);
    assert!((plan.range_m - 5.0).abs() < 0.01 * 5.0, "{plan:?}");
    let f = p.forward(&q(plan.omega_rad_s, 0.5, 0.1)).unwrap();
    assert_eq!(f.source, Source::RigidFallback { reason });
    assert!((f.range_m(G) - 5.0).abs() < 0.05);
    // No table at all.
    let empty = Table::<128>::empty();
    let p = Planner::from_table(&empty, rigid(), limits());
    assert_eq!(
        p.source(),
        Source::RigidFallback {
            reason: FallbackReason::NoTable
        }
    );
    // A valid table does not fall back.
    let mut good = std::vec![0u8; t.encoded_len().unwrap()];
    t.encode(&mut good).unwrap();
    let decoded = Table::<128>::decode(&good);
    let p = Planner::from_decoded(decoded.as_ref(), rigid(), limits());
    assert_eq!(p.source(), Source::Table);
}

#[test]
fn rigid_model_follows_atan_mu_and_linear_speed() {
    let r = rigid();
    // c = 6 √(1 + μ²) I_w / ((5 + 3μ) M a) at μ = 0.5.
    let c = 6.0 * (1.25f32).sqrt() * 5e-5 / (6.5 * 0.05);
    assert!((r.speed_per_omega() - c).abs() < 1e-9);
    let p = Planner::rigid_only(r, limits(), FallbackReason::NoTable);
    for &mu in &[0.1f32, 0.5, 0.9] {
        let f = p.forward(&q(1000.0, mu, 0.2)).unwrap();
        assert!((f.theta_deg - mu.atan().to_degrees()).abs() < 1e-4);
        assert!((f.vx_m_s / f.vy_m_s - mu).abs() < 1e-5);
        assert!((f.speed_m_s - 1000.0 * c).abs() < 1e-6);
        let f2 = p.forward(&q(-2000.0, mu, 0.2)).unwrap();
        assert!((f2.speed_m_s - 2.0 * f.speed_m_s).abs() < 1e-6);
        assert!(f2.vx_m_s < 0.0);
        // Learning from a rigid hop recovers μ = tan θ.
        let m = p
            .observe(&HopObservation {
                omega_rad_s: -2000.0,
                theta_deg: f2.theta_deg,
                speed_m_s: f2.speed_m_s,
                theta_sigma_deg: 1.0,
                speed_sigma_m_s: 0.01,
                mu_r: None,
                g_m_s2: G,
            })
            .unwrap();
        assert!((m.mu - mu).abs() < 1e-5);
        assert!((m.sigma - 1f32.to_radians() * (1.0 + mu * mu)).abs() < 1e-6);
    }
    assert_eq!(
        p.plan(&req(0.0, 0.1, 5.0, Direction::Positive)),
        Err(PlanError::Unreachable)
    );
    assert_eq!(
        RigidModel::new(0.0),
        Err(PlanError::InvalidInput(Input::RigidCoefficient))
    );
    assert!(RigidModel::from_rover(1.0, f32::NAN, 5e-5, 0.5).is_err());
}
