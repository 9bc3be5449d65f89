//! The batched contact law (`LawBatch`, core/src/contact/batch.rs) gives the scalar law's
//! (`contact::resolve`) output and new history, bit for bit, lane for lane.
//!
//! Randomised batches in f32 (8 lanes) and f64 (4 lanes), full and partial (1 to L − 1
//! contacts), in regimes that reach every select of the law:
//!
//! * normal only: no tangential motion, no spin, no history; some contacts separating
//!   fast enough that the normal force clamps at zero;
//! * sticking: small tangential speeds and springs under a large μ;
//! * sliding: large tangential speeds or springs under a small μ (the Coulomb cap);
//! * rolling at the cap: large relative spins and moments (full mobilisation);
//! * everything mixed: each lane its own material pair, tangential form, damping model
//!   and rolling damping.
//!
//! Every tangential form (`TangentialModel::ALL`) and both damping models are run in each
//! regime, with and without rolling damping. Each regime also counts what it reached
//! (sliding lanes, capped rolling moments, rescaled springs, clamped normal forces), so a
//! regime that misses its purpose fails. Two checks show the comparison can fail: a
//! one-ulp change of one lane's input changes that lane's bits (and no other lane's).

use hop_core::contact::damping::DampingModel;
use hop_core::contact::rolling::RollingState;
use hop_core::contact::tangential::{TangentialModel, TangentialState};
use hop_core::contact::{
    ContactGeometry, ContactHistory, ContactOutput, Kinematics, LANES_F32, LANES_F64, LawBatch,
    PairLaw, resolve,
};
use hop_core::{Material, Real, Vec2};
use hop_tests::SplitMix;

/// What a random contact is drawn for.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Regime {
    NormalOnly,
    Sticking,
    Sliding,
    RollingCap,
    Mixed,
}

const REGIMES: [Regime; 5] = [
    Regime::NormalOnly,
    Regime::Sticking,
    Regime::Sliding,
    Regime::RollingCap,
    Regime::Mixed,
];

/// The law's choices of one case (Mixed draws its own per contact).
#[derive(Debug, Clone, Copy)]
struct Choice {
    model: TangentialModel,
    damping: DampingModel,
    rolling_damping: f64,
}

/// The surfaces' restitutions (e = 1: no damping).
const RESTITUTIONS: [f64; 7] = [0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0];

/// The calibrated damping ratio of restitution `e`, computed once per e: the bisection
/// (48 impact integrations) costs ≈ 0.1 s, and the law's mixing rule
/// (`PairLaw::between`) turns β into the normal damping −2 √(5/6) β as here.
fn calibrated_beta(e: f64) -> f64 {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    static CACHE: OnceLock<Mutex<HashMap<u64, f64>>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    let mut map = cache.lock().expect("cache");
    *map.entry(e.to_bits()).or_insert_with(|| {
        hop_core::contact::damping::damping_beta(e, DampingModel::Calibrated).expect("beta")
    })
}

/// One contact: the scalar law's arguments.
#[derive(Debug, Clone, Copy)]
struct Case<R: Real> {
    g: ContactGeometry<R>,
    m_star: R,
    rolling_inertia: R,
    k: Kinematics<R>,
    law: PairLaw<R>,
    history: ContactHistory<R>,
}

fn v2<R: Real>(x: f64, y: f64) -> Vec2<R> {
    Vec2::new(R::from_f64(x), R::from_f64(y))
}

/// ±1 at random.
fn sign(rng: &mut SplitMix) -> f64 {
    if rng.unit() < 0.5 { -1.0 } else { 1.0 }
}

/// log-uniform in [lo, hi).
fn log_range(rng: &mut SplitMix, lo: f64, hi: f64) -> f64 {
    (rng.range(lo.ln(), hi.ln())).exp()
}

/// A random contact of `regime` under `choice`.
fn draw<R: Real>(rng: &mut SplitMix, regime: Regime, choice: Choice) -> Case<R> {
    let choice = if regime == Regime::Mixed {
        Choice {
            model: TangentialModel::ALL[(rng.next_u64() % 4) as usize],
            damping: if rng.unit() < 0.5 {
                DampingModel::Seed
            } else {
                DampingModel::Calibrated
            },
            rolling_damping: if rng.unit() < 0.5 {
                0.0
            } else {
                rng.range(0.05, 1.0)
            },
        }
    } else {
        choice
    };
    let (mu, mu_r) = match regime {
        Regime::NormalOnly => (rng.range(0.0, 1.0), rng.range(0.0, 0.5)),
        Regime::Sticking => (rng.range(5.0, 20.0), rng.range(0.1, 0.5)),
        Regime::Sliding => (rng.range(0.0, 0.3), rng.range(0.0, 0.3)),
        Regime::RollingCap => (rng.range(0.2, 1.0), rng.range(0.01, 0.1)),
        Regime::Mixed => (rng.range(0.0, 2.0), rng.range(0.0, 0.5)),
    };
    let sphere = Material {
        young: log_range(rng, 1.0e6, 1.0e9),
        poisson: rng.range(0.1, 0.45),
        restitution: rng.range(0.05, 1.0),
        ..Material::sand(mu, mu_r)
    };
    let surface = Material {
        young: log_range(rng, 1.0e6, 1.0e12),
        restitution: RESTITUTIONS[(rng.next_u64() % RESTITUTIONS.len() as u64) as usize],
        tangential: choice.model,
        rolling_damping: choice.rolling_damping,
        ..Material::sand(mu, mu_r)
    };
    let mut law_f64 = PairLaw::<f64>::between(&sphere, &surface, DampingModel::Seed).expect("law");
    if choice.damping == DampingModel::Calibrated {
        law_f64.normal.damping =
            -2.0 * (5.0f64 / 6.0).sqrt() * calibrated_beta(surface.restitution);
    }
    let law = PairLaw::<R> {
        normal: hop_core::contact::normal::NormalParams {
            e_star: R::from_f64(law_f64.normal.e_star),
            damping: R::from_f64(law_f64.normal.damping),
        },
        tangential: hop_core::contact::tangential::TangentialParams {
            g_star: R::from_f64(law_f64.tangential.g_star),
            damping_ratio: R::from_f64(law_f64.tangential.damping_ratio),
            friction: R::from_f64(law_f64.tangential.friction),
            model: law_f64.tangential.model,
        },
        rolling: hop_core::contact::rolling::RollingParams {
            friction: R::from_f64(law_f64.rolling.friction),
            stiffness_factor: R::from_f64(law_f64.rolling.stiffness_factor),
            damping_ratio: R::from_f64(law_f64.rolling.damping_ratio),
        },
    };

    let angle = rng.range(0.0, std::f64::consts::TAU);
    let (nx, ny) = (angle.cos(), angle.sin());
    let r_i = log_range(rng, 1.0e-4, 1.0e-2);
    let wall = rng.unit() < 0.3;
    let r_star = if wall {
        r_i
    } else {
        let r_j = log_range(rng, 1.0e-4, 1.0e-2);
        r_i * r_j / (r_i + r_j)
    };
    let overlap = r_star
        * if matches!(regime, Regime::Sticking | Regime::RollingCap) {
            log_range(rng, 1.0e-5, 1.0e-2)
        } else {
            log_range(rng, 1.0e-7, 1.0e-2)
        };
    let lever = r_i - 0.5 * overlap;
    let m_i = 2650.0 * std::f64::consts::PI * r_i * r_i;
    let m_star = if wall { m_i } else { m_i * rng.range(0.1, 0.5) };
    let rolling_inertia = if choice.rolling_damping > 0.0 {
        1.4 * m_i * r_i * r_i * rng.range(0.2, 1.0)
    } else {
        0.0
    };
    // Hertz force scale at this overlap, for springs and moments of the right size.
    let f_scale = 4.0 / 3.0 * law_f64.normal.e_star * (r_star * overlap).sqrt() * overlap;
    let k_t = 8.0 * law_f64.tangential.g_star * (r_star * overlap).sqrt();

    let v_n = match regime {
        Regime::NormalOnly if rng.unit() < 0.3 => rng.range(1.0, 10.0),
        Regime::Sticking | Regime::RollingCap if rng.unit() < 0.3 => log_range(rng, 1.0e-7, 1.0e-5),
        Regime::Sticking | Regime::RollingCap => -log_range(rng, 1.0e-6, 1.0e-2),
        _ => sign(rng) * (log_range(rng, 1.0e-5, 0.5)),
    };
    let v_t = match regime {
        Regime::NormalOnly => 0.0,
        Regime::Sticking => sign(rng) * (log_range(rng, 1.0e-7, 1.0e-4)),
        Regime::Sliding => sign(rng) * (log_range(rng, 0.1, 5.0)),
        Regime::RollingCap | Regime::Mixed => sign(rng) * (log_range(rng, 1.0e-6, 2.0)),
    };
    let spin = match regime {
        Regime::NormalOnly => 0.0,
        Regime::Sticking => sign(rng) * (log_range(rng, 1.0e-3, 1.0)),
        Regime::RollingCap => sign(rng) * (log_range(rng, 1.0e2, 1.0e4)),
        Regime::Sliding | Regime::Mixed => sign(rng) * (log_range(rng, 1.0e-3, 1.0e3)),
    };
    let spring_force = match regime {
        Regime::NormalOnly => 0.0,
        Regime::Sticking => sign(rng) * (f_scale * rng.range(0.0, 0.5)),
        Regime::Sliding => sign(rng) * (f_scale * rng.range(0.5, 3.0)),
        Regime::RollingCap | Regime::Mixed => sign(rng) * (f_scale * rng.range(0.0, 2.0)),
    };
    let spring = if law_f64.tangential.model.stores_force() {
        spring_force
    } else {
        -spring_force / k_t
    };
    let moment = match regime {
        Regime::NormalOnly => 0.0,
        // Already at or beyond the cap, wound further by the spin.
        Regime::RollingCap => -spin.signum() * mu_r * r_star * f_scale * rng.range(1.2, 3.0),
        _ => sign(rng) * (mu_r * r_star * f_scale * rng.range(0.0, 1.5)),
    };
    // Velocities whose relative motion at the contact is (v_n, v_t) along (n, t), split
    // between the bodies, with the spins adding the given relative spin.
    let (tx, ty) = (-ny, nx);
    let omega_j = if wall || regime == Regime::NormalOnly {
        0.0
    } else {
        sign(rng) * (rng.range(0.0, 100.0))
    };
    let omega_i = omega_j + spin;
    let v_rel = (v_n * nx + v_t * tx, v_n * ny + v_t * ty);
    let v_j = if wall {
        (0.0, 0.0)
    } else {
        (rng.range(-0.1, 0.1), rng.range(-0.1, 0.1))
    };
    // ω ẑ × ℓ for ℓ_i = −n l, ℓ_j = n l.
    let spin_i = (omega_i * ny * lever, -omega_i * nx * lever);
    let spin_j = (-omega_j * ny * lever, omega_j * nx * lever);
    let v_i = (
        v_j.0 + v_rel.0 - spin_i.0 + spin_j.0,
        v_j.1 + v_rel.1 - spin_i.1 + spin_j.1,
    );
    Case {
        g: ContactGeometry {
            normal: v2(nx, ny),
            overlap: R::from_f64(overlap),
            r_star: R::from_f64(r_star),
            lever_i: v2(-nx * lever, -ny * lever),
            lever_j: v2(nx * lever, ny * lever),
        },
        m_star: R::from_f64(m_star),
        rolling_inertia: R::from_f64(rolling_inertia),
        k: Kinematics {
            v_i: v2(v_i.0, v_i.1),
            omega_i: R::from_f64(omega_i),
            v_j: v2(v_j.0, v_j.1),
            omega_j: R::from_f64(omega_j),
        },
        law,
        history: ContactHistory {
            tangential: TangentialState {
                spring: R::from_f64(spring),
            },
            rolling: RollingState {
                moment: R::from_f64(moment),
            },
        },
    }
}

/// Every bit of an output and a history.
fn bits<R: Real>(out: &ContactOutput<R>, h: &ContactHistory<R>) -> [u64; 8] {
    [
        out.force_on_i.x.bits(),
        out.force_on_i.y.bits(),
        out.torque_on_i.bits(),
        out.torque_on_j.bits(),
        out.normal_force.bits(),
        out.elastic_energy.bits(),
        u64::from(out.sliding),
        h.tangential.spring.bits() ^ h.rolling.moment.bits().rotate_left(32),
    ]
}

/// The scalar law on each case: output and new history.
fn scalar<R: Real>(cases: &[Case<R>], dt: R) -> Vec<(ContactOutput<R>, ContactHistory<R>)> {
    cases
        .iter()
        .map(|c| {
            let mut h = c.history;
            let out = resolve(&c.g, c.m_star, c.rolling_inertia, &c.k, &c.law, &mut h, dt);
            (out, h)
        })
        .collect()
}

/// The batched law on the cases (at most L): output and new history of each.
fn batched<R: Real, const L: usize>(
    cases: &[Case<R>],
    dt: R,
) -> Vec<(ContactOutput<R>, ContactHistory<R>)> {
    let mut b = LawBatch::<R, L>::new();
    for c in cases {
        assert!(b.push(&c.g, c.m_star, c.rolling_inertia, &c.k, &c.law, &c.history));
    }
    assert_eq!(b.len(), cases.len());
    b.resolve(dt);
    assert!(b.output(cases.len()).is_none() && b.history(cases.len()).is_none());
    (0..cases.len())
        .map(|l| (b.output(l).expect("lane"), b.history(l).expect("lane")))
        .collect()
}

/// What the cases of a regime reached.
#[derive(Debug, Default)]
struct Reached {
    contacts: usize,
    sliding: usize,
    sticking_with_force: usize,
    rolling_capped: usize,
    rolling_damped: usize,
    rescaled: usize,
    normal_clamped: usize,
    negligible_tangential: usize,
}

impl Reached {
    fn count<R: Real>(&mut self, c: &Case<R>, out: &ContactOutput<R>, h: &ContactHistory<R>) {
        self.contacts += 1;
        if out.sliding {
            self.sliding += 1;
        } else if out.force_on_i != Vec2::zeros() && c.history.tangential.spring != R::ZERO {
            self.sticking_with_force += 1;
        }
        let limit = c.law.rolling.friction * c.g.r_star * out.normal_force;
        if limit > R::ZERO && h.rolling.moment.abs() == limit {
            self.rolling_capped += 1;
        } else if c.law.rolling.is_damped() && limit > R::ZERO {
            self.rolling_damped += 1;
        }
        let v_rel = (c.k.v_i
            + Vec2::new(-c.k.omega_i * c.g.lever_i.y, c.k.omega_i * c.g.lever_i.x))
            - (c.k.v_j + Vec2::new(-c.k.omega_j * c.g.lever_j.y, c.k.omega_j * c.g.lever_j.x));
        if c.law.tangential.model.rescales() && v_rel.dot(&c.g.normal) > R::ZERO {
            self.rescaled += 1;
        }
        if out.normal_force == R::ZERO {
            self.normal_clamped += 1;
        }
        let t = Vec2::new(-c.g.normal.y, c.g.normal.x);
        let f_t = out.force_on_i.dot(&t).abs();
        if f_t <= R::from_f64(1e-3) * out.normal_force || f_t < R::from_f64(1e-20) {
            self.negligible_tangential += 1;
        }
    }
}

/// `rounds` batches of every size 1..=L per regime and law choice, each compared bit for
/// bit with the scalar law; returns what each regime reached.
fn check<R: Real, const L: usize>(seed: u64, rounds: usize) -> Vec<(Regime, Reached)> {
    let mut rng = SplitMix::new(seed);
    let dt = R::from_f64(3.0e-6);
    let mut reached = Vec::new();
    for regime in REGIMES {
        let mut r = Reached::default();
        for model in TangentialModel::ALL {
            for damping in [DampingModel::Seed, DampingModel::Calibrated] {
                for rolling_damping in [0.0, 0.3] {
                    let choice = Choice {
                        model,
                        damping,
                        rolling_damping,
                    };
                    for round in 0..rounds {
                        let n = 1 + round % L;
                        let cases: Vec<Case<R>> =
                            (0..n).map(|_| draw(&mut rng, regime, choice)).collect();
                        let want = scalar(&cases, dt);
                        let got = batched::<R, L>(&cases, dt);
                        for (lane, ((c, w), g)) in cases.iter().zip(&want).zip(&got).enumerate() {
                            assert_eq!(
                                bits(&w.0, &w.1),
                                bits(&g.0, &g.1),
                                "{} {regime:?} {choice:?}, lane {lane} of {n}: scalar {w:?}, \
                                 batch {g:?}, case {c:?}",
                                R::NAME
                            );
                            r.count(c, &w.0, &w.1);
                        }
                    }
                }
            }
        }
        reached.push((regime, r));
    }
    reached
}

/// Each regime reached what it is drawn for.
fn assert_reached(reached: &[(Regime, Reached)]) {
    for (regime, r) in reached {
        let share = |k: usize| k as f64 / r.contacts as f64;
        match regime {
            Regime::NormalOnly => {
                assert!(share(r.normal_clamped) > 0.05, "{regime:?}: {r:?}");
                assert!(share(r.negligible_tangential) > 0.99, "{regime:?}: {r:?}");
            }
            Regime::Sticking => {
                assert!(share(r.sticking_with_force) > 0.8, "{regime:?}: {r:?}");
                assert!(share(r.rolling_damped) > 0.1, "{regime:?}: {r:?}");
            }
            Regime::Sliding => assert!(share(r.sliding) > 0.8, "{regime:?}: {r:?}"),
            Regime::RollingCap => assert!(share(r.rolling_capped) > 0.6, "{regime:?}: {r:?}"),
            Regime::Mixed => {
                for k in [
                    r.sliding,
                    r.sticking_with_force,
                    r.rolling_capped,
                    r.rolling_damped,
                    r.rescaled,
                    r.normal_clamped,
                ] {
                    assert!(share(k) > 0.02, "{regime:?}: {r:?}");
                }
            }
        }
        if *regime != Regime::NormalOnly {
            assert!(share(r.rescaled) > 0.05, "{regime:?}: {r:?}");
        }
    }
}

#[test]
fn f64_batches_are_the_scalar_law_bit_for_bit() {
    assert_reached(&check::<f64, LANES_F64>(1, 40));
}

#[test]
fn f32_batches_are_the_scalar_law_bit_for_bit() {
    assert_reached(&check::<f32, LANES_F32>(2, 80));
}

/// Other lane counts than the engine's (the kernel is generic in L).
#[test]
fn any_lane_count_is_the_scalar_law() {
    check::<f64, 1>(3, 4);
    check::<f64, 7>(4, 14);
    check::<f32, 16>(5, 32);
}

/// A batch reused for fewer contacts computes its stale lanes and reports only the new.
#[test]
fn a_reused_batch_forgets_its_old_contacts() {
    let mut rng = SplitMix::new(6);
    let choice = Choice {
        model: TangentialModel::Rescale,
        damping: DampingModel::Seed,
        rolling_damping: 0.3,
    };
    let dt = 3.0e-6;
    let mut b = LawBatch::<f64, LANES_F64>::new();
    for _ in 0..LANES_F64 {
        let c = draw::<f64>(&mut rng, Regime::Mixed, choice);
        assert!(b.push(&c.g, c.m_star, c.rolling_inertia, &c.k, &c.law, &c.history));
    }
    assert!(b.is_full());
    let extra = draw::<f64>(&mut rng, Regime::Mixed, choice);
    assert!(!b.push(
        &extra.g,
        extra.m_star,
        extra.rolling_inertia,
        &extra.k,
        &extra.law,
        &extra.history
    ));
    b.resolve(dt);
    b.clear();
    assert!(b.is_empty());
    let c = draw::<f64>(&mut rng, Regime::Sliding, choice);
    assert!(b.push(&c.g, c.m_star, c.rolling_inertia, &c.k, &c.law, &c.history));
    b.resolve(dt);
    let want = scalar(&[c], dt);
    let got = (b.output(0).expect("lane"), b.history(0).expect("lane"));
    assert_eq!(bits(&want[0].0, &want[0].1), bits(&got.0, &got.1));
    assert!(b.output(1).is_none());
}

/// The comparison can fail: one ulp more overlap in one lane changes that lane's bits
/// and leaves every other lane's alone.
#[test]
fn a_one_ulp_change_shows_in_its_lane_only() {
    fn run<R: Real, const L: usize>(seed: u64, next_up: fn(R) -> R) {
        let mut rng = SplitMix::new(seed);
        let choice = Choice {
            model: TangentialModel::History,
            damping: DampingModel::Seed,
            rolling_damping: 0.0,
        };
        let dt = R::from_f64(3.0e-6);
        let cases: Vec<Case<R>> = (0..L)
            .map(|_| draw(&mut rng, Regime::Sticking, choice))
            .collect();
        let want = batched::<R, L>(&cases, dt);
        for lane in 0..L {
            let mut changed = cases.clone();
            changed[lane].g.overlap = next_up(changed[lane].g.overlap);
            let got = batched::<R, L>(&changed, dt);
            for (k, (w, g)) in want.iter().zip(&got).enumerate() {
                let same = bits(&w.0, &w.1) == bits(&g.0, &g.1);
                assert_eq!(
                    same,
                    k != lane,
                    "{}: changed lane {lane}, lane {k}",
                    R::NAME
                );
            }
            // And the scalar law sees the change as the batch does.
            let scalar_changed = scalar(&changed, dt);
            assert_eq!(
                bits(&scalar_changed[lane].0, &scalar_changed[lane].1),
                bits(&got[lane].0, &got[lane].1)
            );
        }
    }
    run::<f64, LANES_F64>(7, |x| f64::from_bits(x.to_bits() + 1));
    run::<f32, LANES_F32>(8, |x| f32::from_bits(x.to_bits() + 1));
}

/// Records the law's own speed, scalar against batched, on 12 400 contacts (the paper
/// bed's count) of the sticking regime under the default law (`history`, seed damping, no
/// rolling damping), as the staged resolve stage runs them: gathered into batches, resolved,
/// written back. Run with `cargo test --release -p hop-tests --test verify -- --ignored
/// record_batch_speed --nocapture` (BENCHMARKS.md, "Batched contact law").
#[test]
#[ignore = "speed recorder"]
fn record_batch_speed() {
    fn time<R: Real, const L: usize>(name: &str) {
        let mut rng = SplitMix::new(9);
        let choice = Choice {
            model: TangentialModel::History,
            damping: DampingModel::Seed,
            rolling_damping: 0.0,
        };
        let cases: Vec<Case<R>> = (0..12_400)
            .map(|_| draw(&mut rng, Regime::Sticking, choice))
            .collect();
        let dt = R::from_f64(3.0e-6);
        let reps = 200;
        let (mut best_scalar, mut best_batch) = (f64::MAX, f64::MAX);
        let mut sink = R::ZERO;
        for _ in 0..5 {
            let mut hist: Vec<ContactHistory<R>> = cases.iter().map(|c| c.history).collect();
            let t = std::time::Instant::now();
            for _ in 0..reps {
                for (c, h) in cases.iter().zip(hist.iter_mut()) {
                    let out = resolve(&c.g, c.m_star, c.rolling_inertia, &c.k, &c.law, h, dt);
                    sink += out.torque_on_i;
                }
            }
            best_scalar = best_scalar.min(t.elapsed().as_secs_f64());
            let mut hist_b: Vec<ContactHistory<R>> = cases.iter().map(|c| c.history).collect();
            let mut b = LawBatch::<R, L>::new();
            let t = std::time::Instant::now();
            for _ in 0..reps {
                for (cs, hs) in cases.chunks(L).zip(hist_b.chunks_mut(L)) {
                    b.clear();
                    for (c, h) in cs.iter().zip(hs.iter()) {
                        b.push(&c.g, c.m_star, c.rolling_inertia, &c.k, &c.law, h);
                    }
                    b.resolve(dt);
                    for (l, h) in hs.iter_mut().enumerate() {
                        if let (Some(out), Some(new)) = (b.output(l), b.history(l)) {
                            sink += out.torque_on_i;
                            *h = new;
                        }
                    }
                }
            }
            best_batch = best_batch.min(t.elapsed().as_secs_f64());
            assert_eq!(hist, hist_b);
        }
        let per = |s: f64| 1e9 * s / (reps * cases.len()) as f64;
        println!(
            "{name}: scalar {:.2} ns per contact, batch of {L} {:.2} ns (best of 5; {sink})",
            per(best_scalar),
            per(best_batch)
        );
    }
    time::<f64, LANES_F64>("f64");
    time::<f32, LANES_F32>("f32");
}
