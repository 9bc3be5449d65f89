//! `host-tools plan` end to end: a synthetic table written with hop-core's encoder, the
//! binary run with `--json`, its answer checked against hop-core's own planner.

use hop_core::planner::{ForwardQuery, Limits, Planner, RigidModel};
use hop_core::table::{Axes, Cell, GridIndex, GridPoint, HopValues, Provenance, Table};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const G: f64 = 1e-4;
const CELLS: usize = 1024;

/// Smooth synthetic hop: θ = 0.7 atan μ (a little less with μ_r), v = 1e-3 ω (1 − 0.2 μ).
fn cell(_: GridIndex, p: GridPoint) -> Cell {
    let theta = 0.7 * p.mu.atan() * (1.0 - 0.1 * p.mu_r);
    let speed = 1e-3 * p.omega_rad_s * (1.0 - 0.2 * p.mu);
    Cell::hop(
        HopValues {
            theta_deg: theta.to_degrees(),
            speed_m_s: speed,
            vx_m_s: speed * theta.sin(),
            vy_m_s: speed * theta.cos(),
        },
        0.5,
        0.01 * speed,
        4,
    )
}

/// ω 100..2000 rad/s (20 values), μ 0.2..0.8, μ_r {0.05, 0.1, 0.2}, one g.
fn table() -> Table<CELLS> {
    let omega: Vec<f32> = (1..=20).map(|k| 100.0 * k as f32).collect();
    let axes = Axes::new(
        &omega,
        &[0.2, 0.4, 0.6, 0.8],
        &[0.05, 0.1, 0.2],
        &[G as f32],
    )
    .unwrap();
    Table::from_fn(axes, Provenance::design_defaults(), cell).unwrap()
}

fn encode(t: &Table<CELLS>) -> Vec<u8> {
    let mut buf = vec![0u8; t.encoded_len().unwrap()];
    let n = t.encode(&mut buf).unwrap();
    buf.truncate(n);
    buf
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hopdem-plan-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_table(name: &str, bytes: &[u8]) -> PathBuf {
    let p = temp_dir(name).join("table.bin");
    std::fs::write(&p, bytes).unwrap();
    p
}

fn run(table: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "plan".to_owned(),
        "--table".to_owned(),
        table.to_str().unwrap().to_owned(),
        "--g".to_owned(),
        G.to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    Command::new(env!("CARGO_BIN_EXE_host-tools"))
        .args(&args)
        .output()
        .unwrap()
}

fn json(table: &Path, extra: &[&str]) -> Value {
    let mut e = extra.to_vec();
    e.push("--json");
    let o = run(table, &e);
    assert!(
        o.status.success(),
        "plan failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64()
        .unwrap_or_else(|| panic!("`{k}` is not a number in {v}"))
}

#[test]
fn plan_from_table_reproduces_the_distance() {
    let t = table();
    let path = write_table("ok", &encode(&t));
    for (direction, mu, mu_r, distance) in [
        ("+1", 0.5, None, 2000.0),
        ("-1", 0.3, Some("0.07"), 800.0),
        ("+1", 0.75, Some("0.2"), 5000.0),
    ] {
        let d = distance.to_string();
        let m = mu.to_string();
        let mut extra = vec![
            "--mu",
            &m,
            "--mu-sigma",
            "0.05",
            "--distance",
            &d,
            "--direction",
            direction,
            "--escape-speed",
            "4",
        ];
        if let Some(r) = mu_r {
            extra.extend(["--mu-r", r]);
        }
        let a = json(&path, &extra);
        assert_eq!(a["source"], "table", "{a}");
        assert!(a["limited_by"].is_null(), "{a}");
        assert!(a["fallback_reason"].is_null(), "{a}");
        for k in [
            "omega_rad_s",
            "theta_deg",
            "speed_m_s",
            "range_m",
            "flight_time_s",
            "range_spread_m",
        ] {
            assert!(num(&a, k).is_finite(), "{k} in {a}");
        }
        let omega = num(&a, "omega_rad_s");
        let sign = if direction == "-1" { -1.0 } else { 1.0 };
        assert_eq!(omega.signum(), sign, "{a}");
        assert_eq!(num(&a, "theta_deg").signum(), sign, "{a}");
        assert!(
            (num(&a, "range_m") - distance).abs() < 0.01 * distance,
            "{a}"
        );
        assert!(num(&a, "range_spread_m") > 0.0, "{a}");
        assert!(num(&a, "range_low_m") <= num(&a, "range_m") + 1e-6);
        assert!(num(&a, "range_high_m") >= num(&a, "range_m") - 1e-6);
        // μ_r defaults to the table's middle value.
        let mu_r_used = num(&a, "mu_r");
        let mu_r_want = mu_r.map_or(0.1, |r| r.parse().unwrap());
        assert!((mu_r_used - mu_r_want).abs() < 1e-6, "{a}");

        // hop-core's forward query at the returned ω gives back the distance.
        let planner = Planner::from_table(
            &t,
            RigidModel::new(1e-3).unwrap(),
            Limits::new(2000.0, 4.0, 0.5).unwrap(),
        );
        let p = planner
            .forward(&ForwardQuery {
                omega_rad_s: omega as f32,
                mu: mu as f32,
                mu_r: Some(mu_r_want as f32),
                g_m_s2: G as f32,
            })
            .unwrap();
        let range = f64::from(p.range_m(G as f32)).abs();
        assert!(
            (range - distance).abs() < 0.01 * distance,
            "forward range {range} for {distance} m: {a}"
        );
        assert!((f64::from(p.speed_m_s) - num(&a, "speed_m_s")).abs() < 1e-4);
        let ft = f64::from(p.flight_time_s(G as f32));
        assert!((ft - num(&a, "flight_time_s")).abs() < 1e-3 * ft);
    }
}

#[test]
fn corrupted_or_missing_table_falls_back_to_rigid_ground() {
    let mut bytes = encode(&table());
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x5a;
    let bad = write_table("corrupt", &bytes);
    let missing = temp_dir("missing").join("no-such-table.bin");
    for (path, reason) in [(&bad, "CRC"), (&missing, "cannot read")] {
        let a = json(
            path,
            &["--mu", "0.5", "--distance", "2000", "--escape-speed", "4"],
        );
        assert_eq!(a["source"], "rigid-fallback", "{a}");
        let r = a["fallback_reason"].as_str().expect("a reason");
        assert!(
            r.to_lowercase().contains(&reason.to_lowercase()),
            "reason `{r}` should mention {reason}"
        );
        assert!(a["limited_by"].is_null(), "{a}");
        assert!((num(&a, "range_m") - 2000.0).abs() < 20.0, "{a}");
        // Rigid ground: θ = atan μ.
        assert!((num(&a, "theta_deg") - 0.5f64.atan().to_degrees()).abs() < 1e-3);
    }
    // The text answer says so too.
    let o = run(&bad, &["--mu", "0.5", "--distance", "2000"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("rigid-fallback"), "{text}");
    assert!(text.contains("no escape-speed limit"), "{text}");
}

#[test]
fn absurd_distance_is_limited_and_stays_within_the_limits() {
    let t = table();
    let good = write_table("absurd", &encode(&t));
    let mut bad_bytes = encode(&t);
    bad_bytes[0] = b'X';
    let bad = write_table("absurd-bad", &bad_bytes);
    // (table, escape speed, fraction, ω max, expected limit)
    type Case<'a> = (&'a Path, Option<&'a str>, &'a str, &'a str, &'a [&'a str]);
    let cases: [Case; 5] = [
        (&good, Some("2"), "0.5", "2000", &["escape-speed"]),
        (&good, None, "0.5", "1500", &["torquer-omega"]),
        (&good, None, "0.5", "5000", &["table-coverage"]),
        (&bad, Some("2"), "0.25", "2000", &["escape-speed"]),
        (&bad, None, "0.5", "800", &["torquer-omega"]),
    ];
    for (path, esc, frac, wmax, want) in cases {
        let mut extra = vec![
            "--mu",
            "0.5",
            "--distance",
            "1e9",
            "--escape-fraction",
            frac,
            "--omega-max",
            wmax,
        ];
        if let Some(e) = esc {
            extra.extend(["--escape-speed", e]);
        }
        let a = json(path, &extra);
        let limit = a["limited_by"].as_str().unwrap_or_else(|| panic!("{a}"));
        assert!(
            want.contains(&limit),
            "limited by {limit}, want {want:?}: {a}"
        );
        let wmax: f64 = wmax.parse().unwrap();
        assert!(num(&a, "omega_rad_s").abs() <= wmax, "{a}");
        assert!(num(&a, "range_m") < 1e9);
        if let Some(e) = esc {
            let cap = e.parse::<f64>().unwrap() * frac.parse::<f64>().unwrap();
            let (v, vx, vy) = (num(&a, "speed_m_s"), num(&a, "vx_m_s"), num(&a, "vy_m_s"));
            assert!(v <= cap * (1.0 + 1e-6), "{v} > {cap}: {a}");
            assert!((vx * vx + vy * vy).sqrt() <= cap * (1.0 + 1e-6), "{a}");
            assert!((num(&a, "max_speed_m_s") - cap).abs() < 1e-6);
        } else {
            assert!(a["escape_speed_m_s"].is_null());
        }
    }
    // The text answer flags it.
    let o = run(
        &good,
        &["--mu", "0.5", "--distance", "1e9", "--escape-speed", "2"],
    );
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("LIMITED    by escape-speed"), "{text}");
}

#[test]
fn body_radius_gives_the_escape_speed_and_bad_limits_are_refused() {
    let path = write_table("radius", &encode(&table()));
    let a = json(
        &path,
        &["--mu", "0.5", "--distance", "100", "--body-radius", "500"],
    );
    // √(2 g R) = √(2 · 1e-4 · 500) = 0.316 m/s.
    assert!((num(&a, "escape_speed_m_s") - 0.3162).abs() < 1e-3, "{a}");
    for bad in [
        ["--escape-fraction", "1.5"],
        ["--escape-fraction", "0"],
        ["--omega-max", "-1"],
        ["--escape-speed", "0"],
    ] {
        let mut extra = vec!["--mu", "0.5", "--distance", "100"];
        extra.extend(bad);
        let o = run(&path, &extra);
        assert!(!o.status.success(), "{bad:?} accepted");
    }
}

#[test]
fn distance_out_of_the_table_is_an_error_not_a_fallback() {
    let path = write_table("short", &encode(&table()));
    // Shorter than the smallest tabulated hop (ω = 100 rad/s).
    let o = run(&path, &["--mu", "0.5", "--distance", "1e-3", "--json"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no plan"));
    // μ outside the table's μ axis.
    let o = run(&path, &["--mu", "2", "--distance", "100", "--json"]);
    assert!(!o.status.success());
}
