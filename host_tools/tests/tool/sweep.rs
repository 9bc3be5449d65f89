//! Sweep machinery against a synthetic evaluator: determinism, resume, shards, journal
//! damage. The tables must be bit-identical (`table.bin` and `table.csv` bytes).

use crate::common;

use common::{Synthetic, read, tiny_params, tmp};
use host_tools::sweep::journal::JOURNAL_FILE;
use host_tools::sweep::{RunOptions, Shard, SweepStatus, merge, run_sweep};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

fn opts(threads: usize) -> RunOptions {
    RunOptions {
        threads: Some(threads),
        ..Default::default()
    }
}

fn plain(name: &str) -> (Vec<u8>, Vec<u8>) {
    let dir = tmp(name);
    let ev = Synthetic::new();
    let r = run_sweep(&tiny_params(), &ev, &dir, &opts(2)).unwrap();
    assert_eq!(r.status, SweepStatus::Complete);
    assert_eq!(ev.calls(), 108);
    (read(&dir.join("table.bin")), read(&dir.join("table.csv")))
}

fn outputs(dir: &Path) -> (Vec<u8>, Vec<u8>) {
    (read(&dir.join("table.bin")), read(&dir.join("table.csv")))
}

#[test]
fn writes_all_outputs_with_parameters() {
    let dir = tmp("outputs");
    let ev = Synthetic::new();
    let r = run_sweep(&tiny_params(), &ev, &dir, &opts(2)).unwrap();
    let table = r.table.unwrap();
    assert_eq!(table.cells.len(), 36);
    // Low ω, high μ is stuck in the synthetic model: 2 failed cells, some mixed ones.
    let failed = table.cells.iter().filter(|c| !c.has_values()).count();
    let mixed = table
        .cells
        .iter()
        .filter(|c| c.has_values() && !c.is_valid())
        .count();
    assert_eq!(failed, 2);
    assert!(mixed >= 1, "{mixed}");
    assert_eq!(table.valid_cells(), 36 - failed - mixed);

    let csv = String::from_utf8(read(&dir.join("table.csv"))).unwrap();
    let mut lines = csv.lines();
    let comment = lines.next().unwrap();
    assert!(comment.starts_with("# hopdem table fnv1a64:"), "{comment}");
    assert!(comment.contains("omega_rad_s=[500,1000,2000]"), "{comment}");
    assert!(comment.contains("synthetic-test-evaluator"), "{comment}");
    assert_eq!(lines.next().unwrap(), host_tools::output::CSV_HEADER);
    assert_eq!(lines.clone().count(), 36);
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(first.len(), 11);
    assert_eq!(&first[..4], &["500", "0.1", "0.1", "0.00001"]);
    assert_eq!(first[10], "true");
    assert!(
        csv.lines().any(|l| l.ends_with(",,,,,,,false")),
        "an all-stuck cell has empty values"
    );

    let prov: serde_json::Value =
        serde_json::from_slice(&read(&dir.join("provenance.json"))).unwrap();
    for key in [
        "params_hash",
        "params",
        "evaluator",
        "engine",
        "git_describe",
        "date_utc",
        "not_valid_cells",
        "provenance",
        "aggregation_rule",
    ] {
        assert!(prov.get(key).is_some(), "provenance lacks {key}");
    }
    assert_eq!(prov["run"]["threads"], 2);
    assert!(prov["run"]["wall_time_s"].as_f64().unwrap() >= 0.0);
    assert_eq!(prov["params"]["seeds"], 3);
    let listed: Vec<&str> = prov["not_valid_cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["validity"].as_str().unwrap())
        .collect();
    assert_eq!(listed.len(), failed + mixed);
    assert!(
        listed.contains(&"stuck") && listed.contains(&"mixed"),
        "{listed:?}"
    );
    assert_eq!(prov["provenance"]["seeds_per_cell"], 3);
    assert_eq!(prov["engine"], "synthetic-test-evaluator 1");
    // The journal: header plus one line per run.
    let journal = String::from_utf8(read(&dir.join(JOURNAL_FILE))).unwrap();
    assert_eq!(journal.lines().count(), 1 + 108);
}

#[test]
fn one_and_two_threads_are_bit_identical() {
    let a = tmp("threads1");
    let b = tmp("threads2");
    run_sweep(&tiny_params(), &Synthetic::new(), &a, &opts(1)).unwrap();
    run_sweep(&tiny_params(), &Synthetic::new(), &b, &opts(2)).unwrap();
    assert_eq!(outputs(&a), outputs(&b));
}

#[test]
fn resume_after_run_limit_gives_the_same_table() {
    let reference = plain("limit-ref");
    let dir = tmp("limit");
    let ev = Synthetic::new();
    let o = RunOptions {
        max_runs: Some(40),
        ..opts(2)
    };
    let r = run_sweep(&tiny_params(), &ev, &dir, &o).unwrap();
    assert_eq!(r.status, SweepStatus::Incomplete { remaining: 68 });
    assert!(
        !dir.join("table.bin").exists(),
        "no table before the sweep is complete"
    );
    let r = run_sweep(&tiny_params(), &ev, &dir, &o).unwrap();
    assert_eq!(r.from_journal, 40);
    assert_eq!(r.status, SweepStatus::Incomplete { remaining: 28 });
    let r = run_sweep(&tiny_params(), &ev, &dir, &opts(1)).unwrap();
    assert_eq!((r.from_journal, r.computed), (80, 28));
    assert_eq!(r.status, SweepStatus::Complete);
    assert_eq!(ev.calls(), 108, "no run computed twice");
    assert_eq!(outputs(&dir), reference);
}

#[test]
fn resume_after_interrupt_gives_the_same_table() {
    let reference = plain("interrupt-ref");
    let dir = tmp("interrupt");
    let stop = Arc::new(AtomicBool::new(false));
    let mut ev = Synthetic::new();
    ev.stop_after = Some((17, stop.clone()));
    let o = RunOptions {
        stop: stop.clone(),
        ..opts(2)
    };
    let r = run_sweep(&tiny_params(), &ev, &dir, &o).unwrap();
    let SweepStatus::Incomplete { remaining } = r.status else {
        panic!("expected an interrupted sweep, got {:?}", r.status)
    };
    assert_eq!(remaining, 108 - r.computed);
    assert!(r.computed >= 17 && r.computed < 108);
    let r2 = run_sweep(&tiny_params(), &Synthetic::new(), &dir, &opts(2)).unwrap();
    assert_eq!(r2.from_journal, r.computed);
    assert_eq!(r2.status, SweepStatus::Complete);
    assert_eq!(outputs(&dir), reference);
}

#[test]
fn killed_mid_line_and_corrupted_lines_are_recomputed() {
    let reference = plain("corrupt-ref");
    let dir = tmp("corrupt");
    let o = RunOptions {
        max_runs: Some(30),
        ..opts(2)
    };
    run_sweep(&tiny_params(), &Synthetic::new(), &dir, &o).unwrap();
    let path = dir.join(JOURNAL_FILE);
    let text = String::from_utf8(read(&path)).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    // Damage two run lines in different ways, and leave a half-written line at the end.
    lines[3] = lines[3].replace("\"run\":", "\"rnu\":");
    let half = lines[7].len() / 2;
    lines[7].truncate(half);
    let mut damaged = lines.join("\n");
    damaged.push_str("\n{\"run\":5,\"spec\":{\"ru");
    std::fs::write(&path, damaged).unwrap();

    let ev = Synthetic::new();
    let r = run_sweep(&tiny_params(), &ev, &dir, &opts(2)).unwrap();
    assert_eq!(r.status, SweepStatus::Complete);
    assert_eq!(r.warnings.len(), 3, "{:#?}", r.warnings);
    assert!(r.warnings.iter().all(|w| w.contains("recomputed")));
    assert_eq!(r.from_journal, 28, "only the two damaged runs are lost");
    assert_eq!(ev.calls(), 108 - 28);
    assert_eq!(outputs(&dir), reference);
    // The journal is usable again: a rerun computes nothing more.
    let ev = Synthetic::new();
    let r = run_sweep(&tiny_params(), &ev, &dir, &opts(2)).unwrap();
    assert_eq!(ev.calls(), 0);
    assert_eq!(
        r.warnings.len(),
        3,
        "the damaged lines stay, and are reported again"
    );
    assert_eq!(outputs(&dir), reference);
}

#[test]
fn journal_for_other_parameters_is_refused() {
    let dir = tmp("other-params");
    let o = RunOptions {
        max_runs: Some(3),
        ..opts(1)
    };
    run_sweep(&tiny_params(), &Synthetic::new(), &dir, &o).unwrap();
    let mut p = tiny_params();
    p.seeds = 4;
    let e = run_sweep(&p, &Synthetic::new(), &dir, &o)
        .unwrap_err()
        .to_string();
    assert!(e.contains("different parameters"), "{e}");
    let shard = RunOptions {
        shard: Shard { k: 1, n: 2 },
        ..o
    };
    let e = run_sweep(&tiny_params(), &Synthetic::new(), &dir, &shard)
        .unwrap_err()
        .to_string();
    assert!(e.contains("is for shard 1/1"), "{e}");
}

#[test]
fn unreadable_journal_is_an_error() {
    let dir = tmp("unreadable");
    std::fs::create_dir_all(dir.join(JOURNAL_FILE)).unwrap();
    let e = run_sweep(&tiny_params(), &Synthetic::new(), &dir, &opts(1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("cannot read journal"), "{e}");

    let dir = tmp("bad-header");
    std::fs::write(dir.join(JOURNAL_FILE), "this is not json\n").unwrap();
    let e = run_sweep(&tiny_params(), &Synthetic::new(), &dir, &opts(1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("unreadable header"), "{e}");
}

#[test]
fn shards_merge_into_the_same_table() {
    let reference = plain("shard-ref");
    let n = 3;
    let mut dirs = Vec::new();
    let mut total = 0;
    for k in 1..=n {
        let dir = tmp(&format!("shard-{k}"));
        let o = RunOptions {
            shard: Shard { k, n },
            ..opts(2)
        };
        let r = run_sweep(&tiny_params(), &Synthetic::new(), &dir, &o).unwrap();
        assert_eq!(r.status, SweepStatus::ShardComplete);
        assert!(!dir.join("table.bin").exists());
        total += r.shard_runs;
        dirs.push(dir);
    }
    assert_eq!(total, 108);
    let out = tmp("merged");
    merge(&dirs, &out, vec![]).unwrap();
    assert_eq!(outputs(&out), reference);

    // Missing shard, twice the same shard, shards of another sweep: clear errors.
    let e = merge(&dirs[..2], &tmp("m2"), vec![])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("36 of 108 runs are missing") && e.contains("shards not given: 3/3"),
        "{e}"
    );
    let e = merge(&[dirs[0].clone(), dirs[0].clone()], &tmp("m3"), vec![])
        .unwrap_err()
        .to_string();
    assert!(e.contains("given twice"), "{e}");
    let other = tmp("other-sweep");
    let mut p = tiny_params();
    p.seed_base = 10;
    let o = RunOptions {
        shard: Shard { k: 3, n: 3 },
        ..opts(2)
    };
    run_sweep(&p, &Synthetic::new(), &other, &o).unwrap();
    let e = merge(
        &[dirs[0].clone(), dirs[1].clone(), other],
        &tmp("m4"),
        vec![],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("different sweep"), "{e}");
}

#[test]
fn interrupted_shard_resumes() {
    let reference = plain("shard-resume-ref");
    let mut dirs = Vec::new();
    for k in 1..=2 {
        let dir = tmp(&format!("shard-resume-{k}"));
        let o = RunOptions {
            shard: Shard { k, n: 2 },
            max_runs: Some(20),
            ..opts(2)
        };
        let r = run_sweep(&tiny_params(), &Synthetic::new(), &dir, &o).unwrap();
        assert!(matches!(r.status, SweepStatus::Incomplete { .. }));
        let e = merge(std::slice::from_ref(&dir), &tmp("early"), vec![])
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing"), "{e}");
        let o = RunOptions {
            shard: Shard { k, n: 2 },
            ..opts(1)
        };
        let r = run_sweep(&tiny_params(), &Synthetic::new(), &dir, &o).unwrap();
        assert_eq!(r.status, SweepStatus::ShardComplete);
        dirs.push(dir);
    }
    let out = tmp("shard-resume-merged");
    merge(&dirs, &out, vec![]).unwrap();
    assert_eq!(outputs(&out), reference);
}
