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
                "--bins",
                "--tests",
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
    raw: Vec<u8>,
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
    Run {
        code,
        lines,
        raw,
        wall,
    }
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

#[test]
fn libm_and_arithmetic_bits_match_host() {
    if !qemu_or_skip() {
        return;
    }
    let run = run_qemu(firmware().elf("mathcheck"), &[]);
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
fn on_target_tests_pass() {
    if !qemu_or_skip() {
        return;
    }
    let run = run_qemu(firmware().elf("target"), &[]);
    show("on-target tests", &run);
    assert_eq!(run.code, 0, "on-target test harness failed");
    let last = run.lines.last().map(String::as_str).unwrap_or("");
    assert!(
        last.starts_with("test result: ok."),
        "closing line: {last:?}"
    );
    // Filters reach the firmware through semihosting argv.
    let filtered = run_qemu(firmware().elf("target"), &["sqrt"]);
    assert_eq!(filtered.code, 0);
    let last = filtered.lines.last().map(String::as_str).unwrap_or("");
    assert!(
        last.contains("1 passed") && !last.contains(" 0 filtered"),
        "filtered: {last:?}"
    );
}

/// Steps of the short settle prefix booted twice by the determinism test.
const PREFIX_STEPS: u64 = 3000;

/// The full settle on target (one boot, shared by the tests).
fn settle_run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| run_qemu(firmware().elf("settle"), &[]))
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

/// Distance in units in the last place between two f32 bit patterns.
fn ulps(a: u32, b: u32) -> u64 {
    // Map the sign-magnitude bits onto a monotonic integer line.
    let key = |x: u32| -> i64 {
        let i = i64::from(x as i32);
        if i < 0 { i64::from(i32::MIN) - i } else { i }
    };
    key(a).abs_diff(key(b))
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
    let names = ["x", "y", "vx", "vy", "angle", "omega"];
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
        (world.steps(), world.grains.len() as u64, world.grains.len()),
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
fn settle_digest_is_bit_identical_to_host_f32() {
    if !qemu_or_skip() {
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

#[test]
fn instruction_count_is_deterministic() {
    if !qemu_or_skip() {
        return;
    }
    // Two boots of the settle prefix (lattice + PREFIX_STEPS steps), side by side.
    let elf = firmware().elf("settle");
    let arg = format!("steps={PREFIX_STEPS}");
    let (a, b) = std::thread::scope(|s| {
        let second = s.spawn(|| run_qemu(elf, &[&arg]));
        (run_qemu(elf, &[&arg]), second.join().expect("second boot"))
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
fn bench_qemu_insns_per_particle_step() {
    assert!(
        qemu_or_skip(),
        "qemu-system-arm is needed for the benchmark"
    );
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

/// Allowed flash growth over the `.size` golden before the test asks for a re-bless.
const FLASH_SLACK: f64 = 1.10;

#[test]
fn firmware_fits_the_memory_budget() {
    if !qemu_or_skip() {
        return;
    }
    // Goldens (RTIC's `.size` files): static RAM may not grow at all, flash by 10 %.
    // Re-bless after an intended change: HOP_BLESS=1 cargo test -p hop-tests --test qemu
    let bless = std::env::var_os("HOP_BLESS").is_some_and(|v| v == "1");
    let expected = firmware_dir().join("expected");
    let mut problems = Vec::new();
    for name in ["settle", "mathcheck", "target"] {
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
             # Checked by tests/tests/qemu.rs; re-bless with HOP_BLESS=1.\n"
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
        if let Some((_, _, data)) = sections.iter().find(|(s, _, _)| s == ".data")
            && *data > 4096
        {
            // A `static` World whose `new()` is not all-zero bytes lands in .data: its whole
            // initial image then costs flash and a copy at reset, instead of zeroed .bss.
            eprintln!(
                "    WARNING: {name} has {data} B of .data (a non-zero const initial value, e.g. \
                 World::new()); all-zero statics would go to .bss and cost no flash"
            );
        }
        let path = expected.join(format!("{name}.size"));
        if bless {
            std::fs::create_dir_all(&expected).expect("create expected/");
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
        if flash as f64 > old_flash as f64 * FLASH_SLACK {
            problems.push(format!(
                "{name}: flash grew from {old_flash} to {flash} B (over {:.0} %)",
                (FLASH_SLACK - 1.0) * 100.0
            ));
        }
        if ram < old_ram || (flash as f64) < old_flash as f64 / FLASH_SLACK {
            eprintln!(
                "    note: {name} shrank (flash {old_flash} → {flash}, RAM {old_ram} → {ram}); consider HOP_BLESS=1"
            );
        }
    }
    assert!(
        problems.is_empty(),
        "memory budget goldens (tests/firmware/expected/*.size):\n  {}\nIf intended: HOP_BLESS=1 cargo test -p hop-tests --test qemu",
        problems.join("\n  ")
    );
}
