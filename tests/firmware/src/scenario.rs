//! The computations that run both on target and on the host.
//!
//! This file depends on `hop_core` and `core` only. The firmware compiles it as
//! `hop_firmware::scenario`; the host test `tests/tests/qemu.rs` compiles the very same file
//! with `#[path = "../firmware/src/scenario.rs"] mod scenario;`, so both sides run one
//! definition of the parameters, the step count and the digest.

use hop_core::World;
use hop_core::bed::{BedError, BedParams, BedReport, build_bed, place_lattice};
use hop_core::math::{Digest, Real};

/// The on-target patch: 256 spheres, 8 contact pool entries each, 512 grid cells (the patch's
/// domain needs 16 × 24 = 384 cells of one largest diameter), no mass table (as the flight
/// worlds of `hop_core::onboard`).
pub type PatchWorld = World<f32, 256, 8, 512, 0>;

/// Seed of the patch lattice.
pub const SEED: u64 = 1;
/// Sliding friction μ of the patch sand.
pub const FRICTION: f64 = 0.5;
/// Rolling friction μ_r of the patch sand.
pub const ROLLING_FRICTION: f64 = 0.1;

/// The bed parameters of the on-target settle: `BedParams::patch256` with the constants above.
pub fn patch_params() -> BedParams {
    BedParams::patch256(FRICTION, ROLLING_FRICTION, SEED)
}

/// The full bed preparation of the patch (lattice, settle under 9.81 m/s² until the kinetic
/// energy threshold, switch to the scenario gravity, relax), in f32.
///
/// # Errors
/// Whatever `build_bed` returns.
pub fn settle(world: &mut PatchWorld) -> Result<BedReport, BedError> {
    build_bed(world, &patch_params())
}

/// The first `steps` steps of the same preparation: the lattice, then `steps` steps under
/// the preparation gravity (no energy checks). A cheaper run for repeated boots.
///
/// # Errors
/// Whatever `place_lattice` or `World::step` returns.
pub fn settle_prefix(world: &mut PatchWorld, steps: u64) -> Result<(), BedError> {
    place_lattice(world, &patch_params())?;
    for _ in 0..steps {
        world.step()?;
    }
    Ok(())
}

/// Number of `u32` words per sphere in [`sphere_bits`].
pub const STATE_WORDS: usize = 5;

/// The raw f32 bits of sphere `i`'s dynamic state: x, y, vx, vy, ω (a sphere's rotation
/// angle is not stored: no force depends on it).
pub fn sphere_bits(world: &PatchWorld, i: usize) -> Option<[u32; STATE_WORDS]> {
    let g = &world.grains();
    let (p, v, w) = (g.pos.get(i)?, g.vel.get(i)?, g.omega.get(i)?);
    Some([p.x, p.y, v.x, v.y, *w].map(f32::to_bits))
}

/// Number of samples of the libm check.
pub const MATH_SAMPLES: u32 = 2000;

/// FNV-1a digest over the bits of f32 libm results and arithmetic (sqrt, sin, cos, atan2,
/// exp, ln, powf, division) on `MATH_SAMPLES` arguments.
///
/// It checks the premise of the settle comparison: the same f32 code gives the same bits on
/// x86-64 and on the Cortex-M4F (software libm on both, no fused multiply-add).
pub fn math_digest() -> u64 {
    let mut d = Digest::default();
    let mut acc = 0.0f32;
    for i in 0..MATH_SAMPLES {
        let x = i as f32 * 0.013_7 + 0.001;
        let y = 1.0f32 - i as f32 * 0.000_9;
        let s = Real::sqrt(x);
        let a = Real::atan2(y, x);
        let e = Real::exp(-x);
        let l = Real::ln(x);
        let p = Real::powf(x, 0.4f32);
        let c = Real::cos(x) * Real::sin(y);
        // Separate multiply and add: Rust never contracts these into an FMA.
        acc = acc * 0.999 + s / (1.0 + x * x);
        for v in [s, a, e, l, p, c, acc] {
            d.push_real(v);
        }
    }
    d.0
}

// ---------------------------------------------------------------------------------------
// Onboard planner and reduced patch (issue 5, items 3 and 4): the firmware binaries
// `onboard` and `rover_cycle`, compared by `tests/tests/qemu_onboard.rs`.
// ---------------------------------------------------------------------------------------

use hop_core::hop::{HopOutcome, HopReport};
use hop_core::onboard::{CycleConfig, CycleReport};
use hop_core::planner::{
    Direction, ForwardQuery, HopObservation, HopPlan, HopRequest, Limit, Limits, MuEstimate,
    MuObservation, PlanError, Prediction, RigidModel,
};
use hop_core::table::Table;

/// The host-tools table of the onboard patch (`host-tools patch-study`, the sweep of the
/// candidate `spheres=1030,width=0.16,coarse=2.5` = `hop_core::onboard::patch_bed`: quick
/// grid ω 500/1000/2000 × μ 0.1/0.3/0.5/0.7, 2 seeds, f64): `fixtures/table.bin`, with its
/// CSV and provenance next to it.
pub static HOST_TABLE: &[u8] = include_bytes!("../fixtures/table.bin");
/// The settled reduced patch (`hop_core::onboard::patch_bed(PATCH_TRUE_MU, PATCH_MU_R,
/// PATCH_TRUE_SEED)`, f32, `bed::save`): the "true" ground of the rover cycle.
pub static PATCH_BED: &[u8] = include_bytes!("../fixtures/patch_bed.bin");
/// A table of the reduced patch itself (f32, seed 1 per μ; see `qemu_onboard.rs`,
/// `qemu_fixtures_are_reproducible`): the rover cycle's table.
pub static PATCH_TABLE: &[u8] = include_bytes!("../fixtures/patch_table.bin");

/// A settled graded patch (`hop_core::onboard::graded_patch_bed(GRADED_MU, PATCH_MU_R,
/// GRADED_SEED)`, f32, `bed::save`; see `qemu_onboard/graded.rs`).
pub static GRADED_BED: &[u8] = include_bytes!("../fixtures/graded_bed.bin");
/// Sand friction of the graded bed.
pub const GRADED_MU: f64 = 0.5;
/// Lattice seed of the graded bed.
pub const GRADED_SEED: u64 = 1;
/// Length of the graded hop segment after the torquer starts, s (≈ 600 steps after the
/// 5 ms rest): a whole graded hop is ≈ 10¹¹ instructions, too long for the test suite.
pub const GRADED_SEGMENT_S: f64 = 0.002;

/// The study's hop at [`PREDICT_OMEGA`] on the graded bed: the whole hop (`None`), or its
/// first `within_s` seconds after the torquer starts (outcome `timeout` unless it released
/// by then).
///
/// # Errors
/// Whatever `predict_hop_within` returns.
pub fn graded_hop(
    world: &mut hop_core::onboard::GradedPatchWorld,
    within_s: Option<f64>,
) -> Result<HopReport, hop_core::onboard::PatchError> {
    hop_core::onboard::predict_hop_within(world, GRADED_BED, PREDICT_OMEGA, f64::from(G), within_s)
}

/// The first [`GRADED_SEGMENT_S`] of [`graded_hop`].
///
/// # Errors
/// Whatever `predict_hop_within` returns.
pub fn graded_segment(
    world: &mut hop_core::onboard::GradedPatchWorld,
) -> Result<HopReport, hop_core::onboard::PatchError> {
    graded_hop(world, Some(GRADED_SEGMENT_S))
}

/// The full bed's quick table (`tables/paper_quick_4seeds`: 16 081 spheres, ω 500/1000/2000
/// × μ 0.1/0.3/0.5/0.7, 4 seeds, f64): the table of the graded rover cycle, whose ground is
/// [`GRADED_BED`] (hidden μ [`GRADED_MU`]).
pub static FULL_BED_TABLE: &[u8] = include_bytes!("../../../tables/paper_quick_4seeds/table.bin");

/// Cell capacity of the decoded tables.
pub const TABLE_CELLS: usize = 64;
/// A decoded table.
pub type OnboardTable = Table<TABLE_CELLS>;

/// Hidden sand friction of the patch bed.
pub const PATCH_TRUE_MU: f64 = 0.6;
/// Lattice seed of the hidden patch bed (the patch table's beds use seed 1).
pub const PATCH_TRUE_SEED: u64 = 2;
/// Rolling friction of every patch bed and table.
pub const PATCH_MU_R: f64 = 0.2;
/// ω axis of the patch table, rad/s.
pub const PATCH_TABLE_OMEGA: [f32; 4] = [500.0, 1000.0, 1500.0, 2000.0];
/// μ axis of the patch table.
pub const PATCH_TABLE_MU: [f32; 4] = [0.3, 0.45, 0.6, 0.75];
/// Scenario gravity, m/s².
pub const G: f32 = 1.0e-4;

/// The rigid-ground model of the planners (first-order value for the study's rover).
pub fn rigid() -> Option<RigidModel> {
    RigidModel::from_rover(1.0, 0.05, 5.0e-5, 0.5).ok()
}

/// Safety limits: |ω| ≤ 2000 rad/s, hop speed ≤ 0.9 × 0.6 m/s escape speed.
pub fn limits() -> Option<Limits> {
    Limits::new(2000.0, 0.6, 0.9).ok()
}

/// Forward queries on the host table: inside, between valid cells, at an invalid corner
/// and outside the ω axis.
pub const FORWARD_QUERIES: [ForwardQuery; 6] = {
    const fn q(omega_rad_s: f32, mu: f32) -> ForwardQuery {
        ForwardQuery {
            omega_rad_s,
            mu,
            mu_r: Some(0.2),
            g_m_s2: G,
        }
    }
    [
        q(750.0, 0.3),
        q(1500.0, 0.3),
        q(-1200.0, 0.3),
        q(500.0, 0.42),
        q(800.0, 0.6),
        q(2500.0, 0.3),
    ]
};

/// Inverse queries on the host table.
pub const PLAN_REQUESTS: [HopRequest; 4] = {
    const fn r(mu: f32, sigma: f32, distance_m: f32, direction: Direction) -> HopRequest {
        HopRequest {
            mu: MuEstimate { mu, sigma },
            mu_r: Some(0.2),
            g_m_s2: G,
            distance_m,
            direction,
        }
    }
    [
        r(0.3, 0.0, 120.0, Direction::Positive),
        r(0.3, 0.0, 200.0, Direction::Negative),
        r(0.3, 0.0, 5000.0, Direction::Positive),
        r(0.4, 0.05, 70.0, Direction::Positive),
    ]
};

/// The ground-learning observation on the host table (at ω = 500 rad/s, where every μ
/// cell holds a hop).
pub const OBSERVATION: HopObservation = HopObservation {
    omega_rad_s: 500.0,
    theta_deg: 35.5,
    speed_m_s: 0.0845,
    theta_sigma_deg: 1.0,
    speed_sigma_m_s: 0.005,
    mu_r: Some(0.2),
    g_m_s2: G,
};

/// Prior of the ground estimator in the learning step and the rover cycle.
pub const PRIOR: MuEstimate = MuEstimate {
    mu: 0.3,
    sigma: 0.2,
};

/// ω of the single reduced-patch hop prediction, rad/s.
pub const PREDICT_OMEGA: f64 = 1000.0;

/// Settings of the rover cycle.
pub const CYCLE: CycleConfig = CycleConfig {
    mu_r: Some(0.2),
    g_m_s2: G,
    theta_sigma_deg: 2.0,
    speed_sigma_m_s: 0.02,
};
/// Observations the cycle's estimator keeps.
pub const CYCLE_HISTORY: usize = 8;
/// Requested hop distances of the cycle, m (all toward +x).
pub const CYCLE_DISTANCES: [f32; 4] = [400.0, 600.0, 700.0, 500.0];

/// Where a record goes: the firmware logs it with defmt, the host collects it.
pub type Emit<'a> = dyn FnMut(&str, &[u32]) + 'a;

fn f64_words(x: f64) -> [u32; 2] {
    let b = x.to_bits();
    [(b >> 32) as u32, b as u32]
}

/// A code for a planner error (0 = no error).
pub fn plan_error_code(e: &PlanError) -> u32 {
    match e {
        PlanError::InvalidInput(_) => 1,
        PlanError::MissingInput(_) => 2,
        PlanError::OutOfRange { .. } => 3,
        PlanError::InvalidCell { .. } => 4,
        PlanError::TooShort { .. } => 5,
        PlanError::Limit(_) => 6,
        PlanError::Unreachable => 7,
        PlanError::Uninformative => 8,
        _ => 99,
    }
}

fn limit_code(l: Option<Limit>) -> u32 {
    match l {
        None => 0,
        Some(Limit::TorquerOmega) => 1,
        Some(Limit::EscapeSpeed) => 2,
        Some(Limit::TableCoverage) => 3,
    }
}

/// Emits a forward result: `[1, θ, v, v_x, v_y]` bits, or `[0, error code]`.
pub fn emit_prediction(emit: &mut Emit<'_>, r: &Result<Prediction, PlanError>) {
    match r {
        Ok(p) => emit(
            "fwd",
            &[
                1,
                p.theta_deg.to_bits(),
                p.speed_m_s.to_bits(),
                p.vx_m_s.to_bits(),
                p.vy_m_s.to_bits(),
            ],
        ),
        Err(e) => emit("fwd", &[0, plan_error_code(e)]),
    }
}

/// The words of a plan: ω, θ, v, v_x, v_y, range, flight time, spread low/high (or 0),
/// limit code, monotone.
pub fn plan_words(p: &HopPlan) -> [u32; 12] {
    let (lo, hi) = p
        .range_spread
        .map_or((0, 0), |s| (s.low_m.to_bits(), s.high_m.to_bits()));
    [
        1,
        p.omega_rad_s.to_bits(),
        p.theta_deg.to_bits(),
        p.speed_m_s.to_bits(),
        p.vx_m_s.to_bits(),
        p.vy_m_s.to_bits(),
        p.range_m.to_bits(),
        p.flight_time_s.to_bits(),
        lo,
        hi,
        limit_code(p.limited_by),
        u32::from(p.monotone),
    ]
}

/// Emits an inverse result.
pub fn emit_plan(emit: &mut Emit<'_>, r: &Result<HopPlan, PlanError>) {
    match r {
        Ok(p) => emit("plan", &plan_words(p)),
        Err(e) => emit("plan", &[0, plan_error_code(e)]),
    }
}

/// The words of a μ observation: μ, σ, χ², at bound.
pub fn mu_words(o: &MuObservation) -> [u32; 5] {
    [
        1,
        o.mu.to_bits(),
        o.sigma.to_bits(),
        o.chi2.to_bits(),
        u32::from(o.at_bound),
    ]
}

/// The words of an estimate: μ, σ.
pub fn estimate_words(e: &MuEstimate) -> [u32; 2] {
    [e.mu.to_bits(), e.sigma.to_bits()]
}

/// The words of a patch hop: outcome (1 hop, 0 none), steps (2 words), then θ, v, v_x,
/// v_y, sinkage, release time as f64 (2 words each; zeros without a hop).
pub fn hop_words(r: &HopReport) -> [u32; 15] {
    let mut w = [0u32; 15];
    let steps = r.steps;
    w[1] = (steps >> 32) as u32;
    w[2] = steps as u32;
    if let HopOutcome::Hop(h) = r.outcome {
        w[0] = 1;
        let vals = [h.theta_deg, h.speed, h.vx, h.vy, h.sinkage, h.release_time];
        for (k, v) in vals.iter().enumerate() {
            let [a, b] = f64_words(*v);
            w[3 + 2 * k] = a;
            w[4 + 2 * k] = b;
        }
    }
    w
}

/// The words of one cycle hop: estimate before (2), plan (12), observed θ and v (2),
/// learned (5), estimate after (2).
pub fn cycle_words(r: &CycleReport) -> [u32; 23] {
    let mut w = [0u32; 23];
    let parts: [&[u32]; 5] = [
        &estimate_words(&r.estimate_before),
        &plan_words(&r.plan),
        &[
            r.observed.theta_deg.to_bits(),
            r.observed.speed_m_s.to_bits(),
        ],
        &mu_words(&r.learned),
        &estimate_words(&r.estimate),
    ];
    let mut k = 0;
    for p in parts {
        for x in p {
            w[k] = *x;
            k += 1;
        }
    }
    w
}
