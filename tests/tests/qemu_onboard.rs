//! Host side of the onboard planner and reduced patch on target (issue 5, items 3 and 4).
//!
//! Builds the firmware binaries `onboard` and `rover_cycle` (tests/firmware) with a nested
//! cargo, boots them under `qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -icount
//! shift=0`, decodes their defmt stream in-process, and compares every result record with
//! the same f32 computation run here on x86-64 (`scenario.rs`, one file compiled into both,
//! with the same fixtures from `tests/firmware/fixtures/`). Also checks that the fixtures
//! are what the presets produce, that the rover cycle's μ estimate approaches the hidden
//! μ, and reports RAM, flash and instruction counts.
//!
//! The graded patch's tests (the `graded` firmware) are the module `graded`
//! (`qemu_onboard/graded.rs`) of this binary. The QEMU helpers are shared with `qemu.rs`
//! (`hop_tests::on_target`); each test binary builds only the firmware it boots.
//!
//! Regenerate the patch fixtures (after an engine change that moves the f32 bits):
//! `HOP_BLESS=1 cargo test -p hop-tests --test qemu_onboard fixtures`. The host table
//! `fixtures/table.bin` comes from `host-tools build-table` (see tests/firmware/README.md).

#[allow(dead_code)]
#[path = "../firmware/src/scenario.rs"]
mod scenario;

/// The graded patch's segment on target (`qemu_onboard/graded.rs`).
#[path = "qemu_onboard/graded.rs"]
mod graded;

use hop_core::bed::{self, build_bed};
use hop_core::hop::HopOutcome;
use hop_core::onboard::{self, HopCycle, PatchRover, PatchWorld};
use hop_core::planner::{Direction, GroundEstimator, MuEstimate, Planner};
use hop_core::table::{Axes, Cell, HopValues, Provenance, Validity};
use hop_tests::on_target::{
    Firmware, Rec, assert_same_records, build_firmware, check_memory_budget, counts, field,
    firmware_dir, have_qemu, run_qemu, show, target_records,
};
use std::sync::OnceLock;

// Instruction budgets (the firmware stops a run beyond its budget under `-icount`, so a
// busy machine gives the same pass or fail): about three times what each takes
// (BENCHMARKS.md).
/// Table, planner and one reduced-patch hop (≈ 7·10⁹).
const ONBOARD_INSNS: u64 = 30_000_000_000;
/// Four hops of the rover cycle on the reduced patch (≈ 8·10¹⁰).
const CYCLE_INSNS: u64 = 250_000_000_000;
use std::time::Instant;

/// Builds the `onboard` and `rover_cycle` firmware once per test process (the other tests
/// wait on the `OnceLock`).
fn firmware() -> &'static Firmware {
    static FW: OnceLock<Firmware> = OnceLock::new();
    FW.get_or_init(|| build_firmware(&["--bin", "onboard", "--bin", "rover_cycle"]))
}

/// The `onboard` computation on the host: the same calls in the same order.
fn host_onboard() -> Vec<Rec> {
    let mut out: Vec<Rec> = Vec::new();
    let mut emit = |tag: &str, w: &[u32]| out.push((tag.to_string(), w.to_vec()));
    let table = scenario::OnboardTable::decode(scenario::HOST_TABLE).expect("host table decodes");
    let planner = Planner::from_table(
        &table,
        scenario::rigid().unwrap(),
        scenario::limits().unwrap(),
    );
    emit("source", &[u32::from(planner.table().is_some())]);
    for q in &scenario::FORWARD_QUERIES {
        scenario::emit_prediction(&mut emit, &planner.forward(q));
    }
    for q in &scenario::PLAN_REQUESTS {
        scenario::emit_plan(&mut emit, &planner.plan(q));
    }
    let learned = planner.observe(&scenario::OBSERVATION);
    let mut ground = GroundEstimator::<{ scenario::CYCLE_HISTORY }>::new(scenario::PRIOR);
    let fused = match (&learned, ground.as_mut()) {
        (Ok(o), Ok(g)) => g.update(o).ok(),
        _ => None,
    };
    match learned {
        Ok(o) => emit("learn", &scenario::mu_words(&o)),
        Err(e) => emit("learn", &[0, scenario::plan_error_code(&e)]),
    }
    if let Some(e) = fused {
        emit("fused", &scenario::estimate_words(&e));
    }
    let mut world: Box<PatchWorld> = bytemuck::zeroed_box();
    *world = PatchWorld::new();
    let report = onboard::predict_hop(
        &mut *world,
        scenario::PATCH_BED,
        scenario::PREDICT_OMEGA,
        f64::from(scenario::G),
    )
    .expect("host patch hop");
    eprintln!("host patch hop: {report:?}");
    emit("hop", &scenario::hop_words(&report));
    let d = world.digest();
    emit(
        "world",
        &[(d >> 32) as u32, d as u32, world.grains().len() as u32],
    );
    out
}

/// The `rover_cycle` computation on the host; also returns the estimates (prior first).
fn host_cycle() -> (Vec<Rec>, Vec<MuEstimate>) {
    let mut world: Box<PatchWorld> = bytemuck::zeroed_box();
    *world = PatchWorld::new();
    host_cycle_on(scenario::PATCH_TABLE, &mut *world, scenario::PATCH_BED)
}

/// The computation of `hop_firmware::cycle::run` on the host: the cycle of hops planned
/// from the table `table_bytes`, each hop simulated in `world` on the saved bed `bed`.
/// Returns the `REC cycle` records and the estimates (prior first).
fn host_cycle_on<const N: usize, const K: usize, const C: usize, const M: usize>(
    table_bytes: &[u8],
    world: &mut hop_core::World<f32, N, K, C, M>,
    bed: &[u8],
) -> (Vec<Rec>, Vec<MuEstimate>) {
    let table = scenario::OnboardTable::decode(table_bytes).expect("cycle table decodes");
    let planner = Planner::from_table(
        &table,
        scenario::rigid().unwrap(),
        scenario::limits().unwrap(),
    );
    let mut cycle =
        HopCycle::<{ scenario::CYCLE_HISTORY }>::new(planner, scenario::PRIOR, scenario::CYCLE)
            .unwrap();
    let mut rover = PatchRover::new(world, bed, f64::from(scenario::G));
    let mut recs = Vec::new();
    let mut mus = vec![cycle.estimate()];
    for &d in &scenario::CYCLE_DISTANCES {
        let r = cycle
            .hop(d, Direction::Positive, &mut rover)
            .unwrap_or_else(|e| panic!("host cycle hop failed: {e:?}"));
        eprintln!("host hop {}", cycle_row(d, &r));
        recs.push(("cycle".to_string(), scenario::cycle_words(&r).to_vec()));
        mus.push(r.estimate);
    }
    (recs, mus)
}

/// One hop of a cycle as a table row: distance, ω, predicted and observed θ and v, the
/// hop's learned μ (with its χ²) and the estimate before → after.
fn cycle_row(distance_m: f32, r: &onboard::CycleReport) -> String {
    format!(
        "| {distance_m} | {:.1} | {:.2}°, {:.4} m/s | {:.2}°, {:.4} m/s | {:.3} ± {:.3} (χ² {:.2}) | {:.3} ± {:.3} → {:.3} ± {:.3} |",
        r.plan.omega_rad_s,
        r.plan.theta_deg,
        r.plan.speed_m_s,
        r.observed.theta_deg,
        r.observed.speed_m_s,
        r.learned.mu,
        r.learned.sigma,
        r.learned.chi2,
        r.estimate_before.mu,
        r.estimate_before.sigma,
        r.estimate.mu,
        r.estimate.sigma
    )
}

/// The patch fixtures as the presets make them: (hidden bed, patch table) bytes.
fn make_fixtures() -> (Vec<u8>, Vec<u8>) {
    let mut world: Box<PatchWorld> = bytemuck::zeroed_box();
    *world = PatchWorld::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut settle = |world: &mut PatchWorld, mu: f64, seed: u64| -> Vec<u8> {
        let p = onboard::patch_bed(mu, scenario::PATCH_MU_R, seed);
        let rep = build_bed(world, &p).expect("patch bed settles");
        eprintln!(
            "patch bed μ = {mu}, seed {seed}: {} spheres, surface {:.4} m, {} + {} steps",
            rep.stats.spheres, rep.stats.surface, rep.settle_steps, rep.relax_steps
        );
        let n = bed::save(world, &p.world_config().unwrap(), &mut buf).expect("save bed");
        buf[..n].to_vec()
    };
    let hidden = settle(
        &mut world,
        scenario::PATCH_TRUE_MU,
        scenario::PATCH_TRUE_SEED,
    );
    let (nw, nm) = (
        scenario::PATCH_TABLE_OMEGA.len(),
        scenario::PATCH_TABLE_MU.len(),
    );
    let mut cells = vec![Cell::no_hop(Validity::NotComputed, 0); nw * nm];
    for (j, &mu) in scenario::PATCH_TABLE_MU.iter().enumerate() {
        let bed_bytes = settle(&mut world, f64::from(mu), 1);
        for (i, &w) in scenario::PATCH_TABLE_OMEGA.iter().enumerate() {
            let r = onboard::predict_hop(
                &mut *world,
                &bed_bytes,
                f64::from(w),
                f64::from(scenario::G),
            )
            .expect("patch hop");
            cells[i + nw * j] = match r.outcome {
                HopOutcome::Hop(h) => Cell::hop(
                    HopValues {
                        theta_deg: h.theta_deg as f32,
                        speed_m_s: h.speed as f32,
                        vx_m_s: h.vx as f32,
                        vy_m_s: h.vy as f32,
                    },
                    0.0,
                    0.0,
                    1,
                ),
                HopOutcome::NoHop(n) => Cell::no_hop(Validity::of_no_hop(Some(n.reason())), 1),
            };
        }
    }
    let axes = Axes::new(
        &scenario::PATCH_TABLE_OMEGA,
        &scenario::PATCH_TABLE_MU,
        &[scenario::PATCH_MU_R as f32],
        &[scenario::G],
    )
    .unwrap();
    let p = onboard::patch_bed(0.0, scenario::PATCH_MU_R, 1);
    let mut prov = Provenance::design_defaults();
    prov.mean_radius_m = p.mean_radius as f32;
    prov.bed_spheres = p.count;
    prov.bed_width_m = p.width as f32;
    prov.slab_factor = (2.0 * p.mean_radius / 0.05) as f32;
    prov.engine_version.clear();
    prov.engine_version
        .push_str("hop-core (f32, onboard patch)")
        .unwrap();
    let table = scenario::OnboardTable::new(axes, prov, &cells).expect("patch table");
    let mut tbuf = vec![0u8; 4096];
    let n = table.encode(&mut tbuf).expect("encode table");
    (hidden, tbuf[..n].to_vec())
}

#[test]
fn qemu_fixtures_are_reproducible() {
    let t0 = Instant::now();
    let (bed_bytes, table_bytes) = make_fixtures();
    let dir = firmware_dir().join("fixtures");
    let bless = std::env::var_os("HOP_BLESS").is_some_and(|v| v == "1");
    if bless {
        std::fs::write(dir.join("patch_bed.bin"), &bed_bytes).unwrap();
        std::fs::write(dir.join("patch_table.bin"), &table_bytes).unwrap();
        eprintln!(
            "blessed fixtures/patch_bed.bin ({} B) and fixtures/patch_table.bin ({} B)",
            bed_bytes.len(),
            table_bytes.len()
        );
        return;
    }
    eprintln!(
        "fixtures regenerated in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    assert!(
        bed_bytes == scenario::PATCH_BED && table_bytes == scenario::PATCH_TABLE,
        "tests/firmware/fixtures/patch_*.bin differ from what the presets give now: \
         HOP_BLESS=1 cargo test -p hop-tests --test qemu_onboard fixtures"
    );
    // The host table decodes and is the one its CSV describes.
    let t = scenario::OnboardTable::decode(scenario::HOST_TABLE).expect("host table");
    assert_eq!(t.axes().omega(), &[500.0, 1000.0, 2000.0]);
    assert_eq!(t.axes().mu(), &[0.1, 0.3, 0.5, 0.7]);
    assert_eq!(t.provenance().bed_spheres, onboard::PATCH_SPHERES);
}

#[test]
fn qemu_onboard_planner_and_patch_hop_match_host() {
    if !have_qemu() {
        return;
    }
    let elf = firmware().elf("onboard");
    let (run, (host, host_time)) = std::thread::scope(|s| {
        let h = s.spawn(|| {
            let t0 = Instant::now();
            let r = host_onboard();
            (r, t0.elapsed())
        });
        (
            run_qemu(elf, &[], ONBOARD_INSNS),
            h.join().expect("host thread"),
        )
    });
    show("onboard", &run);
    assert_eq!(run.code, 0, "onboard firmware exit code (2 = engine error)");
    assert_same_records("onboard", &target_records(&run), &host);
    let c = counts(&run);
    let get = |k: &str| -> Vec<u64> { c.iter().filter(|(n, _)| n == k).map(|(_, v)| *v).collect() };
    let f = run.result();
    let steps: u64 = field(&f, "hop_steps");
    let spheres: u64 = field(&f, "spheres");
    let hop_insns: u64 = field(&f, "patch_hop_insns");
    assert!(hop_insns > 0, "instruction counter did not run");
    eprintln!(
        "instructions (QEMU -icount): table decode {:?}, forward {:?}, inverse {:?}, learn {:?}, \
         patch hop {hop_insns} ({steps} steps × {spheres} spheres = {:.0} per particle-step); \
         stack peak {} B; QEMU {:.1} s wall, host {:.2} s",
        get("decode"),
        get("forward"),
        get("plan"),
        get("learn"),
        hop_insns as f64 / (steps * spheres) as f64,
        f["stack"],
        run.wall.as_secs_f64(),
        host_time.as_secs_f64()
    );
}

#[test]
fn qemu_cycle_of_hops_learns_the_hidden_mu() {
    if !have_qemu() {
        return;
    }
    let elf = firmware().elf("rover_cycle");
    let (run, (host, mus)) = std::thread::scope(|s| {
        let h = s.spawn(host_cycle);
        (
            run_qemu(elf, &[], CYCLE_INSNS),
            h.join().expect("host thread"),
        )
    });
    show("rover_cycle", &run);
    assert_eq!(run.code, 0, "rover_cycle exit code (2 = engine error)");
    assert_same_records("rover_cycle", &target_records(&run), &host);
    let truth = scenario::PATCH_TRUE_MU as f32;
    let errs: Vec<f32> = mus.iter().map(|m| (m.mu - truth).abs()).collect();
    eprintln!("μ estimates {mus:?} (hidden μ {truth}); errors {errs:?}");
    // One hop's learned μ scatters with the bed under the rover (the coarse patch differs
    // from bed to bed, docs/PATCH_STUDY.md), so a fused estimate may step away from the
    // truth, but by no more than the uncertainty it had; over the cycle it must close at
    // least half of the gap.
    for (w, before) in errs.windows(2).zip(&mus) {
        assert!(
            w[1] <= w[0] + before.sigma,
            "the μ estimate moved away from the hidden μ by more than its σ: {mus:?}"
        );
    }
    let last = *errs.last().unwrap();
    assert!(
        last < 0.5 * errs[0],
        "the μ estimate did not close half the gap to the hidden μ: {mus:?}"
    );
    let f = run.result();
    let target_mu: f32 = field(&f, "mu");
    assert_eq!(target_mu.to_bits(), mus.last().unwrap().mu.to_bits());
    let per_hop: Vec<u64> = counts(&run).into_iter().map(|(_, v)| v).collect();
    eprintln!(
        "rover cycle: {} hops, instructions per hop {per_hop:?}, total {}; stack peak {} B; QEMU {:.1} s wall",
        per_hop.len(),
        f["insns"],
        f["stack"],
        run.wall.as_secs_f64()
    );
}

#[test]
fn qemu_onboard_firmware_fits_the_memory_budget() {
    if !have_qemu() {
        return;
    }
    check_memory_budget(firmware(), &["onboard", "rover_cycle"], "qemu_onboard");
}
