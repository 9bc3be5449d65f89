//! `host-tools simulate` end to end (issue 3): files exist, the CSV parses, the PNGs decode
//! to non-trivial pictures, bad scenarios are refused with a clear message.

use std::path::Path;
use std::process::Command;

fn host_tools() -> Command {
    Command::new(env!("CARGO_BIN_EXE_host-tools"))
}

/// Decode a PNG and return (width, height, number of distinct RGB colours).
fn png_colours(path: &Path) -> (u32, u32, usize) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let bytes = &buf[..info.buffer_size()];
    let step = info.color_type.samples();
    let mut colours = std::collections::HashSet::new();
    for px in bytes.chunks(step) {
        colours.insert((
            px[0],
            px.get(1).copied().unwrap_or(0),
            px.get(2).copied().unwrap_or(0),
        ));
    }
    (info.width, info.height, colours.len())
}

fn check_outputs(out: &Path, expect_outcome: &str) -> serde_json::Value {
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["outcome"], expect_outcome, "{summary:#}");
    for key in [
        "theta_deg",
        "speed_m_s",
        "vx_m_s",
        "vy_m_s",
        "omega_body_rad_s",
        "spin_ratio",
        "strikes",
        "release_time_s",
        "sinkage_m",
        "slab_factor",
    ] {
        assert!(summary[key].is_number(), "summary lacks {key}");
    }
    assert!(
        summary["parameters"]["scenario"]["mu"].is_number(),
        "summary states its scenario"
    );
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "time_s");
    let mut rows = 0;
    let mut last_t = -1.0;
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|x| x.parse::<f64>().unwrap()).collect();
        assert_eq!(v.len(), header.len());
        assert!(v.iter().all(|x| x.is_finite()));
        assert!(v[0] > last_t, "time increases");
        last_t = v[0];
        rows += 1;
    }
    assert!(rows > 50, "trajectory has {rows} rows");
    for png in [
        "velocity.png",
        "snapshot_start.png",
        "snapshot_peak_sinkage.png",
        "snapshot_release.png",
    ] {
        let (w, h, colours) = png_colours(&out.join(png));
        assert!(w >= 800 && h >= 500, "{png}: {w}x{h}");
        assert!(colours > 20, "{png}: only {colours} colours");
    }
    summary
}

#[test]
fn rigid_ground_hop_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rigid");
    let st = host_tools()
        .args([
            "simulate", "--ground", "rigid", "--mu", "0.3", "--omega", "800", "-q", "--out",
        ])
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    let s = check_outputs(&out, "hop");
    // DESIGN §2.6: θ = atan μ in the slipping regime (1°, issue 3).
    let theta = s["theta_deg"].as_f64().unwrap();
    assert!(
        (theta - 0.3f64.atan().to_degrees()).abs() < 1.0,
        "θ = {theta}"
    );
}

#[test]
fn sand_hop_end_to_end_from_a_scenario_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sand");
    let scenario = dir.path().join("s.toml");
    std::fs::write(
        &scenario,
        "mu = 0.5\nomega = 1000.0\ng = 1e-4\nbed = \"patch\"\nseed = 3\n",
    )
    .unwrap();
    let st = host_tools()
        .args(["simulate", "-q", "--scenario"])
        .arg(&scenario)
        .arg("--bed-cache")
        .arg(dir.path().join("beds"))
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    let s = check_outputs(&out, "hop");
    let (ke, work) = (
        s["kinetic_energy_j"].as_f64().unwrap(),
        s["torquer_energy_j"].as_f64().unwrap(),
    );
    assert!(
        ke <= work * 1.001,
        "KE at release {ke} J above torquer work {work} J"
    );
    let sink = s["sinkage_m"].as_f64().unwrap();
    assert!(sink > 0.0 && sink < 0.05, "sinkage {sink}");
    // Live contacts: a settled bed has some (0.3–0.8 per sphere on the graded and full
    // beds, each pair counted once), and the hop's peak is at least its start.
    let live = &s["live_contacts"];
    let (start, peak, n) = (
        live["at_torquer_start"].as_u64().unwrap(),
        live["peak"].as_u64().unwrap(),
        live["spheres"].as_u64().unwrap(),
    );
    assert!(n > 1000, "{live}");
    assert!(start > n / 10 && peak >= start && peak < 3 * n, "{live}");
    let text = std::fs::read_to_string(out.join("summary.txt")).unwrap();
    assert!(
        text.contains(&format!(
            "live contacts: {start} at torquer start, at most {peak}"
        )),
        "{text}"
    );
    // The sand under the rover: 40 columns of one grain across its 5 cm; the rover's
    // initial height is the highest of them (zero overlap) and the settled patch is
    // 2–2.5 cm deep, rough by a few grains.
    let u = &s["surface_under_rover"];
    let (lo, hi, mean) = (
        u["lowest_m"].as_f64().unwrap(),
        u["highest_m"].as_f64().unwrap(),
        u["mean_m"].as_f64().unwrap(),
    );
    assert_eq!(u["columns"], 40, "{u:#}");
    assert!(0.015 < lo && lo <= mean && mean <= hi && hi < 0.03, "{u:#}");
    assert!((u["relief_m"].as_f64().unwrap() - (hi - lo)).abs() < 1e-15);
    assert!(hi - lo < 4.0 * 2.0 * 6.3e-4, "{u:#}");
    let surface = s["surface_m"].as_f64().unwrap();
    assert!(
        (surface - hi).abs() < 1e-3,
        "rover set at {surface}, column tops {u:#}"
    );
    assert!(
        std::fs::read_dir(dir.path().join("beds")).unwrap().count() >= 1,
        "bed cached"
    );
    // The same hop with its forces on two threads (DESIGN §2.3): the same numbers, to the
    // last digit of the JSON.
    let out2 = dir.path().join("sand2");
    let st = host_tools()
        .args(["simulate", "-q", "--threads", "2", "--scenario"])
        .arg(&scenario)
        .arg("--bed-cache")
        .arg(dir.path().join("beds"))
        .arg("--out")
        .arg(&out2)
        .status()
        .unwrap();
    assert!(st.success());
    let s2 = check_outputs(&out2, "hop");
    for key in [
        "theta_deg",
        "speed_m_s",
        "release_time_s",
        "sinkage_m",
        "kinetic_energy_j",
        "live_contacts",
    ] {
        assert_eq!(s[key], s2[key], "{key}");
    }
}

/// The clumped rover (DESIGN §2.1) on rigid ground: θ = atan μ as for the smooth one; the
/// shape asked for and the resolved sphere count are recorded, and a smooth run records
/// no shape (its files read as before).
#[test]
fn clumped_rover_on_rigid_ground_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let run = |rover: Option<&str>| {
        let out = dir.path().join(rover.unwrap_or("smooth"));
        let mut c = host_tools();
        c.args([
            "simulate", "--ground", "rigid", "--mu", "0.3", "--omega", "800", "-q",
        ]);
        if let Some(r) = rover {
            c.args(["--rover", r]);
        }
        assert!(c.arg("--out").arg(&out).status().unwrap().success());
        check_outputs(&out, "hop")
    };
    let s = run(Some("clump"));
    let theta = s["theta_deg"].as_f64().unwrap();
    assert!(
        (theta - 0.3f64.atan().to_degrees()).abs() < 1.0,
        "θ = {theta}"
    );
    let p = &s["parameters"];
    assert_eq!(
        p["scenario"]["rover"],
        serde_json::json!({"clump": {"spheres": null}})
    );
    assert_eq!(
        p["rover"]["shape"],
        serde_json::json!({"clump": {"spheres": 156}})
    );
    let n = run(Some("clump:104"));
    assert_eq!(
        n["parameters"]["rover"]["shape"],
        serde_json::json!({"clump": {"spheres": 104}})
    );
    let smooth = run(None);
    assert!(
        smooth["parameters"]["rover"].get("shape").is_none(),
        "{smooth:#}"
    );
    assert!(smooth["parameters"]["scenario"].get("rover").is_none());
}

/// The `flight` release rule on rigid ground: the same hop as `horizon` (nothing but the
/// floor to touch), recorded in the outputs; `horizon` is not named.
#[test]
fn the_release_rule_is_taken_and_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let run = |rule: &str| {
        let out = dir.path().join(rule);
        let st = host_tools()
            .args([
                "simulate",
                "--ground",
                "rigid",
                "--mu",
                "0.3",
                "--omega",
                "800",
                "-q",
                "--release",
                rule,
                "--out",
            ])
            .arg(&out)
            .status()
            .unwrap();
        assert!(st.success());
        check_outputs(&out, "hop")
    };
    let (h, f) = (run("horizon"), run("flight"));
    for key in ["theta_deg", "speed_m_s", "release_time_s"] {
        assert!(h[key].is_f64(), "{key}: {h:#}");
        assert_eq!(h[key], f[key], "{key}");
    }
    assert_eq!(f["parameters"]["scenario"]["release"], "flight");
    assert_eq!(f["parameters"]["hop"]["release"], "flight");
    assert!(h["parameters"]["scenario"].get("release").is_none());
}

/// `--hop-time-step` on rigid ground: the hop runs at its own Δt (0.10 of the Rayleigh
/// time: 1.5 × the steps of the default 0.15, θ = atan μ as before) and records it.
#[test]
fn the_hops_own_time_step_is_taken_and_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str], name: &str| {
        let out = dir.path().join(name);
        let st = host_tools()
            .args(["simulate", "--ground", "rigid", "--mu", "0.3", "-q"])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .status()
            .unwrap();
        assert!(st.success());
        check_outputs(&out, "hop")
    };
    let (base, fine) = (run(&[], "base"), run(&["--hop-time-step", "0.1"], "fine"));
    assert_eq!(fine["parameters"]["scenario"]["hop_time_step"], 0.1);
    assert!(
        base["parameters"]["scenario"]
            .get("hop_time_step")
            .is_none()
    );
    let steps = |s: &serde_json::Value| s["steps"].as_f64().expect("steps");
    let ratio = steps(&fine) / steps(&base);
    assert!((ratio - 1.5).abs() < 0.01, "step ratio {ratio}");
    let theta = |s: &serde_json::Value| s["theta_deg"].as_f64().expect("θ");
    assert!((theta(&fine) - theta(&base)).abs() < 0.1);
    let o = host_tools()
        .args([
            "simulate",
            "--ground",
            "rigid",
            "--hop-time-step",
            "2",
            "-q",
            "--out",
        ])
        .arg(dir.path().join("bad"))
        .output()
        .unwrap();
    assert!(!o.status.success());
}

#[test]
fn bad_scenarios_are_refused_with_a_reason() {
    let dir = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (vec!["--omega", "0"], "torquer"),
        (vec!["--mu", "NaN"], "finite"),
        (vec!["--g=-1"], "gravity"),
        (vec!["--mu=-0.5"], "friction"),
        (vec!["--rover", "clump:102"], "multiple of 4"),
        (vec!["--rover", "clump:x"], "whole number"),
        (vec!["--rover", "blob"], "unknown rover"),
        (vec!["--release", "late"], "unknown release rule"),
    ] {
        let o = host_tools()
            .arg("simulate")
            .args(&args)
            .arg("--out")
            .arg(dir.path().join("x"))
            .arg("-q")
            .output()
            .unwrap();
        assert!(!o.status.success(), "{args:?} accepted");
        let err = String::from_utf8_lossy(&o.stderr).to_lowercase();
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
