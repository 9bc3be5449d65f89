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
//! The QEMU helpers are copied from `qemu.rs` (kept separate so that the two test binaries
//! build only the firmware they boot).
//!
//! Regenerate the patch fixtures (after an engine change that moves the f32 bits):
//! `HOP_BLESS=1 cargo test -p hop-tests --test qemu_onboard fixtures`. The host table
//! `fixtures/table.bin` comes from `host-tools build-table` (see tests/firmware/README.md).

#[allow(dead_code)]
#[path = "../firmware/src/scenario.rs"]
mod scenario;

use hop_core::bed::{self, build_bed};
use hop_core::hop::HopOutcome;
use hop_core::onboard::{self, HopCycle, PatchRover, PatchWorld};
use hop_core::planner::{Direction, GroundEstimator, Planner};
use hop_core::table::{Axes, Cell, HopValues, Provenance, Validity};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// Wall-clock limit of one QEMU run (the full settle takes ~31 s on an idle core, up to ~2 min
/// on a loaded 2-core machine).
const QEMU_TIMEOUT: Duration = Duration::from_secs(300);
/// The linker's RAM region (tests/firmware/memory.x).
const RAM_BYTES: u64 = 256 * 1024;
/// The linker's FLASH region.
const FLASH_BYTES: u64 = 1024 * 1024;

fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("firmware")
}

/// True if QEMU can run; false (after saying so) if the tests should be skipped.
fn qemu_or_skip() -> bool {
    static HAVE: OnceLock<bool> = OnceLock::new();
    let have = *HAVE.get_or_init(|| {
        Command::new("qemu-system-arm")
            .arg("--version")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    });
    if !have {
        assert!(
            std::env::var_os("HOP_REQUIRE_QEMU").is_none_or(|v| v != "1"),
            "qemu-system-arm not found and HOP_REQUIRE_QEMU=1: run scripts/setup.sh"
        );
        eprintln!("SKIPPED: qemu-system-arm not found (set HOP_REQUIRE_QEMU=1 to fail instead)");
    }
    have
}

/// The firmware ELFs by target name (bins and the harness=false tests).
struct Firmware {
    elves: BTreeMap<String, PathBuf>,
}

impl Firmware {
    fn elf(&self, name: &str) -> &Path {
        self.elves.get(name).unwrap_or_else(|| {
            panic!(
                "firmware target {name} not built; have {:?}",
                self.elves.keys()
            )
        })
    }
}

/// Builds the firmware once per test process (the other tests wait on the `OnceLock`).
fn firmware() -> &'static Firmware {
    static FW: OnceLock<Firmware> = OnceLock::new();
    FW.get_or_init(|| {
        let t0 = Instant::now();
        // Nested cargo: run *in* tests/firmware so its .cargo/config.toml (target, DEFMT_LOG)
        // applies, and strip what the outer cargo or the caller may have set that would
        // change or break the thumb build (EMBEDDED.md §7, pitfalls 1 and 2).
        let out = Command::new(env!("CARGO"))
            .current_dir(firmware_dir())
            .args([
                "build",
                "--release",
                "--bin",
                "onboard",
                "--bin",
                "rover_cycle",
                "--message-format=json-render-diagnostics",
            ])
            .env_remove("RUSTFLAGS")
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .env_remove("CARGO_BUILD_RUSTFLAGS")
            .env_remove("CARGO_TARGET_DIR")
            .env_remove("CARGO_BUILD_TARGET")
            .env_remove("RUSTC_WRAPPER")
            .env_remove("CARGO_MAKEFLAGS")
            .env_remove("RUSTC_WORKSPACE_WRAPPER")
            .stdin(Stdio::null())
            .stderr(Stdio::inherit())
            .output()
            .expect("run nested cargo build for tests/firmware");
        assert!(
            out.status.success(),
            "firmware build failed ({}); see the compiler output above",
            out.status
        );
        let mut elves = BTreeMap::new();
        for line in String::from_utf8_lossy(&out.stdout).lines() {
            let Ok(msg) = serde_json::from_str::<serde_json::Value>(line) else {
                continue;
            };
            if msg["reason"] != "compiler-artifact" {
                continue;
            }
            if let (Some(exe), Some(name)) =
                (msg["executable"].as_str(), msg["target"]["name"].as_str())
            {
                elves.insert(name.to_string(), PathBuf::from(exe));
            }
        }
        eprintln!(
            "firmware built in {:.1} s: {:?}",
            t0.elapsed().as_secs_f64(),
            elves.keys()
        );
        Firmware { elves }
    })
}

/// One QEMU boot: exit code, decoded defmt messages, raw semihosting output.
struct Run {
    code: i32,
    lines: Vec<String>,
    wall: Duration,
}

impl Run {
    /// The `key=value` fields of the first line that starts with `RESULT `.
    fn result(&self) -> BTreeMap<String, String> {
        let line = self
            .lines
            .iter()
            .find(|l| l.starts_with("RESULT "))
            .unwrap_or_else(|| panic!("no RESULT line in {:#?}", self.lines));
        line.split_whitespace()
            .skip(1)
            .filter_map(|kv| kv.split_once('='))
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }
}

fn field<T: std::str::FromStr>(fields: &BTreeMap<String, String>, key: &str) -> T
where
    T::Err: std::fmt::Debug,
{
    fields
        .get(key)
        .unwrap_or_else(|| panic!("field {key} missing in {fields:?}"))
        .parse()
        .unwrap_or_else(|e| panic!("field {key}: {e:?}"))
}

/// Boots `elf` under QEMU (semihosting, `-icount shift=0`) and decodes its defmt output.
fn run_qemu(elf: &Path, args: &[&str]) -> Run {
    let t0 = Instant::now();
    let mut cmd = Command::new("qemu-system-arm");
    cmd.args([
        "-machine",
        "mps2-an386",
        "-cpu",
        "cortex-m4",
        "-display",
        "none",
    ])
    .args(["-semihosting-config", "enable=on,target=native"])
    .args(["-icount", "shift=0"])
    .arg("-kernel")
    .arg(elf);
    if !args.is_empty() {
        cmd.arg("-append").arg(args.join(" "));
    }
    // `-display none`, not `-nographic`: the latter needs a usable stdin (pitfall 7).
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("spawn qemu-system-arm");
    let mut stdout = child.stdout.take().expect("qemu stdout");
    let reader = std::thread::spawn(move || {
        let mut raw = Vec::new();
        stdout.read_to_end(&mut raw).map(|_| raw)
    });
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for qemu") {
            break status;
        }
        if t0.elapsed() > QEMU_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "{} did not exit within {QEMU_TIMEOUT:?} (hang or fault loop)",
                elf.display()
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let raw = reader
        .join()
        .expect("reader thread")
        .expect("read qemu stdout");
    let wall = t0.elapsed();
    let lines = decode_defmt(elf, &raw);
    let code = status
        .code()
        .unwrap_or_else(|| panic!("qemu killed by a signal: {status}"));
    Run { code, lines, wall }
}

/// Decodes a defmt stream with the ELF's table, in-process.
fn decode_defmt(elf: &Path, raw: &[u8]) -> Vec<String> {
    let bytes = std::fs::read(elf).expect("read firmware ELF");
    let table = defmt_decoder::Table::parse(&bytes)
        .expect("parse defmt table")
        .expect("firmware ELF has no defmt table");
    let mut decoder = table.new_stream_decoder();
    decoder.received(raw);
    let mut lines = Vec::new();
    loop {
        match decoder.decode() {
            Ok(frame) => lines.push(frame.display_message().to_string()),
            Err(defmt_decoder::DecodeError::UnexpectedEof) => break,
            Err(defmt_decoder::DecodeError::Malformed) => {
                panic!("malformed defmt frame after {lines:#?}")
            }
        }
    }
    lines
}

fn show(name: &str, run: &Run) {
    eprintln!(
        "--- {name}: exit {} in {:.2} s wall",
        run.code,
        run.wall.as_secs_f64()
    );
    for l in &run.lines {
        eprintln!("    {l}");
    }
}

/// Sizes of the allocated ELF sections: (flash, static RAM).
fn elf_sizes(elf: &Path) -> (u64, u64, Vec<(String, u64, u64)>) {
    use object::{Object, ObjectSection, SectionFlags};
    let bytes = std::fs::read(elf).expect("read ELF");
    let file = object::File::parse(&*bytes).expect("parse ELF");
    let (mut flash, mut ram) = (0, 0);
    let mut sections = Vec::new();
    for s in file.sections() {
        let SectionFlags::Elf { sh_flags } = s.flags() else {
            continue;
        };
        if sh_flags & u64::from(object::elf::SHF_ALLOC) == 0 || s.size() == 0 {
            continue;
        }
        let name = s.name().unwrap_or("?").to_string();
        let addr = s.address();
        // Flash holds what is loaded outside RAM plus the initial values of `.data`.
        let in_ram = (0x2000_0000..0x2000_0000 + RAM_BYTES).contains(&addr);
        let is_nobits = matches!(s.kind(), object::SectionKind::UninitializedData);
        if in_ram {
            ram += s.size();
            if !is_nobits {
                flash += s.size(); // .data: initial values are stored in flash
            }
        } else {
            flash += s.size();
        }
        sections.push((name, addr, s.size()));
    }
    (flash, ram, sections)
}

/// A result record: tag and words.
type Rec = (String, Vec<u32>);

/// The `REC tag [w, …]` lines of a run.
fn target_records(run: &Run) -> Vec<Rec> {
    run.lines
        .iter()
        .filter_map(|l| l.strip_prefix("REC "))
        .map(|l| {
            let (tag, rest) = l.split_once(' ').expect("REC tag");
            let inner = rest.trim().trim_start_matches('[').trim_end_matches(']');
            let words = inner
                .split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .map(|s| s.parse().expect("REC word"))
                .collect();
            (tag.to_string(), words)
        })
        .collect()
}

/// The `COUNT what n` lines of a run.
fn counts(run: &Run) -> Vec<(String, u64)> {
    run.lines
        .iter()
        .filter_map(|l| l.strip_prefix("COUNT "))
        .map(|l| {
            let (k, v) = l.split_once(' ').expect("COUNT line");
            (k.to_string(), v.trim().parse().expect("COUNT value"))
        })
        .collect()
}

/// Compares target and host records word by word; on a mismatch reports the first
/// differing records and the largest difference in f32 ULPs.
fn assert_same_records(what: &str, target: &[Rec], host: &[Rec]) {
    let mut bad = Vec::new();
    for (k, (t, h)) in target.iter().zip(host).enumerate() {
        if t != h {
            let worst =
                t.1.iter()
                    .zip(&h.1)
                    .map(|(&a, &b)| {
                        let key = |x: u32| -> i64 {
                            let i = i64::from(x as i32);
                            if i < 0 { i64::from(i32::MIN) - i } else { i }
                        };
                        key(a).abs_diff(key(b))
                    })
                    .max()
                    .unwrap_or(0);
            bad.push(format!(
                "record {k}: target {t:?}\n            host   {h:?} (largest word difference {worst} f32 ULPs)"
            ));
        }
    }
    assert_eq!(
        target.len(),
        host.len(),
        "{what}: {} records on target, {} on the host\n target {target:?}\n host {host:?}",
        target.len(),
        host.len()
    );
    assert!(
        bad.is_empty(),
        "{what}: results differ between Cortex-M4F and x86-64:\n  {}",
        bad.join("\n  ")
    );
    let words: usize = host.iter().map(|r| r.1.len()).sum();
    eprintln!(
        "{what}: bit-identical ({} records, {words} words)",
        host.len()
    );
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
        &[(d >> 32) as u32, d as u32, world.grains.len() as u32],
    );
    out
}

/// The `rover_cycle` computation on the host; also returns the estimates (prior first).
fn host_cycle() -> (Vec<Rec>, Vec<f32>) {
    let table = scenario::OnboardTable::decode(scenario::PATCH_TABLE).expect("patch table decodes");
    let planner = Planner::from_table(
        &table,
        scenario::rigid().unwrap(),
        scenario::limits().unwrap(),
    );
    let mut cycle =
        HopCycle::<{ scenario::CYCLE_HISTORY }>::new(planner, scenario::PRIOR, scenario::CYCLE)
            .unwrap();
    let mut world: Box<PatchWorld> = bytemuck::zeroed_box();
    *world = PatchWorld::new();
    let mut rover = PatchRover::new(&mut *world, scenario::PATCH_BED, f64::from(scenario::G));
    let mut recs = Vec::new();
    let mut mus = vec![cycle.estimate().mu];
    for &d in &scenario::CYCLE_DISTANCES {
        let r = cycle
            .hop(d, Direction::Positive, &mut rover)
            .unwrap_or_else(|e| panic!("host cycle hop failed: {e:?}"));
        eprintln!(
            "host hop {d} m: ω {:.1} rad/s, predicted θ {:.2}° v {:.4} m/s, observed θ {:.2}° v {:.4} m/s, \
             learned μ {:.3} ± {:.3} (χ² {:.2}), estimate {:.3} ± {:.3} → {:.3} ± {:.3}",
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
        );
        recs.push(("cycle".to_string(), scenario::cycle_words(&r).to_vec()));
        mus.push(r.estimate.mu);
    }
    (recs, mus)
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
                HopOutcome::NoHop(_) => Cell::no_hop(Validity::Stuck, 1),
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
fn fixtures_are_reproducible() {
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
    assert_eq!(t.axes().mu(), &[0.3, 0.5, 0.7]);
}

#[test]
fn onboard_planner_and_patch_hop_match_host() {
    if !qemu_or_skip() {
        return;
    }
    let elf = firmware().elf("onboard");
    let (run, (host, host_time)) = std::thread::scope(|s| {
        let h = s.spawn(|| {
            let t0 = Instant::now();
            let r = host_onboard();
            (r, t0.elapsed())
        });
        (run_qemu(elf, &[]), h.join().expect("host thread"))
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
fn rover_cycle_learns_the_hidden_mu() {
    if !qemu_or_skip() {
        return;
    }
    let elf = firmware().elf("rover_cycle");
    let (run, (host, mus)) = std::thread::scope(|s| {
        let h = s.spawn(host_cycle);
        (run_qemu(elf, &[]), h.join().expect("host thread"))
    });
    show("rover_cycle", &run);
    assert_eq!(run.code, 0, "rover_cycle exit code (2 = engine error)");
    assert_same_records("rover_cycle", &target_records(&run), &host);
    let truth = scenario::PATCH_TRUE_MU as f32;
    let errs: Vec<f32> = mus.iter().map(|m| (m - truth).abs()).collect();
    eprintln!("μ estimates {mus:?} (hidden μ {truth}); errors {errs:?}");
    for w in errs.windows(2) {
        assert!(
            w[1] <= w[0],
            "the μ estimate moved away from the hidden μ: {mus:?}"
        );
    }
    let last = *errs.last().unwrap();
    assert!(
        last < 0.5 * errs[0],
        "the μ estimate did not close half the gap to the hidden μ: {mus:?}"
    );
    let f = run.result();
    let target_mu: f32 = field(&f, "mu");
    assert_eq!(target_mu.to_bits(), mus.last().unwrap().to_bits());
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
fn onboard_firmware_fits_the_memory_budget() {
    if !qemu_or_skip() {
        return;
    }
    let bless = std::env::var_os("HOP_BLESS").is_some_and(|v| v == "1");
    let expected = firmware_dir().join("expected");
    let mut problems = Vec::new();
    for name in ["onboard", "rover_cycle"] {
        let (flash, ram, sections) = elf_sizes(firmware().elf(name));
        eprintln!(
            "{name}: flash {flash} B ({:.1} KiB of {} KiB), static RAM {ram} B ({:.1} KiB of {} KiB), \
             stack region {} B",
            flash as f64 / 1024.0,
            FLASH_BYTES / 1024,
            ram as f64 / 1024.0,
            RAM_BYTES / 1024,
            RAM_BYTES - ram
        );
        let mut golden = format!(
            "# {name}: section sizes in bytes of the release ELF (flash = code + rodata + .data image).\n\
             # Checked by tests/tests/qemu_onboard.rs; re-bless with HOP_BLESS=1.\n"
        );
        for (s, addr, size) in &sections {
            eprintln!("    {s:<16} {addr:#010x} {size:>8}");
            golden += &format!("section {s} {size}\n");
        }
        golden += &format!("flash {flash}\nram {ram}\n");
        assert!(
            flash <= FLASH_BYTES && ram <= RAM_BYTES,
            "{name} exceeds the memory map"
        );
        let path = expected.join(format!("{name}.size"));
        if bless {
            std::fs::write(&path, &golden).expect("write .size golden");
            eprintln!("    blessed {}", path.display());
            continue;
        }
        let Ok(old) = std::fs::read_to_string(&path) else {
            problems.push(format!(
                "{}: missing (run with HOP_BLESS=1)",
                path.display()
            ));
            continue;
        };
        let get = |key: &str| -> u64 {
            old.lines()
                .find_map(|l| l.strip_prefix(key)?.trim().parse().ok())
                .unwrap_or(0)
        };
        let (old_flash, old_ram) = (get("flash "), get("ram "));
        if ram > old_ram {
            problems.push(format!("{name}: static RAM grew from {old_ram} to {ram} B"));
        }
        if flash as f64 > old_flash as f64 * 1.10 {
            problems.push(format!(
                "{name}: flash grew from {old_flash} to {flash} B (over 10 %)"
            ));
        }
    }
    assert!(
        problems.is_empty(),
        "memory budget goldens:\n  {}\nIf intended: HOP_BLESS=1 cargo test -p hop-tests --test qemu_onboard",
        problems.join("\n  ")
    );
}
