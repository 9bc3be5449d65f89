//! `host-tools patch-study` end to end on two tiny coarse beds and a one-cell grid: a
//! candidate equal to the reference compares to exactly zero error, a different one does
//! not, the files are written, a rerun takes everything from the journals, bad beds are
//! refused before any computing; a finished table can stand in for the reference, and
//! candidate runs can come from other sweep folders.

use std::path::Path;
use std::process::Command;

fn host_tools() -> Command {
    Command::new(env!("CARGO_BIN_EXE_host-tools"))
}

const REFERENCE: &str = "spheres=200,width=0.15,coarse=3";
const OTHER: &str = "spheres=150,width=0.15,coarse=3.5";

fn study(out: &Path, extra: &[&str]) -> std::process::Output {
    let file = out.with_extension("toml");
    std::fs::write(&file, "omega = \"1000\"\nmu = \"0.5\"\nseeds = 2\n").unwrap();
    let mut c = host_tools();
    c.args([
        "patch-study",
        "-q",
        "--threads",
        "1",
        "--reference",
        REFERENCE,
    ])
    .args(["--candidate", REFERENCE, "--candidate", OTHER])
    .arg("--study")
    .arg(&file)
    .arg("--out")
    .arg(out)
    .args(extra);
    c.output().unwrap()
}

#[test]
fn study_compares_candidates_with_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("study");
    let o = study(&out, &[]);
    let log = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{log}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    let c = json["candidates"].as_array().unwrap();
    assert_eq!(c.len(), 2, "{json:#}");
    // The reference against itself: the same runs, so exactly zero.
    assert_eq!(c[0]["bed"], REFERENCE);
    assert_eq!(c[0]["max_abs_dtheta_deg"].as_f64().unwrap(), 0.0);
    assert_eq!(c[0]["max_abs_dspeed_rel"].as_f64().unwrap(), 0.0);
    assert_eq!(c[0]["agrees"], true);
    assert_eq!(c[0]["fits"], true);
    assert_eq!(c[0]["valid_cells"], 1);
    // A different bed gives a different hop.
    assert_eq!(c[1]["bed"], OTHER);
    let cell = &c[1]["cells"][0];
    let dtheta = cell["dtheta_deg"].as_f64().unwrap();
    let dv = cell["dspeed_rel"].as_f64().unwrap();
    assert!(dtheta != 0.0 || dv != 0.0, "{cell:#}");
    let t = cell["theta_deg"].as_f64().unwrap() - cell["theta_ref_deg"].as_f64().unwrap();
    assert!((t - dtheta).abs() < 1e-9);
    // The standard error of Δθ from both beds' scatter over their 2 seeds.
    let f = |k: &str| cell[k].as_f64().unwrap();
    let se = ((f("theta_spread_deg").powi(2) + f("theta_ref_spread_deg").powi(2)) / 2.0).sqrt();
    assert!(
        se > 0.0 && (f("dtheta_se_deg") - se).abs() < 1e-9,
        "{cell:#}"
    );
    // The smaller world of the two that agree is chosen.
    let expect_chosen = if c[1]["agrees"] == true {
        OTHER
    } else {
        REFERENCE
    };
    assert_eq!(json["chosen"], expect_chosen);
    let md = std::fs::read_to_string(out.join("study.md")).unwrap();
    assert!(md.contains(&format!("`{OTHER}`")), "{md}");
    // The chosen candidate's cells, a Markdown table from the line's start.
    assert!(md.contains("\n| ω rad/s | μ |"), "{md}");
    assert!(md.contains("\n| 1000 | 0.5 |"), "{md}");
    let csv = std::fs::read_to_string(out.join("study.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    let png = std::fs::metadata(out.join("patch_study.png")).unwrap();
    assert!(png.len() > 10_000);
    assert!(out.join("patch_study.svg").exists());

    // A rerun computes nothing and reports the same cells.
    let again = study(&out, &["--report-only"]);
    assert!(again.status.success());
    assert_eq!(std::fs::read_to_string(out.join("study.csv")).unwrap(), csv);

    // A one-seed study takes seed 0 from the two-seed journals (runs matched by cell and
    // seed) without computing anything.
    let one = study(&out, &["--report-only", "--seeds", "1"]);
    assert!(
        one.status.success(),
        "{}",
        String::from_utf8_lossy(&one.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    let journal =
        std::fs::read_to_string(out.join(folder(REFERENCE)).join("journal.jsonl")).unwrap();
    let seed0: serde_json::Value = journal
        .lines()
        .skip(1)
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .find(|v| v["run"] == 0)
        .unwrap();
    let theta0 = seed0["result"]["hop"]["theta_rad"]
        .as_f64()
        .unwrap()
        .to_degrees();
    let got = json["candidates"][0]["cells"][0]["theta_ref_deg"]
        .as_f64()
        .unwrap();
    assert!((got - theta0).abs() < 1e-9, "{got} vs seed 0 {theta0}");

    candidates_of_the_study_file_can_have_their_own_seeds(&out, theta0);
    a_target_world_with_one_pool_entry_per_sphere_runs_the_same_hop(&out);
    a_finished_table_serves_as_the_reference(dir.path(), &out);
    tables_of_joining_seeds_pool_into_one_reference(dir.path(), &out);
}

/// A study file's candidate `{ bed = "…", seeds = N }` is compared over its own N seeds
/// (here seed 0 of the two-seed runs, so exactly seed 0's θ), the others over the study's
/// `seeds`; each row and the report say how many. A bed named twice, or 0 seeds, is refused.
fn candidates_of_the_study_file_can_have_their_own_seeds(out: &Path, theta0: f64) {
    let run = |toml: &str| {
        let file = out.with_extension("own_seeds.toml");
        std::fs::write(&file, toml).unwrap();
        host_tools()
            .args([
                "patch-study",
                "-q",
                "--report-only",
                "--reference",
                REFERENCE,
            ])
            .arg("--study")
            .arg(&file)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap()
    };
    let grid = "omega = \"1000\"\nmu = \"0.5\"\nseeds = 2\n";
    let o = run(&format!(
        "{grid}candidates = [{{ bed = \"{REFERENCE}\", seeds = 1 }}, \"{OTHER}\"]\n"
    ));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    let c = &json["candidates"];
    assert_eq!(
        (c[0]["seeds"].as_u64(), c[1]["seeds"].as_u64()),
        (Some(1), Some(2))
    );
    let theta = c[0]["cells"][0]["theta_deg"].as_f64().unwrap();
    assert!((theta - theta0).abs() < 1e-9, "{theta} vs seed 0 {theta0}");
    // One seed has no scatter; the other candidate keeps its two seeds' scatter.
    assert_eq!(c[0]["cells"][0]["theta_spread_deg"].as_f64(), Some(0.0));
    assert!(c[1]["cells"][0]["theta_spread_deg"].as_f64().unwrap() > 0.0);
    let md = std::fs::read_to_string(out.join("study.md")).unwrap();
    assert!(
        md.contains("seeds per cell as in the `seeds` column"),
        "{md}"
    );
    assert!(md.contains("| world KiB | seeds |"), "{md}");
    for (toml, why) in [
        (
            format!("{grid}candidates = [\"{OTHER}\", {{ bed = \"{OTHER}\", seeds = 1 }}]\n"),
            "named twice",
        ),
        (
            format!("{grid}candidates = [{{ bed = \"{OTHER}\", seeds = 0 }}]\n"),
            "at least 1",
        ),
    ] {
        let o = run(&toml);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && e.contains(why), "{e}");
    }
}

/// `slots=K`: the reference bed, held by a target world whose contact pool has one entry
/// per sphere, costs 7 × 10 B less per sphere; its hop holds fewer contacts than that
/// (≈ 1 per sphere at the peak), so it runs, and exactly as with 8: the pool's size does
/// not touch the physics. (A hop that outgrows the target's pool fails as a capacity
/// error: `evaluator::pool_overflow`, unit-tested.)
fn a_target_world_with_one_pool_entry_per_sphere_runs_the_same_hop(out: &Path) {
    let one_slot = format!("{REFERENCE},slots=1");
    let o = study(out, &["--seeds", "1", "--candidate", &one_slot]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    let c = json["candidates"].as_array().unwrap();
    let full = c.iter().find(|c| c["bed"] == REFERENCE).unwrap();
    let lean = c.iter().find(|c| c["bed"] == one_slot.as_str()).unwrap();
    assert_eq!(lean["footprint"]["pool_per_sphere"], 1);
    assert_eq!(full["footprint"]["pool_per_sphere"], 8);
    let bytes = |c: &serde_json::Value| c["footprint"]["target_world_bytes"].as_u64().unwrap();
    assert_eq!(bytes(full) - bytes(lean), 200 * 7 * 10);
    assert_eq!(lean["valid_cells"], 1, "{lean:#}");
    for k in ["theta_deg", "speed_m_s"] {
        assert_eq!(lean["cells"][0][k], full["cells"][0][k], "{k}");
    }
}

/// `--reference-table`, on the finished study in `out` (by
/// `study_compares_candidates_with_the_reference`, which calls this to reuse its runs).
fn a_finished_table_serves_as_the_reference(dir: &Path, out: &Path) {
    let o = study(out, &["--report-only"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let from_runs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    let table = out.join(folder(REFERENCE)).join("table.bin");
    assert!(table.exists());

    // The reference's own table, read instead of its runs, in a fresh folder: the same
    // comparison up to the table's f32 rounding. (The candidate of the reference's bed
    // takes its runs from `out`; `OTHER` is computed again.)
    let out2 = dir.join("from_table");
    let runs = out.join(folder(REFERENCE));
    let o = study(
        &out2,
        &[
            "--reference-table",
            table.to_str().unwrap(),
            "--candidate-from",
            runs.to_str().unwrap(),
        ],
    );
    let log = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{log}");
    let from_table: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out2.join("study.json")).unwrap()).unwrap();
    for (a, b) in [("theta_ref_deg", 1e-4), ("speed_ref_m_s", 1e-7)] {
        for k in 0..2 {
            let x = from_runs["candidates"][k]["cells"][0][a].as_f64().unwrap();
            let y = from_table["candidates"][k]["cells"][0][a].as_f64().unwrap();
            assert!((x - y).abs() <= b * x.abs().max(1.0), "{a}: {x} vs {y}");
        }
    }

    // A table of another grid, or made for another bed, is refused before computing.
    let out3 = dir.join("refused");
    let other_grid = dir.join("other_grid.toml");
    std::fs::write(&other_grid, "omega = \"1000\"\nmu = \"0.3\"\nseeds = 2\n").unwrap();
    for (reference, file, why) in [
        (REFERENCE, &other_grid, "its grid is not the study's"),
        (OTHER, &out.with_extension("toml"), "another scenario"),
    ] {
        let o = host_tools()
            .args(["patch-study", "-q", "--reference", reference])
            .args(["--candidate", REFERENCE, "--reference-table"])
            .arg(&table)
            .arg("--study")
            .arg(file)
            .arg("--out")
            .arg(&out3)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && e.contains(why), "{reference}: {e}");
        assert!(!out3.exists(), "{reference}: computed something");
    }
}

/// Two one-seed tables of the reference bed (`build-table --seed-base 0` and `1`), given
/// as two `--reference-table`s, pool into the two-seed reference of the runs in `out`:
/// the same means and seed spread up to f32 rounding. Overlapping seeds are refused.
fn tables_of_joining_seeds_pool_into_one_reference(dir: &Path, out: &Path) {
    let o = study(out, &["--report-only"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let from_runs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    let one_seed_table = |base: &str| {
        let folder = dir.join(format!("seed{base}"));
        // The study's settled beds, so that only the hop is computed again.
        std::fs::create_dir_all(folder.join("beds")).unwrap();
        for f in std::fs::read_dir(out.join("beds")).unwrap() {
            let f = f.unwrap().path();
            std::fs::copy(&f, folder.join("beds").join(f.file_name().unwrap())).unwrap();
        }
        let o = host_tools()
            .args(["build-table", "-q", "--threads", "1", "--bed", REFERENCE])
            .args(["--omega", "1000", "--mu", "0.5", "--seeds", "1"])
            .args(["--seed-base", base, "--out"])
            .arg(&folder)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        folder.join("table.bin")
    };
    let (t0, t1) = (one_seed_table("0"), one_seed_table("1"));
    candidate_runs_come_from_other_folders(dir, out, &from_runs, [&t0, &t1]);
    let out2 = dir.join("pooled");
    // Given in either order.
    let o = study(
        &out2,
        &[
            "--reference-table",
            t1.to_str().unwrap(),
            "--reference-table",
            t0.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let pooled: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out2.join("study.json")).unwrap()).unwrap();
    for (a, tol) in [("theta_ref_deg", 1e-4), ("speed_ref_m_s", 1e-6)] {
        for k in 0..2 {
            let x = from_runs["candidates"][k]["cells"][0][a].as_f64().unwrap();
            let y = pooled["candidates"][k]["cells"][0][a].as_f64().unwrap();
            assert!((x - y).abs() <= tol * x.abs().max(1.0), "{a}: {x} vs {y}");
        }
    }
    let spread = |j: &serde_json::Value| {
        j["reference"]["theta_seed_spread_deg_mean"]
            .as_f64()
            .unwrap()
    };
    assert!(spread(&from_runs) > 0.0);
    assert!((spread(&from_runs) - spread(&pooled)).abs() < 1e-4 * spread(&from_runs).max(1.0));
    assert_eq!(pooled["reference"]["tables"].as_array().unwrap().len(), 2);
    assert!(
        pooled["grid"]
            .as_str()
            .unwrap()
            .contains("seeds=2 seed_base=0")
    );

    pool_tables_writes_the_table_of_all_seeds(dir, out, &pooled, [&t0, &t1]);

    // The same seed twice is refused.
    let o = study(
        &dir.join("overlap"),
        &[
            "--reference-table",
            t0.to_str().unwrap(),
            "--reference-table",
            t0.to_str().unwrap(),
        ],
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("joining seed ranges"),
        "{e}"
    );
}

/// `--candidate-from`: the two one-seed `build-table` folders of the reference bed serve
/// it as a two-seed candidate in a fresh study folder, computing nothing: the same f64
/// runs, so exactly the values of the study in `out`. A folder of a bed that is not a
/// candidate, or one without a journal, is refused.
fn candidate_runs_come_from_other_folders(
    dir: &Path,
    out: &Path,
    from_runs: &serde_json::Value,
    tables: [&Path; 2],
) {
    let folders = tables.map(|t| t.parent().unwrap().to_str().unwrap().to_string());
    let out2 = dir.join("candidate_from");
    let mut args = vec!["--report-only"];
    for (t, f) in tables.iter().zip(&folders) {
        args.extend(["--reference-table", t.to_str().unwrap()]);
        args.extend(["--candidate-from", f.as_str()]);
    }
    let o = study(&out2, &args);
    let log = String::from_utf8_lossy(&o.stderr);
    // `OTHER` has no runs there: reported as incomplete (exit 3), the rest compared.
    assert_eq!(o.status.code(), Some(3), "{log}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out2.join("study.json")).unwrap()).unwrap();
    assert_eq!(json["incomplete"][0], OTHER, "{json:#}");
    assert_eq!(json["candidate_seeds"], 2);
    assert_eq!(json["candidate_from"].as_array().unwrap().len(), 2);
    let c = &json["candidates"][0];
    assert_eq!(c["bed"], REFERENCE);
    for k in ["theta_deg", "speed_m_s", "theta_spread_deg"] {
        assert_eq!(
            c["cells"][0][k], from_runs["candidates"][0]["cells"][0][k],
            "{k}: {c:#}"
        );
    }
    let md = std::fs::read_to_string(out2.join("study.md")).unwrap();
    assert!(
        md.contains("Candidates: 2 seeds per cell (seeds 0–1). Candidate runs also read from"),
        "{md}"
    );
    assert!(!out2.join(folder(REFERENCE)).exists(), "computed something");

    for (from, why) in [
        (
            out.join(folder(&format!("{REFERENCE},slots=1"))),
            "which is not a candidate",
        ),
        (dir.join("no_such_folder"), "no sweep journal"),
    ] {
        let o = study(
            &dir.join("refused_from"),
            &["--candidate-from", from.to_str().unwrap()],
        );
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && e.contains(why), "{e}");
        assert!(!dir.join("refused_from").exists(), "computed something");
    }
}

/// The study's folder of a bed (`host_tools::study::runs::folder_name`).
fn folder(bed: &str) -> String {
    bed.replace('=', "").replace(',', "_")
}

/// `host-tools pool-tables` of the two one-seed tables writes the table of both seeds: the
/// values of the two-seed sweep in `out` up to f32 rounding, `provenance.json` naming seeds
/// 0–1 and its sources; as the one `--reference-table` it gives the comparison of the two
/// tables pooled by patch-study (`pooled`). Overlapping seeds are refused.
fn pool_tables_writes_the_table_of_all_seeds(
    dir: &Path,
    out: &Path,
    pooled: &serde_json::Value,
    tables: [&Path; 2],
) {
    let pooled_dir = dir.join("pool_tables");
    let o = host_tools()
        .args(["pool-tables", tables[1].to_str().unwrap()])
        .arg(tables[0])
        .arg("--out")
        .arg(&pooled_dir)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{log}");
    assert!(log.contains("seeds 0–1 (2 per cell)"), "{log}");
    let rows = |p: &Path| -> Vec<Vec<f64>> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .map(|l| {
                l.split(',')
                    .take(10)
                    .map(|v| v.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect()
    };
    let (got, want) = (
        rows(&pooled_dir.join("table.csv")),
        rows(&out.join(folder(REFERENCE)).join("table.csv")),
    );
    assert_eq!(got.len(), 1);
    // θ, v, v_x, v_y and the θ and v spreads (columns 4–9) within f32 rounding.
    for k in 4..10 {
        let (x, y) = (got[0][k], want[0][k]);
        assert!(
            (x - y).abs() <= 1e-5 * y.abs().max(1e-3),
            "column {k}: {x} vs {y}"
        );
    }
    let prov: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(pooled_dir.join("provenance.json")).unwrap())
            .unwrap();
    assert_eq!(prov["params"]["seeds"], 2, "{prov:#}");
    assert_eq!(prov["params"]["seed_base"], 0);
    assert_eq!(prov["run"]["produced_by"], "pool-tables", "{prov:#}");
    assert_eq!(prov["run"]["merged_from"].as_array().unwrap().len(), 2);

    let table = pooled_dir.join("table.bin");
    let runs = [REFERENCE, OTHER].map(|b| out.join(folder(b)).to_str().unwrap().to_string());
    let o = study(
        &dir.join("from_pooled_table"),
        &[
            "--report-only",
            "--reference-table",
            table.to_str().unwrap(),
            "--candidate-from",
            &runs[0],
            "--candidate-from",
            &runs[1],
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let one: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("from_pooled_table/study.json")).unwrap(),
    )
    .unwrap();
    for a in ["theta_ref_deg", "speed_ref_m_s", "theta_ref_spread_deg"] {
        let x = pooled["candidates"][0]["cells"][0][a].as_f64().unwrap();
        let y = one["candidates"][0]["cells"][0][a].as_f64().unwrap();
        assert!((x - y).abs() <= 1e-5 * x.abs().max(1e-3), "{a}: {x} vs {y}");
    }

    let o = host_tools()
        .args(["pool-tables", tables[0].to_str().unwrap()])
        .arg(tables[0])
        .arg("--out")
        .arg(dir.join("pool_overlap"))
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("joining seed ranges"),
        "{e}"
    );
    assert!(!dir.join("pool_overlap").exists());
}

#[test]
fn bad_beds_are_refused_before_computing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bad");
    for (bed, why) in [
        ("spheres=10,depth=3", "unknown key `depth`"),
        // Too narrow for the lattice.
        ("spheres=10,width=0.001", "bed spheres=10,width=0.001"),
    ] {
        let o = host_tools()
            .args(["patch-study", "-q", "--candidate", bed])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(!o.status.success(), "{bed}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(why), "{bed}: {e}");
        assert!(!out.exists(), "{bed}: computed something");
    }
}
