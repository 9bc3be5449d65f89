//! Test helpers: a synthetic, deterministic evaluator (tests only — never the binary's
//! default) and small sweeps.

use host_tools::sweep::params::{ParamOverrides, resolve_params};
use host_tools::sweep::run::Provenance;
use host_tools::sweep::{Evaluator, LaunchVelocity, NoHopReason, RunOutcome, RunSpec, SweepParams};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// A pure function of the spec that looks vaguely like sand: θ below atan μ, speed
/// growing with ω, seed-to-seed scatter, and `stuck` runs at low ω and high μ.
pub struct Synthetic {
    pub calls: AtomicUsize,
    /// If set, raise this flag after this many calls (simulates Ctrl-C mid-sweep).
    pub stop_after: Option<(usize, Arc<AtomicBool>)>,
}

impl Synthetic {
    pub fn new() -> Self {
        Synthetic {
            calls: AtomicUsize::new(0),
            stop_after: None,
        }
    }
    pub fn calls(&self) -> usize {
        self.calls.load(Ordering::SeqCst)
    }
}

fn noise(spec: &RunSpec, salt: u64) -> f64 {
    // splitmix64 over the bits of the inputs: deterministic, order-independent.
    let mut z = spec.omega_rad_s.to_bits()
        ^ spec.mu.to_bits().rotate_left(13)
        ^ spec.mu_r.to_bits().rotate_left(29)
        ^ spec.g_m_s2.to_bits().rotate_left(41)
        ^ spec.seed.wrapping_mul(0x9e37_79b9_7f4a_7c15)
        ^ salt;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

impl Evaluator for Synthetic {
    fn evaluate(&self, spec: &RunSpec) -> RunOutcome {
        let n = self.calls.fetch_add(1, Ordering::SeqCst) + 1;
        if let Some((k, flag)) = &self.stop_after
            && n >= *k
        {
            flag.store(true, Ordering::SeqCst);
        }
        // Low ω on high μ: always stuck on stiff rolling friction, sometimes otherwise
        // (mixed cells).
        if spec.omega_rad_s < 600.0 && spec.mu > 0.6 && (spec.mu_r > 0.2 || noise(spec, 7) > 0.0) {
            return RunOutcome::failed(NoHopReason::Stuck, "synthetic: spun in place");
        }
        let theta = spec.mu.atan() * (0.7 - 0.3 * spec.mu_r) * (1.0 + 0.05 * noise(spec, 1))
            + 0.002 * spec.g_m_s2.log10();
        let speed = 1e-4 * spec.omega_rad_s * (1.0 + 0.1 * noise(spec, 2));
        RunOutcome::Hop(LaunchVelocity::from_velocity(
            speed * theta.sin(),
            speed * theta.cos(),
        ))
    }

    fn provenance(&self) -> Provenance {
        let mut p = Provenance::design_defaults();
        p.engine_version.clear();
        p.engine_version
            .push_str("synthetic-test-evaluator 1")
            .unwrap();
        p
    }

    fn describe(&self) -> serde_json::Value {
        serde_json::json!({"engine": "synthetic-test-evaluator", "engine_version": "1"})
    }
}

/// A tiny sweep: 3 ω × 3 μ × 2 μ_r × 2 g, 3 seeds = 108 runs.
pub fn tiny_params() -> SweepParams {
    tiny_params_seeds(None, 3)
}

/// The tiny sweep's grid with `seeds` seeds from `seed_base` (the default if `None`).
pub fn tiny_params_seeds(seed_base: Option<u64>, seeds: u32) -> SweepParams {
    resolve_params(
        None,
        &ParamOverrides {
            omega: Some("500,1000,2000".into()),
            mu: Some("0.1:0.7:3".into()),
            mu_r: Some("0.1,0.3".into()),
            g: Some("1e-5,1e-3".into()),
            seeds: Some(seeds),
            seed_base,
            ..Default::default()
        },
    )
    .unwrap()
}

pub fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir()
        .join(format!("host-tools-test-{}", std::process::id()))
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_host-tools")
}

/// The arguments of a quiet `build-table` of one cell (ω 1000 rad/s, μ 0.5, μ_r 0.2,
/// g 10⁻⁴ m/s², one seed) on `bed` into `out`.
pub fn one_cell_table_args<'a>(bed: &'a str, out: &'a str) -> Vec<&'a str> {
    vec![
        "build-table",
        "-q",
        "--omega",
        "1000",
        "--mu",
        "0.5",
        "--mu-r",
        "0.2",
        "--g",
        "1e-4",
        "--seeds",
        "1",
        "--bed",
        bed,
        "--out",
        out,
    ]
}
