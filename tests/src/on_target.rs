//! Host side of the on-target tests, shared by `tests/tests/qemu.rs` and
//! `tests/tests/qemu_onboard.rs`: builds firmware from the workspace `tests/firmware` for
//! `thumbv7em-none-eabihf` with a nested cargo, boots an ELF under `qemu-system-arm -machine
//! mps2-an386 -cpu cortex-m4 -icount shift=0` with semihosting, decodes its defmt stream
//! in-process (`defmt-decoder`), and measures and checks the ELF's section sizes.
//!
//! Each test binary builds only the firmware targets it boots (see [`build_firmware`]).

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// Wall-clock safety net of one QEMU run, for an emulator that stops executing at all.
/// It never decides a test: every run is bounded by its instruction budget (the
/// `insns_max` argument of [`run_qemu`]), which the firmware enforces under `-icount`,
/// so a loaded machine gives the same pass or fail as an idle one. Two hours is far
/// beyond the longest run (the whole graded hop, minutes).
pub const QEMU_SAFETY_NET: Duration = Duration::from_secs(7200);
/// The linker's RAM region (tests/firmware/memory.x).
pub const RAM_BYTES: u64 = 256 * 1024;
/// The linker's FLASH region.
pub const FLASH_BYTES: u64 = 1024 * 1024;
/// Allowed flash growth over the `.size` golden before a test asks for a re-bless.
pub const FLASH_SLACK: f64 = 1.10;

/// The firmware workspace, `tests/firmware`.
pub fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("firmware")
}

/// The flight firmware's panic-never workspace (`tests/firmware-flight`).
pub fn flight_firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("firmware-flight")
}

/// True if QEMU can run; false (after saying so) if the tests should be skipped.
///
/// # Panics
/// If `qemu-system-arm` is missing and `HOP_REQUIRE_QEMU=1`.
pub fn have_qemu() -> bool {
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
pub struct Firmware {
    elves: BTreeMap<String, PathBuf>,
}

impl Firmware {
    /// The ELF of target `name`.
    ///
    /// # Panics
    /// If `name` was not built.
    pub fn elf(&self, name: &str) -> &Path {
        self.elves.get(name).unwrap_or_else(|| {
            panic!(
                "firmware target {name} not built; have {:?}",
                self.elves.keys()
            )
        })
    }
}

/// Builds the firmware targets chosen by `select` (cargo arguments such as `--bins`,
/// `--tests` or `--bin NAME`) in release mode. Callers keep the result in a `OnceLock` so a
/// test process builds once.
///
/// # Panics
/// If the nested cargo cannot run or the build fails.
pub fn build_firmware(select: &[&str]) -> Firmware {
    let t0 = Instant::now();
    let out = nested_thumb_build(&firmware_dir(), select);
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
}

/// A release build of the thumb workspace in `dir` with `select` (cargo arguments), its
/// JSON messages on stdout and the compiler's diagnostics on stderr (inherited). The
/// nested cargo runs *in* `dir` so its .cargo/config.toml (target, DEFMT_LOG) applies,
/// with what the outer cargo or the caller may have set that would change or break the
/// thumb build removed (EMBEDDED.md §7, pitfalls 1 and 2).
///
/// # Panics
/// If cargo cannot be started.
pub fn nested_thumb_build(dir: &std::path::Path, select: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO"))
        .current_dir(dir)
        .args(["build", "--release"])
        .args(select)
        .arg("--message-format=json-render-diagnostics")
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
        .unwrap_or_else(|e| panic!("run nested cargo build in {}: {e}", dir.display()))
}

/// One QEMU boot: exit code, decoded defmt messages, raw semihosting output.
pub struct Run {
    /// QEMU's exit code (the firmware's semihosting exit status).
    pub code: i32,
    /// The decoded defmt messages.
    pub lines: Vec<String>,
    /// The raw semihosting output.
    pub raw: Vec<u8>,
    /// Wall-clock time of the boot.
    pub wall: Duration,
}

impl Run {
    /// The `key=value` fields of the first line that starts with `RESULT `.
    ///
    /// # Panics
    /// If there is no `RESULT` line.
    pub fn result(&self) -> BTreeMap<String, String> {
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

/// Field `key` of a `RESULT` line, parsed.
///
/// # Panics
/// If the field is missing or does not parse.
pub fn field<T: std::str::FromStr>(fields: &BTreeMap<String, String>, key: &str) -> T
where
    T::Err: std::fmt::Debug,
{
    fields
        .get(key)
        .unwrap_or_else(|| panic!("field {key} missing in {fields:?}"))
        .parse()
        .unwrap_or_else(|e| panic!("field {key}: {e:?}"))
}

/// Exit code of a firmware run that used up its instruction budget
/// (`hop_firmware::EXIT_BUDGET`).
pub const EXIT_BUDGET: i32 = 4;

/// Boots `elf` under QEMU (semihosting, `-icount shift=0`) with `args` and the
/// instruction budget `insns_max` (passed as `insns_max=N`; the firmware exits with
/// [`EXIT_BUDGET`] once it has run about that many instructions, rounded up to 6.7·10⁸),
/// and decodes its defmt output.
///
/// # Panics
/// If QEMU cannot run, is still running after [`QEMU_SAFETY_NET`], is killed by a signal,
/// or the defmt stream is malformed.
pub fn run_qemu(elf: &Path, args: &[&str], insns_max: u64) -> Run {
    let budget = format!("insns_max={insns_max}");
    let mut all: Vec<&str> = args.to_vec();
    all.push(&budget);
    let args = &all[..];
    let timeout = QEMU_SAFETY_NET;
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
        if t0.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "{} still running after {timeout:?}: the emulator stopped executing",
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
    if code == EXIT_BUDGET {
        eprintln!(
            "{}: used up its instruction budget of {insns_max} (exit {EXIT_BUDGET})",
            elf.display()
        );
    }
    Run {
        code,
        lines,
        raw,
        wall,
    }
}

/// Decodes a defmt stream with the ELF's table, in-process.
///
/// # Panics
/// If the ELF cannot be read, has no defmt table, or a frame is malformed.
pub fn decode_defmt(elf: &Path, raw: &[u8]) -> Vec<String> {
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

/// Prints a run: exit code, wall time and every decoded line.
pub fn show(name: &str, run: &Run) {
    eprintln!(
        "--- {name}: exit {} in {:.2} s wall",
        run.code,
        run.wall.as_secs_f64()
    );
    for l in &run.lines {
        eprintln!("    {l}");
    }
}

/// Distance in units in the last place between two f32 bit patterns.
pub fn ulps(a: u32, b: u32) -> u64 {
    // Map the sign-magnitude bits onto a monotonic integer line.
    let key = |x: u32| -> i64 {
        let i = i64::from(x as i32);
        if i < 0 { i64::from(i32::MIN) - i } else { i }
    };
    key(a).abs_diff(key(b))
}

/// Sizes of the allocated ELF sections: (flash, static RAM, [(section, address, size)]).
///
/// # Panics
/// If the ELF cannot be read or parsed.
pub fn elf_sizes(elf: &Path) -> (u64, u64, Vec<(String, u64, u64)>) {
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

/// Checks the section sizes of the firmware targets `names` against their goldens
/// (RTIC's `.size` files, `tests/firmware/expected/NAME.size`): each must fit the memory map,
/// static RAM may not grow at all, flash by at most [`FLASH_SLACK`]. With `HOP_BLESS=1` the
/// goldens are rewritten instead. `test` is the test binary (`qemu`, `qemu_onboard`), named
/// in the golden's header and the re-bless hint.
///
/// # Panics
/// If a target exceeds the memory map or a golden is missing or exceeded.
pub fn check_memory_budget(firmware: &Firmware, names: &[&str], test: &str) {
    let bless = std::env::var_os("HOP_BLESS").is_some_and(|v| v == "1");
    let expected = firmware_dir().join("expected");
    let mut problems = Vec::new();
    for &name in names {
        let (flash, ram, sections) = elf_sizes(firmware.elf(name));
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
             # Checked by tests/tests/{test}.rs; re-bless with HOP_BLESS=1.\n"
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
        "memory budget goldens (tests/firmware/expected/*.size):\n  {}\nIf intended: HOP_BLESS=1 cargo test -p hop-tests --test {test}",
        problems.join("\n  ")
    );
}

/// A result record: tag and words.
pub type Rec = (String, Vec<u32>);

/// The `REC tag [w, …]` lines of a run.
pub fn target_records(run: &Run) -> Vec<Rec> {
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
pub fn counts(run: &Run) -> Vec<(String, u64)> {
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
pub fn assert_same_records(what: &str, target: &[Rec], host: &[Rec]) {
    let mut bad = Vec::new();
    for (k, (t, h)) in target.iter().zip(host).enumerate() {
        if t != h {
            let worst =
                t.1.iter()
                    .zip(&h.1)
                    .map(|(&a, &b)| ulps(a, b))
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
