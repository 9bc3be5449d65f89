//! A run's no-hop reason on its way to the journal, the cell aggregate and the table:
//! side-wall and capacity runs, made from the hop's own `NoHop` values by the evaluator's
//! mapping (`evaluator::run_outcome`), keep their reason through a journal written, read
//! back on resume and merged from shards; `provenance.json` names it, and `table.bin`
//! holds the table's validity for it (`Validity::of_no_hop`).

use crate::common::{Synthetic, read, tiny_params, tmp};
use hop_core::error::{Capacity, CapacityError, StepError};
use hop_core::hop::{HopOutcome, NoHop};
use hop_core::table::Validity;
use host_tools::evaluator::run_outcome;
use host_tools::sweep::aggregate::CellValidity;
use host_tools::sweep::journal::JOURNAL_FILE;
use host_tools::sweep::run::Provenance;
use host_tools::sweep::{
    Evaluator, FailKind, NoHopReason, RunOptions, RunOutcome, RunSpec, Shard, SweepStatus, merge,
    run_sweep,
};
use std::path::Path;

/// The synthetic evaluator, except at ω = 500: on μ = 0.1 every seed meets a side wall,
/// on μ = 0.4 every seed runs out of contact pool, and on μ = 0.7 (μ_r = 0.1) two seeds
/// meet a wall and one runs out.
struct Walls(Synthetic);

fn side_wall() -> RunOutcome {
    run_outcome(&HopOutcome::NoHop(NoHop::SideWall), 2.0)
}

fn capacity() -> RunOutcome {
    let e = StepError::Capacity(CapacityError {
        what: Capacity::Contacts,
        limit: 400,
    });
    run_outcome(&HopOutcome::NoHop(NoHop::Numerical(e)), 2.0)
}

impl Evaluator for Walls {
    fn evaluate(&self, spec: &RunSpec) -> RunOutcome {
        match (spec.index[0], spec.index[1], spec.index[2]) {
            (0, 0, _) => side_wall(),
            (0, 1, _) => capacity(),
            (0, 2, 0) if spec.seed_index == 1 => capacity(),
            (0, 2, 0) => side_wall(),
            _ => self.0.evaluate(spec),
        }
    }
    fn provenance(&self) -> Provenance {
        self.0.provenance()
    }
    fn describe(&self) -> serde_json::Value {
        serde_json::json!({"engine": "synthetic-walls", "engine_version": "1"})
    }
}

fn opts() -> RunOptions {
    RunOptions {
        threads: Some(2),
        ..Default::default()
    }
}

const WALL: CellValidity = CellValidity::Failed(FailKind::NoHop(NoHopReason::SideWall));
const FULL: CellValidity = CellValidity::Failed(FailKind::NoHop(NoHopReason::Capacity));

/// `provenance.json`'s reason for each failed cell at ω = 500, by (μ, μ_r).
fn listed(dir: &Path) -> Vec<(f64, f64, String, u64)> {
    let prov: serde_json::Value =
        serde_json::from_slice(&read(&dir.join("provenance.json"))).unwrap();
    let mut v: Vec<(f64, f64, String, u64)> = prov["not_valid_cells"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["hops"] == 0 && c["omega_rad_s"] == 500.0)
        .map(|c| {
            (
                c["mu"].as_f64().unwrap(),
                c["mu_r"].as_f64().unwrap(),
                c["validity"].as_str().unwrap().to_string(),
                c["seeds"].as_u64().unwrap(),
            )
        })
        .collect();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v
}

#[test]
fn side_wall_and_capacity_keep_their_reason_from_run_to_table() {
    // The evaluator's mapping of the hop's reasons.
    let RunOutcome::Failed { kind, detail } = side_wall() else {
        panic!("a side wall is no hop")
    };
    assert_eq!(
        (kind, kind.name()),
        (FailKind::NoHop(NoHopReason::SideWall), "side_wall")
    );
    assert!(detail.contains("side wall"), "{detail}");
    let RunOutcome::Failed { kind, detail } = capacity() else {
        panic!("a capacity is no hop")
    };
    assert_eq!(
        (kind, kind.name()),
        (FailKind::NoHop(NoHopReason::Capacity), "capacity")
    );
    assert!(detail.contains("400"), "{detail}");

    // Interrupted after 40 runs and resumed: the reasons come back from the journal.
    let params = tiny_params();
    let ev = Walls(Synthetic::new());
    let dir = tmp("no-hop-resumed");
    let limited = RunOptions {
        max_runs: Some(40),
        ..opts()
    };
    let r = run_sweep(&params, &ev, &dir, &limited).unwrap();
    assert!(matches!(r.status, SweepStatus::Incomplete { .. }));
    let r = run_sweep(&params, &ev, &dir, &opts()).unwrap();
    assert_eq!((r.status, r.from_journal), (SweepStatus::Complete, 40));
    let journal = String::from_utf8(read(&dir.join(JOURNAL_FILE))).unwrap();
    assert!(journal.contains(r#""kind":"side_wall""#), "{journal}");
    assert!(journal.contains(r#""kind":"capacity""#), "{journal}");
    assert!(!journal.contains(r#""kind":"other""#), "{journal}");

    // The cell aggregate: every cell at ω = 500 on μ = 0.1 and 0.4, and the two-to-one
    // cell, keep their reason.
    let table = r.table.unwrap();
    for mu_r in 0..2 {
        assert_eq!(table.cell([0, 0, mu_r, 0]).validity, WALL);
        assert_eq!(table.cell([0, 1, mu_r, 1]).validity, FULL);
    }
    assert_eq!(table.cell([0, 2, 0, 0]).validity, WALL);
    assert_eq!(table.cell([0, 2, 0, 1]).validity, WALL);

    // provenance.json names them.
    let mut expected = Vec::new();
    for g in 0..2 {
        for (mu, mu_r) in [(0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1)] {
            let c = table.cell([0, mu, mu_r, g]);
            if c.hops == 0 {
                expected.push((
                    params.mu.values[mu],
                    params.mu_r.values[mu_r],
                    c.validity_name(),
                    3,
                ));
            }
        }
    }
    expected.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let names: Vec<&str> = expected.iter().map(|e| e.2.as_str()).collect();
    assert_eq!(names.iter().filter(|n| **n == "side_wall").count(), 6);
    assert_eq!(names.iter().filter(|n| **n == "capacity").count(), 4);
    assert_eq!(listed(&dir), expected);

    // table.bin: the table's validity for both (`Validity::of_no_hop`), no values.
    let (t, _) = host_tools::table_file::read_table(&dir.join("table.bin")).unwrap();
    for cell in [
        [0, 0, 0, 0],
        [0, 0, 1, 1],
        [0, 1, 0, 0],
        [0, 1, 1, 1],
        [0, 2, 0, 0],
    ] {
        let c = t.cell(cell);
        assert_eq!(
            (c.validity, c.seeds_used, c.theta_deg),
            (Validity::NumericalFailure, 0, 0.0),
            "{cell:?}"
        );
        let CellValidity::Failed(kind) = table.cell(cell).validity else {
            panic!("{cell:?} failed")
        };
        assert_eq!(Validity::of_no_hop(kind.reason()), c.validity);
    }

    // The same sweep uninterrupted, and merged from two shards, gives the same files.
    let whole = tmp("no-hop-whole");
    run_sweep(&params, &Walls(Synthetic::new()), &whole, &opts()).unwrap();
    let mut shards = Vec::new();
    for k in 1..=2 {
        let d = tmp(&format!("no-hop-shard-{k}"));
        let o = RunOptions {
            shard: Shard { k, n: 2 },
            ..opts()
        };
        run_sweep(&params, &Walls(Synthetic::new()), &d, &o).unwrap();
        shards.push(d);
    }
    let merged = tmp("no-hop-merged");
    merge(&shards, &merged, vec![]).unwrap();
    for d in [&whole, &merged] {
        for f in ["table.bin", "table.csv"] {
            assert_eq!(read(&d.join(f)), read(&dir.join(f)), "{} {f}", d.display());
        }
        assert_eq!(listed(d), expected, "{}", d.display());
    }
}

/// Real DEM runs: on a 0.08 m bed of coarse spheres the rover strikes a side wall before
/// release (`side_wall`); the same bed with a target world of one contact entry per
/// sphere cannot hold the hop's contacts (`capacity`). `build-table` writes the reason
/// into the journal and `provenance.json`, the table's validity into `table.bin`, and
/// `inspect` shows the cell as having no result.
#[test]
fn a_real_side_wall_and_capacity_run_keep_their_reason() {
    use std::process::Command;
    let dir = tmp("no-hop-dem");
    for (bed, reason, detail) in [
        (
            "spheres=300,width=0.08,coarse=2",
            "side_wall",
            "struck a side wall",
        ),
        (
            "spheres=300,width=0.08,coarse=2,slots=1",
            "capacity",
            "the target world holds 300 (1 per sphere)",
        ),
    ] {
        let out = dir.join(reason);
        let args = crate::common::one_cell_table_args(bed, out.to_str().unwrap());
        let o = Command::new(crate::common::bin())
            .args(args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let journal = String::from_utf8(read(&out.join(JOURNAL_FILE))).unwrap();
        let run = journal.lines().nth(1).unwrap();
        assert!(
            run.contains(&format!(r#""kind":"{reason}""#)) && run.contains(detail),
            "{run}"
        );
        let prov: serde_json::Value =
            serde_json::from_slice(&read(&out.join("provenance.json"))).unwrap();
        assert_eq!(prov["not_valid_cells"][0]["validity"], reason, "{prov}");
        let (t, _) = host_tools::table_file::read_table(&out.join("table.bin")).unwrap();
        assert_eq!(t.cells[0].validity, Validity::NumericalFailure);
        // Read back as a sweep table (what `pool-tables` pools), the cell has its exact
        // reason from provenance.json; without that entry, the table's `numerical`.
        let back = host_tools::seed_pool::read_sweep_table(&out.join("table.bin")).unwrap();
        assert_eq!(back.cells[0].validity_name(), reason);
        let bare = dir.join(format!("{reason}-bare"));
        std::fs::create_dir_all(&bare).unwrap();
        std::fs::copy(out.join("table.bin"), bare.join("table.bin")).unwrap();
        let mut stripped = prov.clone();
        stripped["not_valid_cells"] = serde_json::json!([]);
        std::fs::write(
            bare.join("provenance.json"),
            serde_json::to_vec(&stripped).unwrap(),
        )
        .unwrap();
        let back = host_tools::seed_pool::read_sweep_table(&bare.join("table.bin")).unwrap();
        assert_eq!(back.cells[0].validity_name(), "numerical");
        let o = Command::new(crate::common::bin())
            .args(["inspect", out.join("table.bin").to_str().unwrap()])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            text.contains("1 no result") && text.contains("[no result]"),
            "{text}"
        );
    }
}
