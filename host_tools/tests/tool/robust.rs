//! Issue 20: input checked before work, checked seed arithmetic, safe writes and output
//! folder guards, checksummed journals, clear messages.

use crate::common;

use common::{Synthetic, bin, read, tiny_params, tmp};
use host_tools::seed_pool::{pool_tables, read_sweep_table};
use host_tools::sweep::journal::JOURNAL_FILE;
use host_tools::sweep::{RunOptions, SweepParams, SweepStatus, merge, run_sweep};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn host_tools(args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run host-tools")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Limits of a command that must be refused at once, before any work: 20 s of CPU time
/// (not of the clock: a loaded machine gives the same result) and 4 GiB of address space
/// (an allocation sized by bad input aborts instead of swapping).
const REFUSAL_LIMITS: &str = "ulimit -S -t 20 -v 4194304";

/// `host-tools args` under [`REFUSAL_LIMITS`].
fn host_tools_limited(args: &[&str]) -> Output {
    Command::new("bash")
        .arg("-c")
        .arg(format!("{REFUSAL_LIMITS} && exec \"$0\" \"$@\""))
        .arg(bin())
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run host-tools under ulimit")
}

/// The command, run under [`REFUSAL_LIMITS`], failed with exit code 1 or 2, printed
/// exactly one `error:` line holding every needle, and no panic or backtrace.
#[track_caller]
fn refused(args: &[&str], needles: &[&str]) -> String {
    let o = host_tools_limited(args);
    let e = stderr(&o);
    let code = o.status.code();
    assert!(
        matches!(code, Some(1) | Some(2)),
        "{args:?}: exit {code:?}, expected 1 or 2:\n{e}"
    );
    let errors: Vec<&str> = e.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{args:?}: one error line expected:\n{e}");
    for n in needles {
        assert!(errors[0].contains(n), "{args:?}: `{n}` not in:\n{e}");
    }
    for bad in ["panicked", "backtrace", "RUST_BACKTRACE"] {
        assert!(!e.contains(bad), "{args:?}: `{bad}` in:\n{e}");
    }
    e
}

fn params_with(seed_base: u64, seeds: u32) -> SweepParams {
    common::tiny_params_seeds(Some(seed_base), seeds)
}

fn sweep_into(dir: &Path, p: &SweepParams) {
    let r = run_sweep(p, &Synthetic::new(), dir, &RunOptions::default()).unwrap();
    assert_eq!(r.status, SweepStatus::Complete);
}

// ---- 1. Work before validation -------------------------------------------------------

#[test]
fn range_count_checked_before_allocation_on_every_path() {
    let dir = tmp("range-count");
    let out = dir.join("out");
    for n in ["18446744073709551615", "1000000000"] {
        let omega = format!("1:2:{n}");
        refused(
            &[
                "build-table",
                "--dry-run",
                "--omega",
                &omega,
                "--out",
                s(&out),
            ],
            &["omega axis", n, "more than the 32"],
        );
    }
    let sweep = dir.join("sweep.toml");
    std::fs::write(&sweep, "omega = \"1:2:18446744073709551615\"\n").unwrap();
    refused(
        &[
            "build-table",
            "--dry-run",
            "--sweep",
            s(&sweep),
            "--out",
            s(&out),
        ],
        &["omega axis", "more than the 32"],
    );
    let study = dir.join("study.toml");
    std::fs::write(&study, "mu = \"0.1:0.5:1000000000\"\n").unwrap();
    refused(
        &["patch-study", "--study", s(&study), "--out", s(&out)],
        &["mu axis", "more than the 32"],
    );
    // Refused at once: within REFUSAL_LIMITS, no 15.6 GB allocated.
    assert!(!out.exists());
}

#[test]
fn bed_cache_that_is_a_file_is_refused_before_building_a_bed() {
    let dir = tmp("bed-cache-file");
    let file = dir.join("cache");
    std::fs::write(&file, b"not a folder").unwrap();
    let out = dir.join("out");
    let bed = "spheres=200,width=0.06";
    refused(
        &[
            "simulate",
            "--bed",
            bed,
            "--bed-cache",
            s(&file),
            "--out",
            s(&out),
            "-q",
        ],
        &["--bed-cache", "is a file"],
    );
    refused(
        &[
            "bench",
            "--bed",
            bed,
            "--bed-cache",
            s(&file),
            "--steps",
            "1",
        ],
        &["--bed-cache", "is a file"],
    );
    let below = file.join("sub");
    refused(
        &[
            "bench",
            "--bed",
            bed,
            "--bed-cache",
            s(&below),
            "--steps",
            "1",
        ],
        &["--bed-cache", "is a file"],
    );
    assert!(!out.exists());
    assert_eq!(read(&file), b"not a folder");
}

#[test]
fn patch_study_reference_seeds_zero_names_its_flag() {
    let out = tmp("ref-seeds-0").join("out");
    refused(
        &["patch-study", "--reference-seeds", "0", "--out", s(&out)],
        &["--reference-seeds", "at least 1"],
    );
    refused(
        &["patch-study", "--seeds", "0", "--out", s(&out)],
        &["--seeds", "at least 1"],
    );
    assert!(!out.exists());
}

#[test]
fn patch_study_tolerances_out_of_range_are_refused_with_their_range() {
    let dir = tmp("study-tol");
    let out = dir.join("out");
    for (line, key, range) in [
        ("theta_tol_deg = nan", "theta_tol_deg", "(0, 90]"),
        ("theta_tol_deg = 0.0", "theta_tol_deg", "(0, 90]"),
        ("speed_tol = -1.0", "speed_tol", "(0, 10]"),
        ("speed_tol = inf", "speed_tol", "(0, 10]"),
        (
            "world_budget_kib = -5.0",
            "world_budget_kib",
            "(0, 1048576]",
        ),
        (
            "world_budget_kib = 1e300",
            "world_budget_kib",
            "(0, 1048576]",
        ),
    ] {
        let f = dir.join("study.toml");
        std::fs::write(&f, format!("{line}\n")).unwrap();
        refused(
            &["patch-study", "--study", s(&f), "--out", s(&out)],
            &[key, range],
        );
    }
    assert!(!out.exists());
}

#[test]
fn bench_steps_zero_is_refused() {
    let dir = tmp("bench-steps");
    refused(
        &[
            "bench",
            "--bed",
            "spheres=200,width=0.06",
            "--steps",
            "0",
            "--bed-cache",
            s(&dir.join("beds")),
        ],
        &["--steps", "at least 1"],
    );
    assert!(!dir.join("beds").exists());
}

// ---- 2. Unchecked arithmetic -----------------------------------------------------------

#[test]
fn seed_range_overflow_is_refused() {
    let out = tmp("seed-overflow").join("out");
    let max = u64::MAX.to_string();
    refused(
        &[
            "build-table",
            "--dry-run",
            "--seed-base",
            &max,
            "--seeds",
            "2",
            "--out",
            s(&out),
        ],
        &["--seed-base", "overflows u64"],
    );
    // The last seed itself is fine.
    let o = host_tools(&[
        "build-table",
        "--dry-run",
        "--seed-base",
        &max,
        "--seeds",
        "1",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The same through a sweep file.
    let f = out.parent().unwrap().join("sweep.toml");
    std::fs::write(&f, format!("seed_base = {max}\nseeds = 3\n")).unwrap();
    refused(
        &[
            "build-table",
            "--dry-run",
            "--sweep",
            s(&f),
            "--out",
            s(&out),
        ],
        &["overflows u64"],
    );
}

#[test]
fn pool_tables_seed_overflow_is_an_error_not_a_panic() {
    let a = tmp("pool-ovf-a");
    let b = tmp("pool-ovf-b");
    let p = params_with(u64::MAX, 1);
    sweep_into(&a, &p);
    sweep_into(&b, &p);
    let parts = vec![
        read_sweep_table(&a.join("table.bin")).unwrap(),
        read_sweep_table(&b.join("table.bin")).unwrap(),
    ];
    let e = format!("{:#}", pool_tables(parts).unwrap_err());
    assert!(e.contains("overflows u64"), "{e}");
}

// ---- 3. Data loss ----------------------------------------------------------------------

fn two_seed_tables(name: &str) -> (PathBuf, PathBuf) {
    let a = tmp(&format!("{name}-a"));
    let b = tmp(&format!("{name}-b"));
    sweep_into(&a, &params_with(0, 2));
    sweep_into(&b, &params_with(2, 2));
    (a, b)
}

#[test]
fn pool_tables_refuses_out_equal_to_input() {
    let (a, b) = two_seed_tables("pool-in");
    let before = read(&a.join("table.bin"));
    let (ta, tb) = (a.join("table.bin"), b.join("table.bin"));
    refused(
        &["pool-tables", s(&ta), s(&tb), "--out", s(&a)],
        &["--out", "is or contains the input", "--force"],
    );
    // A parent folder that contains an input is refused too.
    refused(
        &[
            "pool-tables",
            s(&ta),
            s(&tb),
            "--out",
            s(a.parent().unwrap()),
        ],
        &["is or contains the input"],
    );
    assert_eq!(read(&a.join("table.bin")), before);
    let out = tmp("pool-in-out");
    let o = host_tools(&["pool-tables", s(&ta), s(&tb), "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("seeds 0–3"), "{}", stderr(&o));
}

#[test]
fn merge_refuses_out_that_is_a_shard_or_holds_another_sweep() {
    let shard = tmp("merge-guard-shard");
    sweep_into(&shard, &tiny_params());
    let other = tmp("merge-guard-other");
    sweep_into(&other, &params_with(7, 1));
    let before = read(&other.join("table.bin"));
    refused(
        &["merge", s(&shard), "--out", s(&shard)],
        &["is or contains the input"],
    );
    refused(
        &["merge", s(&shard), "--out", s(&other)],
        &["holds a table of another sweep", "--force"],
    );
    assert_eq!(read(&other.join("table.bin")), before);
    // With --force the table is replaced and the other sweep's journal moved aside.
    let o = host_tools(&["merge", s(&shard), "--out", s(&other), "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        read(&other.join("table.bin")),
        read(&shard.join("table.bin"))
    );
    assert!(!other.join(JOURNAL_FILE).exists());
    assert!(other.join("journal.jsonl.replaced").exists());
    // A folder holding only another sweep's journal is refused as well.
    let j = tmp("merge-guard-journal");
    let o = run_sweep(
        &params_with(9, 1),
        &Synthetic::new(),
        &j,
        &RunOptions {
            max_runs: Some(3),
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert!(matches!(o.status, SweepStatus::Incomplete { .. }));
    refused(
        &["merge", s(&shard), "--out", s(&j)],
        &["holds a journal of another sweep"],
    );
    assert!(!j.join("table.bin").exists());
}

#[test]
fn build_table_refuses_a_folder_holding_another_sweeps_table() {
    let dir = tmp("bt-other");
    let merged = tmp("bt-other-merged");
    sweep_into(&dir, &params_with(7, 1));
    merge(std::slice::from_ref(&dir), &merged, vec![]).unwrap();
    // `merged` holds a finished table but no journal.
    let before = read(&merged.join("table.bin"));
    let e = run_sweep(
        &tiny_params(),
        &Synthetic::new(),
        &merged,
        &RunOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("holds a table of another sweep"), "{e}");
    assert_eq!(read(&merged.join("table.bin")), before);
    let forced = RunOptions {
        force: true,
        ..RunOptions::default()
    };
    run_sweep(&tiny_params(), &Synthetic::new(), &merged, &forced).unwrap();
    assert_ne!(read(&merged.join("table.bin")), before);
}

#[cfg(unix)]
#[test]
fn merge_does_not_follow_a_planted_symlink() {
    let shard = tmp("link-shard");
    sweep_into(&shard, &tiny_params());
    let out = tmp("link-out");
    let victim = tmp("link-victim").join("victim.txt");
    std::fs::write(&victim, b"unrelated").unwrap();
    for name in ["table.tmp", "table.bin", "table.csv", "provenance.tmp"] {
        std::os::unix::fs::symlink(&victim, out.join(name)).unwrap();
    }
    let o = host_tools(&["merge", s(&shard), "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read(&victim), b"unrelated");
    assert_eq!(read(&out.join("table.bin")), read(&shard.join("table.bin")));
}

#[cfg(unix)]
#[test]
fn second_writer_is_refused_naming_the_lock_holder() {
    let shard = tmp("lock-shard");
    sweep_into(&shard, &tiny_params());
    let out = tmp("lock-out");
    let lock = host_tools::outfile::OutLock::acquire(&out).unwrap();
    let pid = std::process::id().to_string();
    refused(
        &["merge", s(&shard), "--out", s(&out)],
        &["in use by process", &pid],
    );
    refused(
        &crate::common::one_cell_table_args("spheres=200,width=0.08", s(&out)),
        &["in use by process", &pid],
    );
    assert!(!out.join("table.bin").exists());
    assert!(!out.join(JOURNAL_FILE).exists());
    drop(lock);
    // A lock file left by a process that is gone (kill -9) is taken over.
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    std::fs::write(
        out.join(host_tools::outfile::LOCK_FILE),
        format!("{dead}\n"),
    )
    .unwrap();
    let o = host_tools(&["merge", s(&shard), "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!("of process {dead}, which is no longer running")),
        "{}",
        stderr(&o)
    );
    assert!(!out.join(host_tools::outfile::LOCK_FILE).exists());
    // And by the library's sweep.
    std::fs::write(
        shard.join(host_tools::outfile::LOCK_FILE),
        format!("{dead}\n"),
    )
    .unwrap();
    sweep_into(&shard, &tiny_params());
}

// ---- 4. Forgeable journals ---------------------------------------------------------------

/// Changes one digit of the first `"theta_rad":` value on line `lineno` (1-based).
fn forge_one_digit(journal: &Path, lineno: usize) {
    let text = String::from_utf8(read(journal)).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let line = &mut lines[lineno - 1];
    let at = line.find("\"theta_rad\":").expect("a hop line") + "\"theta_rad\":".len();
    let digit = line[at..]
        .char_indices()
        .find(|(_, c)| c.is_ascii_digit() && *c != '0')
        .map(|(i, _)| at + i)
        .unwrap();
    let c = line.as_bytes()[digit];
    let new = if c == b'9' { '1' } else { (c + 1) as char };
    line.replace_range(digit..digit + 1, &new.to_string());
    std::fs::write(journal, lines.join("\n") + "\n").unwrap();
}

/// The first run line (1-based line number) of a hop.
fn a_hop_line(journal: &Path) -> usize {
    let text = String::from_utf8(read(journal)).unwrap();
    text.lines()
        .position(|l| l.contains("\"theta_rad\":"))
        .unwrap()
        + 1
}

#[test]
fn journal_line_checksum_detects_one_digit() {
    let dir = tmp("forge");
    sweep_into(&dir, &tiny_params());
    let table = read(&dir.join("table.bin"));
    let journal = dir.join(JOURNAL_FILE);
    let n = a_hop_line(&journal);
    forge_one_digit(&journal, n);
    // merge refuses it, naming the file and the line.
    let e = format!(
        "{:#}",
        merge(std::slice::from_ref(&dir), &tmp("forge-out"), vec![]).unwrap_err()
    );
    assert!(e.contains(&format!("journal.jsonl:{n}")), "{e}");
    assert!(e.contains("checksum"), "{e}");
    let o = host_tools(&["merge", s(&dir), "--out", s(&tmp("forge-out2"))]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains(&format!("journal.jsonl:{n}")));
    // Resume drops the line with a warning and recomputes that run: the same table.
    let r = run_sweep(
        &tiny_params(),
        &Synthetic::new(),
        &dir,
        &RunOptions::default(),
    )
    .unwrap();
    assert_eq!(r.computed, 1);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains(&format!(":{n}:")) && w.contains("checksum")),
        "{:?}",
        r.warnings
    );
    assert_eq!(read(&dir.join("table.bin")), table);
}

/// Removes the `,"crc":"…"` member from every line: a journal as written before checksums.
fn strip_checksums(journal: &Path) {
    let text = String::from_utf8(read(journal)).unwrap();
    let re: Vec<String> = text
        .lines()
        .map(|l| {
            let at = l.rfind(",\"crc\":\"").unwrap();
            format!("{}}}", &l[..at])
        })
        .collect();
    std::fs::write(journal, re.join("\n") + "\n").unwrap();
}

#[test]
fn legacy_journal_without_checksums_is_read_but_a_checksum_must_verify() {
    let dir = tmp("legacy");
    sweep_into(&dir, &tiny_params());
    let table = read(&dir.join("table.bin"));
    let journal = dir.join(JOURNAL_FILE);
    strip_checksums(&journal);
    let out = tmp("legacy-out");
    merge(std::slice::from_ref(&dir), &out, vec![]).unwrap();
    assert_eq!(read(&out.join("table.bin")), table);
    // Every committed study journal (docs/study/**, read by documented
    // `patch-study --report-only` commands) is a legacy journal and still reads cleanly.
    fn journals(dir: &Path, found: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                journals(&p, found);
            } else if p.file_name() == Some(JOURNAL_FILE.as_ref()) {
                found.push(p);
            }
        }
    }
    let mut committed = Vec::new();
    journals(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/study"),
        &mut committed,
    );
    for path in &committed {
        let j = host_tools::sweep::journal::read_journal(path)
            .unwrap()
            .unwrap();
        assert!(
            j.bad_checksums.is_empty(),
            "{}: {:?}",
            path.display(),
            j.bad_checksums
        );
    }
    // In a checksummed journal, a line without its checksum is refused by merge.
    let dir2 = tmp("legacy-mixed");
    sweep_into(&dir2, &tiny_params());
    let j2 = dir2.join(JOURNAL_FILE);
    let text = String::from_utf8(read(&j2)).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let at = lines[3].rfind(",\"crc\":\"").unwrap();
    lines[3] = format!("{}}}", &lines[3][..at]);
    std::fs::write(&j2, lines.join("\n") + "\n").unwrap();
    let e = format!(
        "{:#}",
        merge(
            std::slice::from_ref(&dir2),
            &tmp("legacy-mixed-out"),
            vec![]
        )
        .unwrap_err()
    );
    assert!(
        e.contains("journal.jsonl:4") && e.contains("no checksum"),
        "{e}"
    );
}

// ---- 6. Messages --------------------------------------------------------------------------

#[test]
fn os_errors_are_printed_once() {
    let dir = tmp("os-once");
    let missing = dir.join("missing.toml");
    let e = refused(
        &[
            "build-table",
            "--dry-run",
            "--sweep",
            s(&missing),
            "--out",
            s(&dir.join("o")),
        ],
        &["missing.toml"],
    );
    assert_eq!(e.matches("os error 2").count(), 1, "{e}");
    let e = refused(
        &[
            "simulate",
            "--scenario",
            s(&missing),
            "--out",
            s(&dir.join("o")),
        ],
        &["missing.toml"],
    );
    assert_eq!(e.matches("os error 2").count(), 1, "{e}");
    assert!(!dir.join("o").exists());
}

#[test]
fn negative_numbers_reach_the_range_check() {
    let dir = tmp("negative");
    let out = dir.join("o");
    let e = refused(
        &[
            "simulate",
            "--mu",
            "-0.5",
            "--bed",
            "spheres=200,width=0.06",
            "--bed-cache",
            s(&dir.join("beds")),
            "--out",
            s(&out),
            "-q",
        ],
        &[],
    );
    assert!(!e.contains("unexpected argument"), "{e}");
    assert!(!out.exists());
    refused(
        &[
            "plan",
            "--table",
            s(&dir.join("t.bin")),
            "--mu",
            "0.5",
            "--g",
            "1e-4",
            "--distance",
            "1",
            "--omega-max",
            "1e300",
        ],
        &[
            "--omega-max",
            "torquer speed |ω| must lie in [10, 10000] rad/s, got 1e300",
        ],
    );
}

/// Every numeric flag touched by issue 20, with NaN, ±inf, 0, negative, 1e300, the
/// smallest subnormal and integers past u64::MAX where they are out of range: refused with
/// exit 1 or 2, one `error:` line naming the flag, no backtrace, no output file.
#[test]
fn bad_numeric_flags_are_refused_cleanly() {
    let dir = tmp("bad-flags");
    let out = dir.join("out");
    let o = s(&out).to_string();
    let beds = dir.join("beds");
    let cache = s(&beds).to_string();
    let table = s(&dir.join("none.bin")).to_string();
    let big = "18446744073709551616"; // u64::MAX + 1
    let max = u64::MAX.to_string();
    let sub = "4.9e-324";
    let mut cases: Vec<(Vec<String>, &str)> = Vec::new();
    fn case(args: &[&str], flag: &'static str) -> (Vec<String>, &'static str) {
        (args.iter().map(|a| a.to_string()).collect(), flag)
    }
    // build-table (dry runs: a case that is wrongly accepted computes nothing).
    for (flag, vals) in [
        ("--omega", &["NaN", "inf", "-inf", "0", "-1", "1e300"][..]),
        ("--mu", &["NaN", "inf", "0", "-0.5", "1e300", "1:2:99"][..]),
        ("--mu-r", &["NaN", "-inf", "-1", "1e300"][..]),
        ("--g", &["NaN", "inf", "0", "-1e-4", "1e300"][..]),
        ("--seeds", &["0", "-1", big, "256"][..]),
        ("--seed-base", &["-1", big][..]),
        ("--threads", &["0", "-1", big][..]),
    ] {
        for v in vals {
            cases.push(case(
                &["build-table", "--dry-run", flag, v, "--out", &o],
                flag,
            ));
        }
    }
    cases.push(case(
        &[
            "build-table",
            "--dry-run",
            "--seed-base",
            &max,
            "--seeds",
            "2",
            "--out",
            &o,
        ],
        "--seed-base",
    ));
    cases.push(case(
        &[
            "build-table",
            "--dry-run",
            "--omega",
            "1:2:18446744073709551615",
            "--out",
            &o,
        ],
        "omega",
    ));
    // simulate: what the host checks before the engine (finite numbers, g ≥ 0, cache).
    let sim = |flag: &str, v: &str| -> Vec<String> {
        [
            "simulate",
            "-q",
            "--bed",
            "spheres=200,width=0.06",
            "--bed-cache",
            &cache,
            "--out",
            &o,
            flag,
            v,
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    for (flag, vals) in [
        ("--mu", &["NaN", "inf", "-inf"][..]),
        ("--mu-r", &["NaN", "inf"][..]),
        ("--omega", &["NaN", "-inf"][..]),
        ("--g", &["NaN", "inf", "-1"][..]),
        ("--max-time", &["NaN", "inf"][..]),
        ("--seed", &["-1", big][..]),
    ] {
        for v in vals {
            cases.push((sim(flag, v), flag));
        }
    }
    // bench (before any bed is built).
    for v in ["0", "-1", big] {
        cases.push(case(
            &[
                "bench",
                "--bed",
                "spheres=200,width=0.06",
                "--bed-cache",
                &cache,
                "--steps",
                v,
            ],
            "--steps",
        ));
    }
    cases.push(case(
        &["bench", "--bed-cache", &cache, "--seed", big],
        "--seed",
    ));
    // plan.
    let plan = |flag: &str, v: &str| -> Vec<String> {
        [
            "plan",
            "--table",
            &table,
            "--mu",
            "0.5",
            "--g",
            "1e-4",
            "--distance",
            "1",
            flag,
            v,
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    for v in ["NaN", "inf", "0", "-1", "1e300", sub] {
        cases.push((plan("--omega-max", v), "--omega-max"));
        // The planner's physical inputs have the engine's ranges (DESIGN §2.8).
        for flag in ["--mu", "--g", "--mu-r"] {
            if flag == "--mu-r" && v == "0" {
                continue; // μ_r = 0 (smooth spheres) is in range
            }
            let mut args: Vec<String> = ["plan", "--table", &table, "--distance", "1"]
                .iter()
                .map(|s| s.to_string())
                .collect();
            for (f, ok) in [("--mu", "0.5"), ("--g", "1e-4"), ("--mu-r", "0.2")] {
                args.extend([f.to_string(), if f == flag { v } else { ok }.to_string()]);
            }
            cases.push((args, flag));
        }
    }
    for v in ["NaN", "inf", "0", "-1", "1e300"] {
        cases.push((plan("--escape-fraction", v), "--escape-fraction"));
    }
    // patch-study.
    for (flag, vals) in [
        ("--seeds", &["0", "-1", big][..]),
        ("--reference-seeds", &["0", "-1", big][..]),
    ] {
        for v in vals {
            cases.push(case(&["patch-study", flag, v, "--out", &o], flag));
        }
    }
    for (args, flag) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, &[flag]);
        assert!(!out.exists(), "{args:?} created {}", out.display());
        assert!(!beds.exists(), "{args:?} created {}", beds.display());
    }
}

/// Issue 20 item 5: every quantity has a physical range in core, and each path (flag,
/// scenario file, sweep file and axes, study file, bed string) refuses a value outside it
/// before any work, with one `error:` line naming the flag or key and the range. None of
/// these creates the output folder or a bed.
#[test]
fn absurd_values_are_refused_with_their_range_on_every_path() {
    let dir = tmp("absurd");
    let out = dir.join("out");
    let o = s(&out).to_string();
    let beds = dir.join("beds");
    let cache = s(&beds).to_string();
    let file = |name: &str, text: &str| -> String {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        s(&p).to_string()
    };
    let rest = file("rest.toml", "rest_time = 1e300\n");
    let scen_mu = file("scen_mu.toml", "mu = 0.0\n");
    let scen_time = file("scen_time.toml", "max_time = 61.0\nomega = 1000.0\n");
    let sweep_mu = file("sweep_mu.toml", "mu = [0.0, 0.5]\n");
    let sweep_omega = file("sweep_omega.toml", "omega = [5, 1000]\n");
    let sweep_g = file("sweep_g.toml", "g = \"1e-4:20:2\"\n");
    let sweep_eta = file("sweep_eta.toml", "rolling_damping = 1.5\n");
    let study_mu = file("study_mu.toml", "mu = \"0,0.5\"\n");
    // A bed that builds in seconds: on an engine without the ranges these cases run a
    // whole hop and succeed, which the test refuses.
    let bed = "spheres=200,width=0.08";
    let sim = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["simulate", "-q", "--bed-cache", &cache, "--out", &o]
            .iter()
            .map(|a| a.to_string())
            .collect();
        if !extra.contains(&"--bed") {
            v.extend(["--bed".to_string(), bed.to_string()]);
        }
        v.extend(extra.iter().map(|a| a.to_string()));
        v
    };
    let bt = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["build-table", "-q", "--out", &o]
            .iter()
            .map(|a| a.to_string())
            .collect();
        v.extend(extra.iter().map(|a| a.to_string()));
        v
    };
    let mu = "[0.01, 2]";
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (
            sim(&["--mu", "0"]),
            vec!["--mu", "sand friction μ", mu, "got 0"],
        ),
        (sim(&["--mu", "1e308"]), vec!["--mu", mu, "got 1e308"]),
        (sim(&["--mu", "4.9e-324"]), vec!["--mu", mu, "subnormal"]),
        (sim(&["--mu", "2.5"]), vec!["--mu", mu]),
        (
            sim(&["--max-time", "1e300", "--omega", "1e-3"]),
            vec![
                "--omega",
                "torquer speed |ω|",
                "[10, 10000] rad/s",
                "got 0.001",
            ],
        ),
        (
            sim(&["--max-time", "1e300"]),
            vec![
                "--max-time",
                "maximum simulated time",
                "(0, 60] s",
                "got 1e300",
            ],
        ),
        (sim(&["--max-time", "0"]), vec!["--max-time", "(0, 60] s"]),
        (
            sim(&["--omega", "-20000"]),
            vec!["--omega", "[10, 10000] rad/s"],
        ),
        (
            sim(&["--g", "0"]),
            vec!["--g", "gravity g", "[1e-6, 10] m/s²"],
        ),
        (sim(&["--g", "11"]), vec!["--g", "[1e-6, 10] m/s²"]),
        (
            sim(&["--mu-r", "1.5"]),
            vec!["--mu-r", "rolling friction μ_r", "[0, 1]"],
        ),
        (sim(&["--mu-r", "1e-320"]), vec!["--mu-r", "subnormal"]),
        (
            sim(&["--rolling-damping", "2"]),
            vec!["--rolling-damping", "[0, 1]"],
        ),
        (sim(&["--ground", "rigid", "--mu", "0"]), vec!["--mu", mu]),
        (
            sim(&["--scenario", &rest]),
            vec![
                "rest_time (scenario file)",
                "rest time",
                "[0, 1] s",
                "got 1e300",
            ],
        ),
        (
            sim(&["--scenario", &scen_mu]),
            vec!["mu (scenario file)", mu],
        ),
        (
            sim(&["--scenario", &scen_time]),
            vec!["max_time (scenario file)", "(0, 60] s", "got 61"],
        ),
        // One sphere in a 0.2 m box: the rover would rest on the floor and "hop".
        (
            sim(&["--bed", "spheres=1,width=0.2"]),
            vec!["--bed", "bed depth", "[3, ∞)"],
        ),
        (
            sim(&["--bed", "spheres=2000,width=0.16,coarse=20"]),
            vec!["--bed", "mean sphere radius", "[5e-5, 0.005] m"],
        ),
        (
            sim(&["--bed", "spheres=2000,width=2.5,coarse=3"]),
            vec!["--bed", "bed width W", "[0.02, 2] m"],
        ),
        // build-table: flags, sweep files, beds; dry runs and real runs alike.
        (bt(&["--dry-run", "--mu", "0"]), vec!["--mu", mu]),
        (
            bt(&["--dry-run", "--mu", "4.9e-324"]),
            vec!["--mu", "subnormal"],
        ),
        (
            bt(&["--dry-run", "--omega", "1e-3"]),
            vec!["--omega", "[10, 10000] rad/s"],
        ),
        (
            bt(&["--dry-run", "--g", "1e-7"]),
            vec!["--g", "[1e-6, 10] m/s²"],
        ),
        (
            bt(&["--dry-run", "--sweep", &sweep_mu]),
            vec!["mu (sweep file)", mu, "got 0"],
        ),
        (
            bt(&["--sweep", &sweep_mu]),
            vec!["mu (sweep file)", mu, "got 0"],
        ),
        (
            bt(&["--dry-run", "--sweep", &sweep_omega]),
            vec!["omega (sweep file)", "[10, 10000] rad/s", "got 5"],
        ),
        (
            bt(&["--sweep", &sweep_g]),
            vec!["g (sweep file)", "[1e-6, 10] m/s²", "got 20"],
        ),
        (
            bt(&["--dry-run", "--sweep", &sweep_eta]),
            vec!["rolling_damping (sweep file)", "[0, 1]"],
        ),
        (
            bt(&["--dry-run", "--bed", "spheres=1,width=0.2"]),
            vec!["bed spheres=1,width=0.2", "bed depth", "[3, ∞)"],
        ),
        (
            bt(&["--bed", "spheres=1,width=0.2"]),
            vec!["bed spheres=1,width=0.2", "bed depth", "[3, ∞)"],
        ),
        // The settled-bed commands, before settling.
        (
            ["bench", "--bed", bed, "--bed-cache", &cache, "--mu", "0"]
                .iter()
                .map(|a| a.to_string())
                .collect(),
            vec!["--mu", mu],
        ),
        (
            [
                "export-bed",
                "--bed",
                "spheres=1,width=0.2",
                "--bed-cache",
                &cache,
                "--out",
                &o,
            ]
            .iter()
            .map(|a| a.to_string())
            .collect(),
            vec!["--bed", "bed depth"],
        ),
        // patch-study: its study file's axes.
        (
            ["patch-study", "--study", &study_mu, "--out", &o]
                .iter()
                .map(|a| a.to_string())
                .collect(),
            vec!["mu (study file)", mu],
        ),
    ];
    for (args, needles) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, needles);
        assert!(!out.exists(), "{args:?} created {}", out.display());
        assert!(!beds.exists(), "{args:?} created {}", beds.display());
    }
    // Refused at once (within REFUSAL_LIMITS): no bed built, no hop run.
}

/// `kill -9` of `merge` or `pool-tables` at any moment leaves the output folder without
/// a table or with the whole, right one: never half a file, never the lock of a live
/// holder (the next run takes the dead one's over).
#[cfg(unix)]
#[test]
fn merge_and_pool_tables_killed_at_any_moment_leave_no_half_table() {
    let (a, b) = two_seed_tables("kill9");
    let pooled = tmp("kill9-pooled");
    let o = host_tools(&[
        "pool-tables",
        s(&a.join("table.bin")),
        s(&b.join("table.bin")),
        "--out",
        s(&pooled),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let pooled_table = read(&pooled.join("table.bin"));
    let merged_table = read(&a.join("table.bin"));
    for (i, delay_us) in [0u64, 300, 1000, 2000, 4000, 8000, 15000, 30000]
        .into_iter()
        .enumerate()
    {
        for (what, expect) in [("merge", &merged_table), ("pool-tables", &pooled_table)] {
            let out = tmp(&format!("kill9-{what}-{i}"));
            let args: Vec<String> = if what == "merge" {
                vec!["merge".into(), s(&a).into(), "--out".into(), s(&out).into()]
            } else {
                vec![
                    "pool-tables".into(),
                    s(&a.join("table.bin")).into(),
                    s(&b.join("table.bin")).into(),
                    "--out".into(),
                    s(&out).into(),
                ]
            };
            let mut child = Command::new(bin())
                .args(&args)
                .stderr(std::process::Stdio::null())
                .spawn()
                .unwrap();
            std::thread::sleep(Duration::from_micros(delay_us));
            let _ = child.kill();
            child.wait().unwrap();
            if out.join("table.bin").exists() {
                assert_eq!(
                    &read(&out.join("table.bin")),
                    expect,
                    "{what} {delay_us} µs"
                );
            }
            // Rerunning completes it.
            let o = host_tools(&args.iter().map(String::as_str).collect::<Vec<_>>());
            assert!(o.status.success(), "{what} {delay_us} µs: {}", stderr(&o));
            assert_eq!(&read(&out.join("table.bin")), expect);
            assert!(!out.join(host_tools::outfile::LOCK_FILE).exists());
        }
    }
}

/// Two `build-table`s into one folder at once: the second is refused with the first's
/// pid while the first runs. The first is held inside its sweep by the folder's journal
/// being a FIFO: having taken the lock, it blocks reading the journal until a writer
/// opens the FIFO, so it is certainly running when the second starts, on any machine.
#[cfg(unix)]
#[test]
fn concurrent_build_tables_into_one_folder_second_is_refused() {
    let out = tmp("concurrent").join("out");
    std::fs::create_dir_all(&out).unwrap();
    let journal = out.join(JOURNAL_FILE);
    let made = Command::new("mkfifo").arg(&journal).status().unwrap();
    assert!(made.success(), "mkfifo {}", journal.display());
    let mut args = crate::common::one_cell_table_args("spheres=200,width=0.08", s(&out));
    args.extend(["--threads", "1"]);
    let mut first = Command::new(bin())
        .args(&args)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let lock = out.join(host_tools::outfile::LOCK_FILE);
    let pid = first.id().to_string();
    // Only a guard against a hang: the first takes the lock within a second.
    let t = Instant::now();
    while std::fs::read_to_string(&lock)
        .ok()
        .as_deref()
        .map(str::trim)
        != Some(pid.as_str())
    {
        if let Some(status) = first.try_wait().unwrap() {
            let mut e = String::new();
            std::io::Read::read_to_string(&mut first.stderr.take().unwrap(), &mut e).unwrap();
            panic!("the first build-table ended ({status}) before it held the lock:\n{e}");
        }
        assert!(
            t.elapsed() < Duration::from_secs(300),
            "the first build-table did not take the lock"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    refused(&args, &["in use by process", &pid]);
    assert!(
        first.try_wait().unwrap().is_none(),
        "the first build-table stopped waiting on its journal"
    );
    first.kill().unwrap();
    first.wait().unwrap();
}

/// A rover that does not fit the bed is refused with the length actually compared: the
/// circle it sweeps when it turns (2 × ((a/2 − r_c)√2 + r_c) = 0.0699 m), not its side.
#[test]
fn rover_wider_than_bed_names_the_length_it_compares() {
    let dir = std::env::temp_dir().join("hopdem_rover_wider");
    refused(
        &[
            "simulate",
            "--bed",
            "spheres=200,width=0.06",
            "--mu",
            "0.5",
            "--omega",
            "1000",
            "--out",
            s(&dir),
        ],
        &[
            "sweeps a circle 0.0699 m across",
            "side 0.05 m",
            "bed (0.06 m)",
        ],
    );
}

/// `build-table` (and its `--dry-run`) refuses the beds `simulate` refuses, before any run
/// and without writing: too many spheres for the host's world, a domain of too many grid
/// cells, a bed narrower than the rover's swept circle (issue 20, item 1).
#[test]
fn build_table_refuses_the_beds_simulate_refuses() {
    let dir = std::env::temp_dir().join("hopdem_build_table_beds");
    let _ = std::fs::remove_dir_all(&dir);
    for (bed, says) in [
        (
            "spheres=1000000000,width=0.1",
            "1000000000 spheres, more than the 16384 the host's world holds",
        ),
        (
            "spheres=1000,width=1e6",
            "grid cells of 1.39e-3 m, more than the 65536 the host's world holds",
        ),
        ("spheres=2,width=0.06", "sweeps a circle 0.0699 m across"),
    ] {
        for cmd in [
            &["build-table", "--dry-run", "--bed", bed, "--out", s(&dir)][..],
            &["build-table", "--bed", bed, "--out", s(&dir)][..],
            &["simulate", "--bed", bed, "--out", s(&dir)][..],
        ] {
            refused(cmd, &[says]);
            assert!(!dir.exists(), "{cmd:?} wrote {}", dir.display());
        }
    }
}
