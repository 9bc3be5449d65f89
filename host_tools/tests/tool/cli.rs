//! The `host-tools` binary: argument errors, inspect, plot, table damage.

use crate::common;

use common::{Synthetic, bin, read, tiny_params, tmp};
use host_tools::sweep::{RunOptions, run_sweep};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn host_tools(args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .output()
        .expect("run host-tools")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn table(name: &str) -> PathBuf {
    let dir = tmp(name);
    run_sweep(
        &tiny_params(),
        &Synthetic::new(),
        &dir,
        &RunOptions::default(),
    )
    .unwrap();
    dir.join("table.bin")
}

#[track_caller]
fn fails_with(args: &[&str], needle: &str) {
    let o = host_tools(args);
    assert!(!o.status.success(), "{args:?} should fail");
    let e = stderr(&o);
    assert!(e.contains(needle), "{args:?}: expected `{needle}` in:\n{e}");
}

#[test]
fn bad_sweep_arguments_are_clear_errors() {
    let out = tmp("cli-bad");
    let o = out.to_str().unwrap();
    fails_with(&["build-table", "--mu", "", "--out", o], "mu axis is empty");
    fails_with(
        &["build-table", "--mu", "0.5,0.3", "--out", o],
        "mu axis is not sorted: 0.5 is followed by 0.3",
    );
    fails_with(
        &["build-table", "--omega", "500,500", "--out", o],
        "omega axis has the duplicate value 500",
    );
    fails_with(
        &["build-table", "--omega", "500:100:3", "--out", o],
        "bad range `500:100:3`",
    );
    fails_with(&["build-table", "--g", "-1e-4", "--out", o], "out of range");
    fails_with(
        &["build-table", "--preset", "huge", "--out", o],
        "unknown preset `huge` (known: quick, paper)",
    );
    fails_with(
        &["build-table", "--seeds", "0", "--out", o],
        "--seeds must be at least 1",
    );
    fails_with(
        &["build-table", "--shard", "3/2", "--out", o],
        "bad shard `3/2`",
    );
    fails_with(
        &["build-table", "--sweep", "/nonexistent/x.toml", "--out", o],
        "cannot read sweep file",
    );
    let bad = out.join("bad.toml");
    std::fs::write(&bad, "omega = [1000, 500]\n").unwrap();
    fails_with(
        &["build-table", "--sweep", bad.to_str().unwrap(), "--out", o],
        "omega axis is not sorted",
    );
    std::fs::write(&bad, "omeg = [500]\n").unwrap();
    fails_with(
        &["build-table", "--sweep", bad.to_str().unwrap(), "--out", o],
        "unknown field `omeg`",
    );
}

#[test]
fn dry_run_and_sweep_file() {
    let out = tmp("cli-dry");
    let file = out.join("sweep.toml");
    std::fs::write(
        &file,
        "preset = 'paper'\nomega = '500:2000:4'\nmu = [0.1, 0.4]\nseeds = 2\n",
    )
    .unwrap();
    let o = host_tools(&[
        "build-table",
        "--sweep",
        file.to_str().unwrap(),
        "--mu-r",
        "0.2",
        "--dry-run",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains(
            "preset=paper bed=paper omega_rad_s=[500,1000,1500,2000] mu=[0.1,0.4] mu_r=[0.2]"
        ),
        "{e}"
    );
    assert!(e.contains("16 cells × 2 seeds = 32 runs"), "{e}");
    // Quick default.
    let o = host_tools(&["build-table", "--dry-run", "--shard", "2/3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("preset=quick bed=graded"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn inspect_shows_the_table() {
    let t = table("cli-inspect");
    let o = host_tools(&["inspect", t.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    for needle in [
        "CRC-32",
        " ok",
        "hop-core table `HOPT` v1",
        "2 stuck",
        "mixed",
        "3 seeds per cell",
        "16081 spheres",
        "synthetic-test-evaluator",
        "omega    3 ×",
        "36 (",
        "μ_r = 0.1, g = 0.00001",
        "[stuck]",
    ] {
        assert!(s.contains(needle), "`{needle}` missing in:\n{s}");
    }
}

fn damaged(t: &Path, name: &str, f: impl FnOnce(&mut Vec<u8>)) -> PathBuf {
    let mut b = read(t);
    f(&mut b);
    let p = t.with_file_name(name);
    std::fs::write(&p, b).unwrap();
    p
}

#[test]
fn inspect_rejects_bad_tables_in_one_line() {
    let t = table("cli-bad-table");
    let cases = [
        (
            damaged(&t, "flip.bin", |b| {
                let i = b.len() / 2;
                b[i] ^= 0x10
            }),
            "CRC mismatch",
        ),
        (
            damaged(&t, "trunc.bin", |b| b.truncate(b.len() - 5)),
            "table truncated",
        ),
        (
            damaged(&t, "magic.bin", |b| b[0] = b'X'),
            "not a hopdem table",
        ),
        (
            damaged(&t, "version.bin", |b| b[4] = 99),
            "table format version 99 is not supported",
        ),
        (damaged(&t, "empty.bin", Vec::clear), "table truncated"),
        (t.with_file_name("missing.bin"), "cannot read table"),
    ];
    for (path, needle) in cases {
        let o = host_tools(&["inspect", path.to_str().unwrap()]);
        assert!(!o.status.success());
        let e = stderr(&o);
        assert_eq!(e.trim_end().lines().count(), 1, "one line: {e}");
        assert!(e.contains(needle), "`{needle}` missing in: {e}");
    }
}

#[test]
fn plot_writes_png_and_svg() {
    let t = table("cli-plot");
    let out = t.with_file_name("plots");
    let o = host_tools(&["plot", t.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for stem in [
        "theta_vs_mu",
        "speed_vs_mu",
        "vxvy_vs_mu",
        "sand_vs_rigid",
        "theta_vs_mu_r",
        "theta_vs_g",
    ] {
        let png = read(&out.join(format!("{stem}.png")));
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
        let svg = String::from_utf8(read(&out.join(format!("{stem}.svg")))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("<text"), "{stem}.svg");
        assert!(
            svg.contains("synthetic-test-evaluator 1 · scenario"),
            "{stem}.svg has the provenance caption"
        );
    }
}

#[test]
fn plot_draws_only_what_the_axes_support() {
    let dir = tmp("cli-plot-1d");
    let mut p = tiny_params();
    p.mu_r = host_tools::sweep::Axis::parse(host_tools::sweep::AxisKind::MuR, "0.2").unwrap();
    p.g = host_tools::sweep::Axis::parse(host_tools::sweep::AxisKind::G, "1e-4").unwrap();
    run_sweep(&p, &Synthetic::new(), &dir, &RunOptions::default()).unwrap();
    let out = dir.join("plots");
    let o = host_tools(&[
        "plot",
        dir.join("table.bin").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("theta_vs_mu.png").exists());
    assert!(!out.join("theta_vs_g.png").exists());
    assert!(!out.join("theta_vs_mu_r.png").exists());
    assert!(stdout(&o).contains("skipped θ against g: the table has one g value"));
}

#[test]
fn plan_arguments() {
    fails_with(
        &[
            "plan",
            "--table",
            "x.bin",
            "--mu",
            "0.3",
            "--g",
            "1e-4",
            "--distance",
            "1",
            "--direction",
            "2",
        ],
        "direction must be +1 or -1",
    );
    fails_with(
        &[
            "plan",
            "--table",
            "x.bin",
            "--mu",
            "-0.3",
            "--g",
            "1e-4",
            "--distance",
            "1",
        ],
        "--mu: sand friction μ must lie in [0.01, 2], got -0.3",
    );
}

/// `export-bed` writes the bed's active spheres as a LAMMPS `read_data` file (atom style
/// sphere: id type diameter density x y z, then velocities with ω about z) and the same
/// spheres as a CSV, each stating the parameters that made it.
#[test]
fn export_bed_writes_lammps_data_and_csv_of_the_same_spheres() {
    let dir = tmp("export_bed");
    let data = dir.join("bed.data");
    let o = host_tools(&[
        "export-bed",
        "--bed",
        "spheres=120,width=0.03,coarse=3",
        "--bed-cache",
        dir.join("beds").to_str().unwrap(),
        "--out",
        data.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&data).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(
        lines[0].starts_with("hopdem export-bed: bed spheres=120"),
        "{}",
        lines[0]
    );
    let atoms: usize = text
        .lines()
        .find_map(|l| l.strip_suffix(" atoms"))
        .unwrap()
        .parse()
        .unwrap();
    assert!(atoms > 0 && atoms <= 120);
    let section = |name: &str| {
        let start = lines.iter().position(|l| l.starts_with(name)).unwrap() + 2;
        lines[start..start + atoms].to_vec()
    };
    let spheres = section("Atoms # sphere");
    let vels = section("Velocities");
    let csv = std::fs::read_to_string(data.with_extension("csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(2).collect();
    assert!(csv.starts_with("# hopdem export-bed: bed spheres=120"));
    assert_eq!(rows.len(), atoms);
    for ((s, v), row) in spheres.iter().zip(&vels).zip(&rows) {
        let s: Vec<f64> = s.split(' ').map(|x| x.parse().unwrap()).collect();
        let v: Vec<f64> = v.split(' ').map(|x| x.parse().unwrap()).collect();
        let c: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(s.len(), 7);
        assert_eq!(v.len(), 7);
        // id, diameter = 2 r, density, x, y and ω agree between the files; z = 0.
        assert_eq!((s[0], v[0]), (c[0], c[0]));
        assert_eq!(s[2], 2.0 * c[2]);
        assert_eq!((s[3], s[4], s[5], s[6]), (c[3], c[4], c[5], 0.0));
        assert_eq!((v[1], v[2], v[6]), (c[6], c[7], c[8]));
        assert!(
            s[4] > 0.0 && s[4] < 0.03 && s[5] > 0.0,
            "inside the box: {s:?}"
        );
    }
}
