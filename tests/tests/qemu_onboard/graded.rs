//! The graded patch on target (issue 5, item 2), a module of the `qemu_onboard` test
//! binary (one binary, so that its long fixture rebuild runs beside the long rover cycle
//! instead of after it): builds the `graded` and `graded_cycle` firmware
//! (tests/firmware), boots `graded` under `qemu-system-arm -machine mps2-an386 -cpu cortex-m4
//! -icount shift=0`, and compares its records with the same f32 computation on x86-64
//! (`scenario::graded_segment`, one file compiled into both): the graded engine path
//! (two species, per-species laws, a 3 × substrate under fine sand) gives the same bits on
//! the Cortex-M4F. Also checks that the bed fixture is what the preset gives, and that both
//! firmware binaries with their static `GradedPatchWorld` fit the memory map (size goldens).
//!
//! A whole graded hop is ≈ 10¹¹ instructions (minutes of QEMU), so the test runs a bounded
//! segment (5 ms rest + 2 ms of spin-up) and reports its instructions per particle-step; the
//! whole hop and the four-hop rover cycle are the ignored benchmarks
//! `qemu_graded_whole_hop_matches_host` and `qemu_graded_cycle_matches_host`
//! (`cargo test -p hop-tests --test qemu_onboard graded -- --ignored --nocapture`).
//!
//! Regenerate the fixture: `HOP_BLESS=1 cargo test -p hop-tests --test qemu_onboard graded_fixture`.

use super::scenario;
use hop_core::bed::{self, build_bed};
use hop_core::onboard::{self, GradedPatchWorld};
use hop_tests::on_target::{
    Firmware, Rec, assert_same_records, build_firmware, check_memory_budget, counts, field,
    firmware_dir, have_qemu, run_qemu, show, target_records,
};
use std::sync::OnceLock;
use std::time::Instant;

fn graded_firmware() -> &'static Firmware {
    static FW: OnceLock<Firmware> = OnceLock::new();
    FW.get_or_init(|| build_firmware(&["--bin", "graded", "--bin", "graded_cycle"]))
}

/// The graded bed as the preset makes it: settled in f64 (as the host's study beds: the
/// same bed bit for bit), then rounded into the firmware's f32 `GradedPatchWorld` and saved.
/// Settled in f32 it would not reach the settle threshold: its kinetic energy floors at
/// 2.7·10⁻¹² J per sphere (seed 1), above the fine sand's 1.7·10⁻¹² J, where f64 gets to
/// 1.2·10⁻¹².
fn make_bed() -> Vec<u8> {
    type Ground =
        hop_core::World<f64, { onboard::GRADED_SPHERES as usize }, 8, { onboard::GRADED_CELLS }>;
    let mut settled: Box<Ground> = bytemuck::zeroed_box();
    *settled = Ground::new();
    let p = onboard::graded_patch_bed(
        scenario::GRADED_MU,
        scenario::PATCH_MU_R,
        scenario::GRADED_SEED,
    );
    let rep = build_bed(&mut *settled, &p).expect("graded bed settles");
    let cfg = p.world_config().unwrap();
    let mut buf = vec![0u8; 1 << 20];
    let n = bed::save(&*settled, &cfg, &mut buf).expect("save f64 bed");
    let mut world: Box<GradedPatchWorld> = bytemuck::zeroed_box();
    *world = GradedPatchWorld::new();
    bed::load_converted::<
        f64,
        _,
        { onboard::GRADED_SPHERES as usize },
        { onboard::GRADED_POOL_PER_SPHERE },
        { onboard::GRADED_CELLS },
        0,
    >(&mut *world, buf.get(..n).unwrap())
    .expect("the f64 bed fits the f32 world");
    eprintln!(
        "graded bed: {} spheres, surface {:.4} m, {} + {} steps (energy {:.2e} < {:.2e} J), \
         {} contacts in the pool of {} (at most {} on one sphere)",
        rep.stats.spheres,
        rep.stats.surface,
        rep.settle_steps,
        rep.relax_steps,
        rep.settle_energy,
        rep.energy_threshold,
        world.contact_pool_peak(),
        onboard::GRADED_POOL_PER_SPHERE * onboard::GRADED_SPHERES as usize,
        world.one_sphere_contact_peak(),
    );
    let n = bed::save(&*world, &cfg, &mut buf).expect("save bed");
    buf.truncate(n);
    buf
}

/// The hop (its first `within_s` seconds, or all of it) on the host: records as the
/// firmware emits them.
fn host_hop(within_s: Option<f64>) -> Vec<Rec> {
    let mut world: Box<GradedPatchWorld> = bytemuck::zeroed_box();
    *world = GradedPatchWorld::new();
    let report = scenario::graded_hop(&mut world, within_s).expect("host graded hop");
    eprintln!("host graded hop: {report:?}");
    let d = world.digest();
    vec![
        ("hop".to_string(), scenario::hop_words(&report).to_vec()),
        (
            "world".to_string(),
            vec![(d >> 32) as u32, d as u32, world.grains().len() as u32],
        ),
    ]
}

#[test]
fn qemu_graded_fixture_is_reproducible() {
    let t0 = Instant::now();
    let bytes = make_bed();
    if std::env::var_os("HOP_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(firmware_dir().join("fixtures/graded_bed.bin"), &bytes).unwrap();
        eprintln!("blessed fixtures/graded_bed.bin ({} B)", bytes.len());
        return;
    }
    eprintln!(
        "graded bed regenerated in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    assert!(
        bytes == scenario::GRADED_BED,
        "tests/firmware/fixtures/graded_bed.bin differs from what the preset gives now: \
         HOP_BLESS=1 cargo test -p hop-tests --test qemu_onboard graded_fixture"
    );
}

/// Runs the graded firmware (`whole`: the whole hop) beside the host's f32 run of the same
/// hop, checks them bit for bit and prints the instruction counts.
fn graded_matches_host(whole: bool, insns_max: u64) {
    let elf = graded_firmware().elf("graded");
    let (args, within): (&[&str], _) = if whole {
        (&["whole"], None)
    } else {
        (&[], Some(scenario::GRADED_SEGMENT_S))
    };
    let (run, host) = std::thread::scope(|s| {
        let h = s.spawn(move || host_hop(within));
        (
            run_qemu(elf, args, insns_max),
            h.join().expect("host thread"),
        )
    });
    show("graded", &run);
    assert_eq!(run.code, 0, "graded firmware exit code (2 = engine error)");
    assert_same_records("graded", &target_records(&run), &host);
    let f = run.result();
    assert_eq!(f["mode"], if whole { "whole" } else { "segment" });
    let insns: u64 = field(&f, "insns");
    let steps: u64 = field(&f, "steps");
    let spheres: u64 = field(&f, "spheres");
    assert!(insns > 0, "instruction counter did not run");
    assert_eq!(counts(&run).len(), 1);
    eprintln!(
        "graded {}: {insns} instructions (QEMU -icount), {steps} steps × {spheres} spheres \
         = {:.0} per particle-step (bed load included); outcome {}; stack peak {} B; QEMU {:.1} s wall",
        f["mode"],
        insns as f64 / (steps * spheres) as f64,
        f["outcome"],
        f["stack"],
        run.wall.as_secs_f64()
    );
}

#[test]
fn qemu_graded_segment_matches_host() {
    if !have_qemu() {
        return;
    }
    // Measured: 5.1·10⁹ instructions (BENCHMARKS.md "Host engine"); seven times that.
    graded_matches_host(false, 36_000_000_000);
}

/// The whole hop on target: a benchmark (BENCHMARKS.md), not part of the test suite.
#[test]
#[ignore = "benchmark: a whole graded hop, minutes of QEMU; run with --ignored"]
fn qemu_graded_whole_hop_matches_host() {
    if !have_qemu() {
        return;
    }
    // Measured: 8.7·10¹⁰ instructions (BENCHMARKS.md); about 4.6 times that.
    graded_matches_host(true, 400_000_000_000);
}

#[test]
fn qemu_graded_firmware_fits_the_memory_budget() {
    if !have_qemu() {
        return;
    }
    check_memory_budget(
        graded_firmware(),
        &["graded", "graded_cycle"],
        "qemu_onboard",
    );
}

/// The rover cycle (`hop_firmware::cycle`) on the graded patch (hidden μ
/// [`scenario::GRADED_MU`]) against the full bed's table: the `graded_cycle` firmware beside
/// the host's f32 run, bit for bit, with each hop's plan, observation and estimate printed
/// for docs/NOTES.md ("The onboard learner") and the instruction counts for BENCHMARKS.md.
/// A benchmark: four graded hops, 2.5·10¹¹ instructions (ten minutes of QEMU).
/// `cargo test -p hop-tests --test qemu_onboard graded_cycle -- --ignored --nocapture`
#[test]
#[ignore = "benchmark: four whole graded hops on target, ≈ 10 min of QEMU; run with --ignored"]
fn qemu_graded_cycle_matches_host() {
    if !have_qemu() {
        return;
    }
    let elf = graded_firmware().elf("graded_cycle");
    eprintln!("hidden μ {}", scenario::GRADED_MU);
    let (run, (host, mus)) = std::thread::scope(|s| {
        let h = s.spawn(|| {
            let mut world: Box<GradedPatchWorld> = bytemuck::zeroed_box();
            *world = GradedPatchWorld::new();
            super::host_cycle_on(scenario::FULL_BED_TABLE, &mut *world, scenario::GRADED_BED)
        });
        // Measured: 2.5·10¹¹ instructions (BENCHMARKS.md); three times that.
        (
            run_qemu(elf, &[], 750_000_000_000),
            h.join().expect("host thread"),
        )
    });
    show("graded_cycle", &run);
    assert_eq!(run.code, 0, "graded_cycle exit code (2 = engine error)");
    assert_same_records("graded_cycle", &target_records(&run), &host);
    eprintln!(
        "graded cycle: μ estimates {mus:?}; instructions per hop {:?}",
        counts(&run)
    );
}
