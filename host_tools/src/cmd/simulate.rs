//! `host-tools simulate`: one hop on sand or rigid ground, with a summary (text and
//! JSON), a trajectory CSV, a velocity plot and snapshots of bed and rover.

use crate::plot::{Figure, Panel, Series, XScale, render};
use crate::scenario::{BedCache, Ground, engine_version, simulate_hop};
use crate::snapshot::{Snapshot, draw_snapshot};
use crate::sweep::BedPreset;
use anyhow::{Context, bail};
use hop_core::hop::ReleaseRule;
use hop_core::hop::{HopOutcome, HopSample};
use hop_core::material::LawChoice;
use hop_core::rover::RoverShape;
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A TOML scenario file (keys: mu, mu_r, omega, g, bed, ground, seed, max_time, rest_time, tangential, rolling_damping, rover, release, hop_time_step); flags override it.
    #[arg(long, value_name = "FILE.toml")]
    pub scenario: Option<PathBuf>,
    /// Sand friction μ (sand–sand and sand–rover) [default: 0.5].
    #[arg(long, allow_hyphen_values = true)]
    pub mu: Option<f64>,
    /// Rolling friction μ_r [default: 0.2].
    #[arg(long = "mu-r", allow_hyphen_values = true)]
    pub mu_r: Option<f64>,
    /// Torquer speed ω in rad/s; its sign sets the hop direction [default: 1000].
    #[arg(long, allow_hyphen_values = true)]
    pub omega: Option<f64>,
    /// Scenario gravity g in m/s² [default: 1e-4].
    #[arg(long, allow_hyphen_values = true)]
    pub g: Option<f64>,
    #[arg(long, help = format!("{} [default: patch]", crate::bed_preset::BED_HELP))]
    pub bed: Option<BedPreset>,
    /// Ground: `sand` (DEM bed) or `rigid` (the rigid-ground reference) [default: sand].
    #[arg(long, value_enum)]
    pub ground: Option<Ground>,
    /// Seed of the bed [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Give up (outcome `timeout`) this long after the torquer starts, in s [default: 2].
    #[arg(long, allow_hyphen_values = true)]
    pub max_time: Option<f64>,
    /// Folder for cached settled beds [default: $HOPDEM_CACHE or .hopdem-cache/beds].
    #[arg(long)]
    pub bed_cache: Option<PathBuf>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// No progress display.
    #[arg(long, short)]
    pub quiet: bool,
    /// Contact law choices.
    #[command(flatten)]
    pub law: super::LawArgs,
    /// Rover: `smooth` (the rounded square), `clump` (spheres of the sand's mean radius on
    /// its outline, neighbours touching) or `clump:N` (N spheres, a multiple of 4; DESIGN
    /// §2.1) [default: smooth].
    #[arg(long, value_name = "SHAPE")]
    pub rover: Option<String>,
    /// Release rule: `horizon` (the study's swept circle over 10 ms) or `flight` (a proof
    /// of no contact over the rest of the flight in the box; docs/DESIGN.md §2.5)
    /// [default: horizon].
    #[arg(long, value_name = "RULE")]
    pub release: Option<String>,
    /// The hop's own time step as a fraction of the Rayleigh time (the bed keeps its own;
    /// DESIGN §2.3) [default: the bed's, 0.15].
    #[arg(long, value_name = "FRACTION")]
    pub hop_time_step: Option<f64>,
    /// Threads for the hop's force evaluation (the same hop, bit for bit, for any number;
    /// the bed is prepared on one).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=64))]
    pub threads: u16,
}

/// A resolved scenario (what the files record).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Sand friction μ.
    pub mu: f64,
    /// Rolling friction μ_r.
    pub mu_r: f64,
    /// Torquer speed ω (rad/s).
    pub omega: f64,
    /// Gravity (m/s²).
    pub g: f64,
    /// Bed preset.
    pub bed: BedPreset,
    /// Ground.
    pub ground: Ground,
    /// Bed seed.
    pub seed: u64,
    /// Timeout after torquer start (s).
    pub max_time: f64,
    /// Rest before the torquer starts (s).
    pub rest_time: f64,
    /// Contact law choices (left out when the seed's).
    #[serde(default, skip_serializing_if = "LawChoice::is_seed")]
    pub law: LawChoice,
    /// The rover's contact surface as asked for (left out when smooth; the resolved
    /// sphere count is in the rover's parameters).
    #[serde(default, skip_serializing_if = "RoverShape::is_smooth")]
    pub rover: RoverShape,
    /// The release rule (left out when the study's `horizon`).
    #[serde(default, skip_serializing_if = "ReleaseRule::is_horizon")]
    pub release: ReleaseRule,
    /// The hop's own time step, a fraction of the Rayleigh time (left out when the bed's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hop_time_step: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    mu: Option<f64>,
    mu_r: Option<f64>,
    omega: Option<f64>,
    g: Option<f64>,
    bed: Option<BedPreset>,
    ground: Option<Ground>,
    seed: Option<u64>,
    max_time: Option<f64>,
    rest_time: Option<f64>,
    tangential: Option<String>,
    rolling_damping: Option<f64>,
    rover: Option<String>,
    release: Option<String>,
    hop_time_step: Option<f64>,
}

/// The flag's text, else the scenario file's, parsed (the default if neither is given).
fn flag_or_key<T: Default>(
    flag: &Option<String>,
    key: &Option<String>,
    parse: impl Fn(&str) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    flag.as_deref()
        .or(key.as_deref())
        .map(parse)
        .transpose()
        .map_err(|e| anyhow::anyhow!("invalid scenario: {e:#}"))
        .map(Option::unwrap_or_default)
}

impl Scenario {
    fn resolve(a: &Args) -> anyhow::Result<Self> {
        let f: ScenarioFile = match &a.scenario {
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .with_context(|| format!("reading {}", p.display()))?;
                toml::from_str(&text).with_context(|| format!("parsing {}", p.display()))?
            }
            None => ScenarioFile::default(),
        };
        let s = Scenario {
            mu: a.mu.or(f.mu).unwrap_or(0.5),
            mu_r: a.mu_r.or(f.mu_r).unwrap_or(0.2),
            omega: a.omega.or(f.omega).unwrap_or(1000.0),
            g: a.g.or(f.g).unwrap_or(1.0e-4),
            bed: a.bed.or(f.bed).unwrap_or(BedPreset::Patch),
            ground: a.ground.or(f.ground).unwrap_or(Ground::Sand),
            seed: a.seed.or(f.seed).unwrap_or(0),
            max_time: a.max_time.or(f.max_time).unwrap_or(2.0),
            rest_time: f.rest_time.unwrap_or(0.005),
            law: crate::scenario::law_choice(
                a.law.tangential.as_deref().or(f.tangential.as_deref()),
                a.law.rolling_damping.or(f.rolling_damping),
                if a.law.rolling_damping.is_some() {
                    "--rolling-damping"
                } else {
                    "rolling_damping (scenario file)"
                },
            )
            .map_err(|e| anyhow::anyhow!("invalid scenario: {e}"))?,
            rover: flag_or_key(&a.rover, &f.rover, crate::scenario::parse_rover)?,
            release: flag_or_key(&a.release, &f.release, crate::scenario::parse_release)?,
            hop_time_step: a.hop_time_step.or(f.hop_time_step),
        };
        // Named as the user gave them: the flag, or the scenario file's key.
        let name = |flag: &'static str, given: bool, key: &'static str| {
            if given {
                flag.to_string()
            } else {
                format!("{key} (scenario file)")
            }
        };
        for (name, v) in [
            (name("--mu", a.mu.is_some(), "mu"), s.mu),
            (name("--mu-r", a.mu_r.is_some(), "mu_r"), s.mu_r),
            (name("--omega", a.omega.is_some(), "omega"), s.omega),
            (name("--g", a.g.is_some(), "g"), s.g),
            (
                name("--max-time", a.max_time.is_some(), "max_time"),
                s.max_time,
            ),
            (name("", false, "rest_time"), s.rest_time),
        ] {
            if !v.is_finite() {
                bail!("{name} must be a finite number, got {v}");
            }
        }
        // Each against its physical range in core, before any bed is built.
        use crate::scenario::{check_omega, check_range};
        use hop_core::{hop, material, world};
        check_range(
            &name("--mu", a.mu.is_some(), "mu"),
            &material::FRICTION,
            s.mu,
        )?;
        check_range(
            &name("--mu-r", a.mu_r.is_some(), "mu_r"),
            &material::ROLLING_FRICTION,
            s.mu_r,
        )?;
        check_omega(&name("--omega", a.omega.is_some(), "omega"), s.omega)?;
        check_range(&name("--g", a.g.is_some(), "g"), &world::GRAVITY, s.g)?;
        check_range(
            &name("--max-time", a.max_time.is_some(), "max_time"),
            &hop::MAX_TIME,
            s.max_time,
        )?;
        check_range(&name("", false, "rest_time"), &hop::REST_TIME, s.rest_time)?;
        Ok(s)
    }
}

/// Trajectory rows kept for the CSV and the plot (every `stride` steps).
struct Recorder {
    rows: Vec<HopSample>,
    stride: u64,
    step: u64,
    peak_sinkage: f64,
    peak: Option<Snapshot>,
    last_peak_step: u64,
    /// Live contacts (pairs, and spheres against walls and the rover): at torquer start,
    /// and the most at any step of the hop.
    contacts_start: usize,
    contacts_peak: usize,
}

/// Runs `simulate`.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let s = Scenario::resolve(&a)?;
    if let Some(dir) = &a.bed_cache {
        crate::scenario::check_cache_dir(dir)?;
    }
    let (bed, mut hop) = crate::scenario::RunSetup {
        law: s.law,
        rover: s.rover,
        release: s.release,
        hop_time_step: s.hop_time_step,
        ..crate::scenario::RunSetup::study(s.bed, s.mu, s.mu_r, s.omega, s.seed)
    }
    .build()
    .map_err(|e| anyhow::anyhow!("invalid scenario: {e:#}"))?;
    hop.max_time = s.max_time;
    hop.rest_time = s.rest_time;
    hop.validate()
        .map_err(|e| anyhow::anyhow!("invalid scenario: {e}"))?;
    let bed_from = if a.bed.is_some() { "--bed" } else { "bed" };
    match s.ground {
        // Before minutes of bed settling.
        Ground::Sand => crate::scenario::check_sand_scenario(&bed, &hop, s.g)
            .map_err(|e| anyhow::anyhow!("{bed_from} {}: {e:#}", s.bed))?,
        Ground::Rigid => crate::scenario::check_rigid_scenario(&bed, &hop, s.g)?,
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let cache = BedCache::new(a.bed_cache.clone().unwrap_or_else(BedCache::default_dir));

    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1000)
    };
    bar.set_style(
        ProgressStyle::with_template("{prefix:>8} [{bar:40}] {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix("bed");
    let max_settle = bed.max_settle_time;
    let mut bed_progress = |t: f64| {
        bar.set_position((t / max_settle * 1000.0) as u64);
        bar.set_message(format!("settling: {:.3} s simulated", t));
    };
    let mut rec = Recorder {
        rows: Vec::new(),
        stride: 10,
        step: 0,
        peak_sinkage: f64::MIN,
        peak: None,
        last_peak_step: 0,
        contacts_start: 0,
        contacts_peak: 0,
    };
    let mut start: Option<Snapshot> = None;
    let mut relief: Option<hop_core::bed::SurfaceRelief> = None;
    let (side, column) = (hop.rover.side, 2.0 * bed.mean_radius);
    let max_time = hop.max_time;
    let started = std::time::Instant::now();
    let mut observe = |sample: &HopSample, world: &crate::scenario::HostWorld| {
        if rec.step == 0 {
            bar.set_prefix("hop");
            bar.set_position(0);
            start = Some(Snapshot::capture(world, "start (torquer on)", sample.time));
            let c = 0.5 * world.width();
            relief = hop_core::bed::surface_relief(world, c - 0.5 * side, c + 0.5 * side, column);
        }
        let live = world.contact_count();
        if rec.step == 0 {
            rec.contacts_start = live;
        }
        rec.contacts_peak = rec.contacts_peak.max(live);
        if rec.step.is_multiple_of(rec.stride) {
            rec.rows.push(*sample);
            bar.set_position((sample.time / max_time * 1000.0) as u64);
            bar.set_message(format!(
                "t = {:.4} s, contacts {}, v = ({:+.4}, {:+.4}) m/s",
                sample.time, sample.contacts, sample.vx, sample.vy
            ));
        }
        if sample.sinkage > rec.peak_sinkage
            && (rec.step - rec.last_peak_step >= 20 || rec.peak.is_none())
        {
            rec.peak_sinkage = sample.sinkage;
            rec.last_peak_step = rec.step;
            rec.peak = Some(Snapshot::capture(world, "peak sinkage", sample.time));
        }
        rec.step += 1;
    };
    let (report, bed_report, world) = simulate_hop(
        &cache,
        s.ground,
        &bed,
        &hop,
        s.g,
        usize::from(a.threads),
        &mut bed_progress,
        &mut observe,
    )?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    // Exact: the most pool entries any sphere needed from placing the rover to the end.
    let max_contacts = world.one_sphere_contact_peak();
    let end = Snapshot::capture(
        &world,
        if report.outcome.hop().is_some() {
            "release (end of run)"
        } else {
            "end of run"
        },
        report.simulated_time,
    );

    // Files.
    let scenario_json = serde_json::json!({
        "scenario": s,
        "rover": hop.rover, "torquer": hop.torquer,
        "hop": { "rest_time_s": hop.rest_time, "max_time_s": hop.max_time, "release": hop.release.name(), "horizon_s": hop.horizon, "stuck_speed_m_s": hop.stuck_speed },
        "bed": if s.ground == Ground::Sand { serde_json::to_value(bed)? } else { serde_json::Value::Null },
        "engine": engine_version(),
        "git": crate::GIT_DESCRIBE,
    });
    let mut summary = serde_json::json!({
        "outcome": report.outcome.name(),
        "slab_factor": report.slab_factor,
        "steps": report.steps,
        "simulated_time_s": report.simulated_time,
        "wall_time_s": wall,
        "surface_m": report.surface,
        "ejected_spheres": report.ejected,
        "max_contacts_of_one_sphere": max_contacts,
        "contact_pool_peak": world.contact_pool_peak(),
        "live_contacts": { "at_torquer_start": rec.contacts_start, "peak": rec.contacts_peak, "spheres": world.grains().len() },
        "surface_under_rover": relief.map(|r| serde_json::json!({
            "lowest_m": r.lowest, "highest_m": r.highest, "mean_m": r.mean,
            "relief_m": r.relief(), "columns": r.columns,
        })),
        "bed_report": bed_report,
        "parameters": scenario_json,
    });
    let mut text = format!(
        "hop on {} (μ = {}, μ_r = {}, ω = {} rad/s, g = {} m/s²{}): {}\n",
        match s.ground {
            Ground::Sand => "sand",
            Ground::Rigid => "rigid ground",
        },
        s.mu,
        s.mu_r,
        s.omega,
        s.g,
        match s.ground {
            Ground::Sand => format!(", bed {} seed {}", s.bed, s.seed),
            Ground::Rigid => String::new(),
        } + &match hop.rover.shape {
            RoverShape::Smooth => String::new(),
            shape => format!(", rover {}", crate::scenario::rover_name(&shape)),
        },
        report.outcome.name()
    );
    match &report.outcome {
        HopOutcome::Hop(h) => {
            let m = summary.as_object_mut().context("summary object")?;
            for (k, v) in [
                ("theta_deg", h.theta_deg),
                ("speed_m_s", h.speed),
                ("vx_m_s", h.vx),
                ("vy_m_s", h.vy),
                ("omega_body_rad_s", h.omega_body),
                ("spin_ratio", h.spin_ratio),
                ("rotation_in_contact_rad", h.rotation_in_contact),
                ("release_time_s", h.release_time),
                ("sinkage_m", h.sinkage),
                ("contact_impulse_n_s", h.contact_impulse),
                ("torquer_energy_j", h.torquer_energy),
                ("kinetic_energy_j", h.kinetic_energy),
            ] {
                m.insert(k.into(), serde_json::json!(v));
            }
            m.insert("strikes".into(), serde_json::json!(h.strikes));
            text += &format!(
                "  θ = {:.2}° from vertical (rigid-ground atan μ = {:.2}°), v = {:.4} m/s (v_x {:+.4}, v_y {:+.4})\n  body spin {:.1} rad/s, spin ratio {:.3}, {} strike(s), rotation in contact {:.2} rad\n  released {:.4} s after torquer start, peak sinkage {:.2} mm, contact impulse {:.4} N s\n  torquer work on body {:.4} J, kinetic energy at release {:.4} J (full rover; slab factor {:.4})\n",
                h.theta_deg,
                s.mu.atan().to_degrees(),
                h.speed,
                h.vx,
                h.vy,
                h.omega_body,
                h.spin_ratio,
                h.strikes,
                h.rotation_in_contact,
                h.release_time,
                h.sinkage * 1e3,
                h.contact_impulse,
                h.torquer_energy,
                h.kinetic_energy,
                h.slab_factor
            );
        }
        HopOutcome::NoHop(r) => {
            text += &format!("  no hop: {r:?}\n");
            summary
                .as_object_mut()
                .context("summary object")?
                .insert("failure".into(), serde_json::json!(format!("{r:?}")));
        }
    }
    if let Some(r) = relief {
        text += &format!(
            "  sand under the rover at torquer start: column tops {:.2}–{:.2} cm (relief {:.2} mm \
             over {} columns one grain wide)\n",
            r.lowest * 100.0,
            r.highest * 100.0,
            r.relief() * 1e3,
            r.columns
        );
    }
    text += &format!(
        "  {} steps, {:.4} s simulated in {:.1} s wall; at most {} contacts held by one sphere during the hop\n",
        report.steps, report.simulated_time, wall, max_contacts,
    );
    if s.ground == Ground::Sand {
        let n = world.grains().len().max(1) as f64;
        text += &format!(
            "  live contacts: {} at torquer start, at most {} during the hop ({:.2} per sphere of {}); contact pool: at most {} entries in use, the target world of bed `{}` holds {} ({} per sphere)\n",
            rec.contacts_start,
            rec.contacts_peak,
            rec.contacts_peak as f64 / n,
            world.grains().len(),
            world.contact_pool_peak(),
            s.bed,
            crate::evaluator::target_pool(s.bed),
            s.bed.target().pool_per_sphere
        );
    }
    crate::outfile::write_file(
        &a.out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    crate::outfile::write_file(&a.out.join("summary.txt"), text.as_bytes())?;

    let mut csv: Vec<u8> = Vec::new();
    writeln!(
        csv,
        "# hopdem simulate: {}",
        serde_json::to_string(&scenario_json)?
    )?;
    writeln!(
        csv,
        "time_s,x_m,y_m,angle_rad,vx_m_s,vy_m_s,omega_rad_s,contacts,contact_force_n,sinkage_m"
    )?;
    for r in &rec.rows {
        writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{}",
            r.time, r.x, r.y, r.angle, r.vx, r.vy, r.omega, r.contacts, r.contact_force, r.sinkage
        )?;
    }
    crate::outfile::write_file(&a.out.join("trajectory.csv"), &csv)?;

    let caption = format!(
        "{} | μ={} μ_r={} ω={} rad/s g={} m/s² | bed {} seed {} | {} | slab d/a={:.4}",
        report.outcome.name(),
        s.mu,
        s.mu_r,
        s.omega,
        s.g,
        s.bed,
        s.seed,
        engine_version(),
        report.slab_factor
    );
    let line = |label: &str, color: usize, f: &dyn Fn(&HopSample) -> f64| Series {
        label: label.into(),
        color,
        dashed: false,
        hollow: Vec::new(),
        joined: true,
        notes: Vec::new(),
        points: rec.rows.iter().map(|r| (r.time * 1e3, f(r), 0.0)).collect(),
    };
    let fig = Figure {
        stem: "velocity".into(),
        panels: vec![
            Panel {
                title: "Rover velocity (full rover)".into(),
                x_label: "time since torquer start (ms)".into(),
                y_label: "velocity (m/s)".into(),
                x_scale: XScale::Linear,
                series: vec![line("v_x", 0, &|r| r.vx), line("v_y", 1, &|r| r.vy)],
            },
            Panel {
                title: "Body spin and contacts".into(),
                x_label: "time since torquer start (ms)".into(),
                y_label: "ω_body (rad/s), contacts".into(),
                x_scale: XScale::Linear,
                series: vec![
                    line("ω_body", 2, &|r| r.omega),
                    line("contacts", 6, &|r| r.contacts as f64),
                ],
            },
        ],
        caption: caption.clone(),
    };
    render(&fig, &a.out)?;
    for (snap, name) in [
        (start, "snapshot_start"),
        (rec.peak, "snapshot_peak_sinkage"),
        (Some(end), "snapshot_release"),
    ] {
        if let Some(snap) = snap {
            draw_snapshot(&snap, &a.out.join(format!("{name}.png")), &caption)?;
        }
    }
    print!("{text}");
    println!("  wrote {}", a.out.display());
    Ok(ExitCode::SUCCESS)
}
