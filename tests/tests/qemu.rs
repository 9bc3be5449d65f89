//! Host side of the on-target loop (issue 2, item 8; STYLE 4.11 item 8).
//!
//! Builds the firmware workspace `tests/firmware` for `thumbv7em-none-eabihf` with a nested
//! cargo, boots each ELF under `qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -icount
//! shift=0` with semihosting, decodes its defmt stream in-process (`defmt-decoder`, so no
//! `cargo install` is needed), and compares what the target computed with the same f32
//! computation run here on x86-64: `scenario.rs` is one source file compiled into both.
//!
//! Without `qemu-system-arm` the tests print a message and pass, unless `HOP_REQUIRE_QEMU=1`
//! (set by `scripts/test.sh`, so CI fails loudly instead).
//!
//! Benchmark line for BENCHMARKS.md:
//! `cargo test -p hop-tests --test qemu -- --ignored --nocapture bench`.

#[allow(dead_code)]
#[path = "../firmware/src/scenario.rs"]
mod scenario;

use hop_tests::on_target::{
    Firmware, Run, build_firmware, check_memory_budget, elf_sizes, field, have_qemu, run_qemu,
    show, ulps,
};
use std::sync::OnceLock;

// Instruction budgets of the runs (the firmware stops a run that exceeds its budget, under
// `-icount`, so a busy machine gives the same pass or fail): about three times what each
// run takes (BENCHMARKS.md).
/// The libm/arithmetic digest (well under 10⁸).
const MATHCHECK_INSNS: u64 = 1_000_000_000;
/// The on-target test harness (small beds and a few hundred steps per test).
const TARGET_TESTS_INSNS: u64 = 100_000_000_000;
/// The full 256-sphere patch settle (1.96·10¹⁰).
const SETTLE_INSNS: u64 = 60_000_000_000;
/// The 3 000-step settle prefix (1.3·10⁹).
const PREFIX_INSNS: u64 = 4_000_000_000;
use std::time::Instant;

/// Builds the firmware bins and harness=false tests once per test process (the other tests
/// wait on the `OnceLock`).
fn firmware() -> &'static Firmware {
    static FW: OnceLock<Firmware> = OnceLock::new();
    FW.get_or_init(|| build_firmware(&["--bins", "--tests"]))
}

#[test]
fn qemu_libm_and_arithmetic_bits_match_host() {
    if !have_qemu() {
        return;
    }
    let run = run_qemu(firmware().elf("mathcheck"), &[], MATHCHECK_INSNS);
    show("mathcheck", &run);
    assert_eq!(run.code, 0, "mathcheck exit code");
    let fields = run.result();
    let target: u64 = field(&fields, "digest");
    let host = scenario::math_digest();
    assert_eq!(
        target, host,
        "f32 libm/arithmetic digest differs: target {target:#018x}, host {host:#018x}"
    );
}

#[test]
fn qemu_on_target_tests_pass() {
    if !have_qemu() {
        return;
    }
    let run = run_qemu(firmware().elf("target"), &[], TARGET_TESTS_INSNS);
    show("on-target tests", &run);
    assert_eq!(run.code, 0, "on-target tests failed (101: a test failed)");
    // defmt-test announces each test as `(k/N) running `name`...` and closes with
    // `all tests passed!`.
    let started = run
        .lines
        .iter()
        .filter(|l| l.contains(") running `"))
        .count();
    assert!(started >= 10, "on-target tests started: {started}");
    let last = run.lines.last().map(String::as_str).unwrap_or("");
    assert_eq!(last, "all tests passed!", "closing line");
}

/// Steps of the short settle prefix booted twice by the determinism test.
const PREFIX_STEPS: u64 = 3000;

/// The full settle on target (one boot, shared by the tests).
fn settle_run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| run_qemu(firmware().elf("settle"), &[], SETTLE_INSNS))
}

/// The per-sphere `STATE` lines: sphere index → raw f32 bits.
fn state_lines(run: &Run) -> Vec<[u32; scenario::STATE_WORDS]> {
    let mut out = Vec::new();
    for l in run.lines.iter().filter(|l| l.starts_with("STATE ")) {
        let v: Vec<u32> = l
            .split_whitespace()
            .skip(1)
            .map(|w| w.parse().expect("STATE word"))
            .collect();
        assert_eq!(v.len(), 1 + scenario::STATE_WORDS, "STATE line {l:?}");
        assert_eq!(v[0] as usize, out.len(), "STATE lines out of order");
        out.push(std::array::from_fn(|k| v[k + 1]));
    }
    out
}

/// Asserts that a target run ended in exactly the host's state; on a mismatch, says which
/// spheres differ and by how many ULPs per state word.
fn assert_same_state(what: &str, run: &Run, world: &scenario::PatchWorld) {
    assert_eq!(
        run.code, 0,
        "{what}: firmware exit code (2 = engine error): {:#?}",
        run.lines
    );
    let fields = run.result();
    let steps: u64 = field(&fields, "steps");
    let particles: u64 = field(&fields, "particles");
    let target_digest: u64 = field(&fields, "digest");
    let host_digest = world.digest();
    eprintln!("{what}: digest target {target_digest:#018x}, host {host_digest:#018x}");
    let target_state = state_lines(run);
    let names = ["x", "y", "vx", "vy", "omega"];
    let (mut differing, mut worst) = (0usize, [0u64; scenario::STATE_WORDS]);
    for (i, t) in target_state.iter().enumerate() {
        let h = scenario::sphere_bits(world, i).expect("host sphere");
        if *t != h {
            differing += 1;
            for (w, (&tk, &hk)) in worst.iter_mut().zip(t.iter().zip(h.iter())) {
                *w = (*w).max(ulps(tk, hk));
            }
            if differing <= 5 {
                let f = |b: [u32; scenario::STATE_WORDS]| b.map(f32::from_bits);
                eprintln!(
                    "  sphere {i}: target {:?}\n              host {:?}",
                    f(*t),
                    f(h)
                );
            }
        }
    }
    let worst: Vec<String> = names
        .iter()
        .zip(worst)
        .map(|(n, u)| format!("{n} {u}"))
        .collect();
    assert_eq!(
        (steps, particles, target_state.len()),
        (
            world.steps(),
            world.grains().len() as u64,
            world.grains().len()
        ),
        "{what}: step or sphere counts differ between target and host"
    );
    assert!(
        differing == 0 && target_digest == host_digest,
        "{what}: f32 state differs between Cortex-M4F and x86-64: {differing} of {particles} spheres \
         differ; largest difference in ULPs: {}; digests target {target_digest:#018x} host {host_digest:#018x}",
        worst.join(", ")
    );
    eprintln!(
        "{what}: bit-identical ({particles} spheres × {} state words, and the digest)",
        scenario::STATE_WORDS
    );
}

#[test]
fn qemu_settle_digest_is_bit_identical_to_host_f32() {
    if !have_qemu() {
        return;
    }
    let run = settle_run();
    let t0 = Instant::now();
    let mut world = Box::new(scenario::PatchWorld::new());
    let report = scenario::settle(&mut world).expect("host f32 settle");
    let host_time = t0.elapsed();
    for l in run.lines.iter().filter(|l| !l.starts_with("STATE ")) {
        eprintln!("    {l}");
    }
    assert_same_state("full settle", run, &world);
    let fields = run.result();
    let (steps, particles, insns): (u64, u64, u64) = (
        field(&fields, "steps"),
        field(&fields, "particles"),
        field(&fields, "insns"),
    );
    assert_eq!(
        field::<u64>(&fields, "settle_steps"),
        report.settle_steps,
        "settle steps"
    );
    eprintln!(
        "full settle: {particles} spheres, {steps} steps (settle {} + relax {}), {insns} instructions \
         = {} per step = {:.1} per particle-step; QEMU {:.1} s wall, host {:.2} s",
        report.settle_steps,
        report.relax_steps,
        insns / steps,
        insns as f64 / (steps * particles) as f64,
        run.wall.as_secs_f64(),
        host_time.as_secs_f64()
    );
}

/// A run that needs more than its budget ends with exit 4 after the budget, not when a
/// clock runs out: the full settle (1.96·10¹⁰ instructions) under a budget of one SysTick
/// wrap (6.7·10⁸).
#[test]
fn qemu_instruction_budget_ends_a_longer_run() {
    if !have_qemu() {
        return;
    }
    let run = run_qemu(firmware().elf("settle"), &[], 1);
    assert_eq!(
        run.code,
        hop_tests::on_target::EXIT_BUDGET,
        "{:#?}",
        run.lines
    );
    assert!(
        run.lines
            .iter()
            .any(|l| l.contains("instruction budget used up: 671088640 instructions")),
        "{:#?}",
        run.lines
    );
}

#[test]
fn qemu_instruction_count_is_deterministic() {
    if !have_qemu() {
        return;
    }
    // Two boots of the settle prefix (lattice + PREFIX_STEPS steps), side by side.
    let elf = firmware().elf("settle");
    let arg = format!("steps={PREFIX_STEPS}");
    let (a, b) = std::thread::scope(|s| {
        let second = s.spawn(|| run_qemu(elf, &[&arg], PREFIX_INSNS));
        (
            run_qemu(elf, &[&arg], PREFIX_INSNS),
            second.join().expect("second boot"),
        )
    });
    assert_eq!(a.code, 0, "{:#?}", a.lines);
    let fa = a.result();
    assert_eq!(
        fa["mode"], "prefix",
        "steps= argument not seen by the firmware"
    );
    let (ia, ib): (u64, u64) = (field(&fa, "insns"), field(&b.result(), "insns"));
    assert!(ia > 0, "instruction counter did not run (is -icount on?)");
    assert_eq!(ia, ib, "instruction counts of two boots differ");
    assert_eq!(
        a.raw, b.raw,
        "two boots of the same ELF gave different output"
    );
    eprintln!(
        "settle prefix ({PREFIX_STEPS} steps): {ia} instructions in both boots ({} per step)",
        ia / PREFIX_STEPS
    );
    // The falling phase is bit-identical to the host too.
    let mut world = Box::new(scenario::PatchWorld::new());
    scenario::settle_prefix(&mut world, PREFIX_STEPS).expect("host f32 settle prefix");
    assert_same_state("settle prefix", &a, &world);
}

/// Prints the QEMU instruction counts of the patch settle, ready for BENCHMARKS.md.
#[test]
#[ignore = "benchmark recorder: cargo test -p hop-tests --test qemu -- --ignored --nocapture bench"]
fn qemu_bench_insns_per_particle_step() {
    assert!(have_qemu(), "qemu-system-arm is needed for the benchmark");
    let run = settle_run();
    assert_eq!(run.code, 0);
    let f = run.result();
    let (steps, particles, insns): (u64, u64, u64) = (
        field(&f, "steps"),
        field(&f, "particles"),
        field(&f, "insns"),
    );
    let (flash, ram, _) = elf_sizes(firmware().elf("settle"));
    println!(
        "| QEMU mps2-an386 (Cortex-M4F), f32, -icount shift=0 | {particles}-sphere patch settle, {steps} steps | {} instructions/step | {:.1} instructions/particle-step | flash {flash} B, static RAM {ram} B, stack peak {} B | QEMU {:.1} s wall |",
        insns / steps,
        insns as f64 / (steps * particles) as f64,
        f["stack"],
        run.wall.as_secs_f64()
    );
}

#[test]
fn qemu_firmware_fits_the_memory_budget() {
    if !have_qemu() {
        return;
    }
    // Goldens (RTIC's `.size` files): static RAM may not grow at all, flash by 10 %.
    // Re-bless after an intended change: HOP_BLESS=1 cargo test -p hop-tests --test qemu
    check_memory_budget(firmware(), &["settle", "mathcheck", "target"], "qemu");
}

/// The flight firmware cannot panic (issue 20): `tests/firmware-flight` links each flight
/// binary's hop-core path with a panic handler that calls an undefined symbol, so the
/// build links only if no panic path survives. The same crate with the `planted-panic`
/// feature (one indexing of an unknown slice) must fail to link with that symbol: the
/// proof can fail. Needs the thumb target only, not QEMU.
#[test]
fn qemu_flight_firmware_links_without_a_panic_path() {
    let dir = hop_tests::on_target::flight_firmware_dir();
    let out = hop_tests::on_target::nested_thumb_build(&dir, &["--bins"]);
    assert!(
        out.status.success(),
        "a flight binary kept a panic path (undefined symbol hop_core_has_a_panic_path above); \
         tests/firmware-flight/scripts/panic-sites.sh lists the call sites"
    );
    let planted = std::process::Command::new(env!("CARGO"))
        .current_dir(&dir)
        .args(["build", "--release", "--bin", "flight_settle"])
        .args(["--features", "planted-panic"])
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET")
        .output()
        .expect("run nested cargo build");
    let stderr = String::from_utf8_lossy(&planted.stderr);
    assert!(
        !planted.status.success() && stderr.contains("hop_core_has_a_panic_path"),
        "a planted panic linked: the proof does not hold ({})",
        planted.status
    );
}
