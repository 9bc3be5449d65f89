//! `host-tools plan`: the onboard hop planner (`hop_core::planner`) on the host.

use crate::scenario::{check_omega, check_range};
use anyhow::Context;
use hop_core::planner::{
    Direction, FallbackReason, HopPlan, HopRequest, Limits, MuEstimate, Planner, RigidModel,
    Source, escape_speed,
};
use hop_core::table::{Axes, Provenance, TableView};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

/// Plan a hop with the onboard planner: given the table, the estimated sand friction, the
/// local gravity and the desired distance, pick the torquer speed ω and predict the hop.
///
/// Limits: |ω| ≤ `--omega-max` and hop speed ≤ `--escape-fraction` × the escape speed.
/// The escape speed is `--escape-speed`, else √(2 g R) from `--body-radius`; with
/// neither, there is NO escape-speed limit (the text output warns).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The table file (`table.bin`). A missing or bad table makes the planner fall back
    /// to the rigid-ground model, and the answer says so.
    #[arg(long)]
    pub table: PathBuf,
    /// Estimated sand friction μ.
    #[arg(long, allow_hyphen_values = true)]
    pub mu: f64,
    /// Standard deviation of the μ estimate (gives the range spread).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub mu_sigma: f64,
    /// Rolling friction μ_r (default: the table's middle value).
    #[arg(long = "mu-r", allow_hyphen_values = true)]
    pub mu_r: Option<f64>,
    /// Local gravity g, m/s².
    #[arg(long, allow_hyphen_values = true)]
    pub g: f64,
    /// Desired hop distance, m.
    #[arg(long, allow_hyphen_values = true)]
    pub distance: f64,
    /// Hop direction along x: +1 or -1.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true, value_parser = parse_direction)]
    pub direction: i8,
    /// Local escape speed, m/s; the hop stays below `--escape-fraction` of it. Default:
    /// computed from `--body-radius` if given, else no escape-speed limit.
    #[arg(long, allow_hyphen_values = true)]
    pub escape_speed: Option<f64>,
    /// Radius of the body, m: escape speed √(2 g R) when `--escape-speed` is not given.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "escape_speed")]
    pub body_radius: Option<f64>,
    /// Allowed fraction of the escape speed, in (0, 1].
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    pub escape_fraction: f64,
    /// Torquer |ω| limit, rad/s.
    #[arg(long, default_value_t = 2000.0, allow_hyphen_values = true)]
    pub omega_max: f64,
    /// Rigid-ground fallback coefficient c (hop speed per torquer speed, m/s per rad/s).
    /// Default: the first-order impulsive value for the DESIGN 2.7 rover at `--mu`.
    #[arg(long, allow_hyphen_values = true)]
    pub rigid_coefficient: Option<f64>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

fn parse_direction(s: &str) -> Result<i8, String> {
    match s {
        "+1" | "1" => Ok(1),
        "-1" => Ok(-1),
        _ => Err(format!("direction must be +1 or -1, not `{s}`")),
    }
}

/// The answer, as printed with `--json`.
#[derive(Clone, Debug, Serialize)]
pub struct PlanAnswer {
    /// Commanded torquer speed, rad/s (signed by direction).
    pub omega_rad_s: f64,
    /// Predicted hop angle from the vertical, degrees.
    pub theta_deg: f64,
    /// Predicted hop speed, m/s.
    pub speed_m_s: f64,
    /// Predicted horizontal launch velocity, m/s (+x positive).
    pub vx_m_s: f64,
    /// Predicted vertical launch velocity, m/s.
    pub vy_m_s: f64,
    /// Predicted ballistic range 2 |v_x| v_y / g, m.
    pub range_m: f64,
    /// Predicted flight time 2 v_y / g, s.
    pub flight_time_s: f64,
    /// Requested distance, m.
    pub requested_distance_m: f64,
    /// The limit the plan hit (`null` if none): `torquer-omega`, `escape-speed` or
    /// `table-coverage`.
    pub limited_by: Option<String>,
    /// `"table"` or `"rigid-fallback"`.
    pub source: String,
    /// Half the range spread over μ − σ, μ, μ + σ, m (`null` if a corner holds no hop).
    pub range_spread_m: Option<f64>,
    /// Shortest range over μ − σ, μ, μ + σ, m.
    pub range_low_m: Option<f64>,
    /// Longest range over μ − σ, μ, μ + σ, m.
    pub range_high_m: Option<f64>,
    /// True if μ ± σ was clamped to the table's μ range (or to μ ≥ 0).
    pub mu_clamped: Option<bool>,
    /// True if the range grows with ω over the table (always for the rigid model).
    pub monotone: bool,
    /// μ_r used (`null` if the table does not sweep it and none was given).
    pub mu_r: Option<f64>,
    /// Torquer |ω| limit applied, rad/s.
    pub omega_max_rad_s: f64,
    /// Escape speed used, m/s (`null`: no escape-speed limit).
    pub escape_speed_m_s: Option<f64>,
    /// Hop-speed cap = fraction × escape speed, m/s (`null`: none).
    pub max_speed_m_s: Option<f64>,
    /// Rigid-ground coefficient c of the fallback model, m/s per rad/s.
    pub rigid_coefficient: f64,
    /// Why the planner fell back, if it did.
    pub fallback_reason: Option<String>,
}

/// Runs `plan`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    // The physical quantities share the ranges of every other command (DESIGN §2.8).
    check_range("--mu", &hop_core::material::FRICTION, args.mu)?;
    check_range("--g", &hop_core::world::GRAVITY, args.g)?;
    if let Some(r) = args.mu_r {
        check_range("--mu-r", &hop_core::material::ROLLING_FRICTION, r)?;
    }
    check_omega("--omega-max", args.omega_max)?;
    if !(args.distance.is_finite() && args.distance > 0.0) {
        anyhow::bail!(
            "--distance must be a positive number, not {}",
            args.distance
        );
    }
    if !(args.mu_sigma.is_finite() && args.mu_sigma >= 0.0) {
        anyhow::bail!("--mu-sigma must be ≥ 0, not {}", args.mu_sigma);
    }
    let answer = compute(&args)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&answer)?);
    } else {
        print!("{}", render(&args, &answer));
    }
    Ok(ExitCode::SUCCESS)
}

/// Stand-in escape speed when there is no escape-speed limit: the cap is then never hit.
const NO_ESCAPE_LIMIT: f32 = f32::MAX;

fn positive_f32(name: &str, v: f64) -> anyhow::Result<f32> {
    let x = v as f32;
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else if v.is_finite() && v > 0.0 && x.is_infinite() {
        anyhow::bail!(
            "{name} {v:e} is out of range: it overflows f32 (the largest value is {:e})",
            f32::MAX
        )
    } else if v.is_finite() && v > 0.0 {
        anyhow::bail!(
            "{name} {v:e} is out of range: it is too small for f32 (the smallest positive value is {:e})",
            f32::from_bits(1)
        )
    } else {
        anyhow::bail!("{name} must be a positive number, not {v}")
    }
}

/// The escape speed, m/s, from the arguments (`None`: no limit).
fn escape_speed_of(args: &Args) -> anyhow::Result<Option<f32>> {
    match (args.escape_speed, args.body_radius) {
        (Some(v), _) => Ok(Some(positive_f32("--escape-speed", v)?)),
        (None, Some(r)) => {
            let r = positive_f32("--body-radius", r)?;
            let v = escape_speed(args.g as f32, r).with_context(|| {
                format!(
                    "cannot compute an escape speed from g = {} and R = {r}",
                    args.g
                )
            })?;
            Ok(Some(v))
        }
        (None, None) => Ok(None),
    }
}

/// A readable reason for a fallback.
fn reason_text(reason: &FallbackReason, read_error: Option<&str>) -> String {
    match (reason, read_error) {
        (_, Some(e)) => format!("no table: {e}"),
        (FallbackReason::NoTable, None) => "no table: the table is empty".to_owned(),
        (FallbackReason::Rejected(e), None) => format!("table rejected: {e}"),
    }
}

/// The table's middle μ_r value, if it sweeps μ_r.
fn middle_mu_r(axes: &Axes) -> Option<f32> {
    let v = axes.mu_r();
    (v.len() > 1).then(|| v[v.len() / 2])
}

/// Calls the onboard planner.
fn compute(args: &Args) -> anyhow::Result<PlanAnswer> {
    let omega_max = positive_f32("--omega-max", args.omega_max)?;
    let fraction = args.escape_fraction as f32;
    if !(fraction.is_finite() && fraction > 0.0 && fraction <= 1.0) {
        anyhow::bail!(
            "--escape-fraction must be in (0, 1], not {}",
            args.escape_fraction
        );
    }
    let escape = escape_speed_of(args)?;
    let limits = Limits::new(omega_max, escape.unwrap_or(NO_ESCAPE_LIMIT), fraction)
        .map_err(|e| anyhow::anyhow!("bad limits: {e}"))?;
    let rigid = match args.rigid_coefficient {
        Some(c) => RigidModel::new(positive_f32("--rigid-coefficient", c)?),
        None => {
            let p = Provenance::design_defaults();
            RigidModel::from_rover(
                p.rover_mass_kg,
                p.rover_side_m,
                p.wheel_inertia_kg_m2,
                args.mu as f32,
            )
        }
    }
    .map_err(|e| anyhow::anyhow!("bad rigid-ground model: {e}"))?;
    let bytes = std::fs::read(&args.table);
    let direction = if args.direction < 0 {
        Direction::Negative
    } else {
        Direction::Positive
    };

    let (plan, mu_r, reason) = {
        let (read_error, decoded) = match &bytes {
            Ok(b) => (None, Some(crate::table_file::decode_parts(b))),
            Err(e) => (
                Some(format!("cannot read {}: {e}", args.table.display())),
                None,
            ),
        };
        let planner = match &decoded {
            Some(Ok((d, cells))) => match TableView::new(&d.axes, &d.provenance, cells) {
                Ok(view) => Planner::new(view, rigid, limits),
                Err(e) => Planner::rigid_only(rigid, limits, FallbackReason::Rejected(e)),
            },
            Some(Err(e)) => Planner::rigid_only(rigid, limits, FallbackReason::Rejected(*e)),
            None => Planner::rigid_only(rigid, limits, FallbackReason::NoTable),
        };
        let mu_r = args.mu_r.map(|r| r as f32).or_else(|| match &decoded {
            Some(Ok((d, _))) => middle_mu_r(&d.axes),
            _ => None,
        });
        let req = HopRequest {
            mu: MuEstimate {
                mu: args.mu as f32,
                sigma: args.mu_sigma as f32,
            },
            mu_r,
            g_m_s2: args.g as f32,
            distance_m: args.distance as f32,
            direction,
        };
        let reason = match planner.source() {
            Source::Table => None,
            Source::RigidFallback { reason } => Some(reason_text(&reason, read_error.as_deref())),
        };
        (planner.plan(&req), mu_r, reason)
    };
    let plan: HopPlan = plan.map_err(|e| {
        anyhow::anyhow!(
            "no plan for a {} m hop ({}): {e}",
            args.distance,
            reason.as_deref().unwrap_or("from the table")
        )
    })?;
    let spread = plan.range_spread;
    Ok(PlanAnswer {
        omega_rad_s: f64::from(plan.omega_rad_s),
        theta_deg: f64::from(plan.theta_deg),
        speed_m_s: f64::from(plan.speed_m_s),
        vx_m_s: f64::from(plan.vx_m_s),
        vy_m_s: f64::from(plan.vy_m_s),
        range_m: f64::from(plan.range_m),
        flight_time_s: f64::from(plan.flight_time_s),
        requested_distance_m: args.distance,
        limited_by: plan.limited_by.map(|l| l.name().to_owned()),
        source: plan.source.name().to_owned(),
        range_spread_m: spread.map(|s| f64::from(s.high_m - s.low_m) / 2.0),
        range_low_m: spread.map(|s| f64::from(s.low_m)),
        range_high_m: spread.map(|s| f64::from(s.high_m)),
        mu_clamped: spread.map(|s| s.mu_clamped),
        monotone: plan.monotone,
        mu_r: mu_r.map(f64::from),
        omega_max_rad_s: f64::from(limits.omega_max_rad_s()),
        escape_speed_m_s: escape.map(f64::from),
        max_speed_m_s: escape.map(|_| f64::from(limits.max_speed_m_s())),
        rigid_coefficient: f64::from(rigid.speed_per_omega()),
        fallback_reason: reason,
    })
}

/// The readable answer.
pub fn render(args: &Args, a: &PlanAnswer) -> String {
    let mut s = format!(
        "hop of {} m in the {} direction, μ = {}{}, g = {} m/s²\n",
        args.distance,
        if args.direction > 0 { "+x" } else { "−x" },
        args.mu,
        if args.mu_sigma > 0.0 {
            format!(" ± {}", args.mu_sigma)
        } else {
            String::new()
        },
        args.g
    );
    s.push_str(&format!("  command    ω = {:.1} rad/s\n", a.omega_rad_s));
    s.push_str(&format!(
        "  predicted  θ = {:.2}° from vertical, v = {:.4} m/s (v_x = {:.4}, v_y = {:.4})\n",
        a.theta_deg, a.speed_m_s, a.vx_m_s, a.vy_m_s
    ));
    let spread = match (a.range_low_m, a.range_high_m, a.range_spread_m) {
        (Some(lo), Some(hi), Some(r)) if args.mu_sigma > 0.0 => format!(
            " ± {r:.3} (μ ± σ: {lo:.3} … {hi:.3} m{})",
            if a.mu_clamped == Some(true) {
                ", μ ± σ clamped"
            } else {
                ""
            }
        ),
        (None, None, None) if args.mu_sigma > 0.0 => {
            " (no spread: a corner at μ ± σ holds no hop)".to_owned()
        }
        _ => String::new(),
    };
    s.push_str(&format!(
        "             range {:.3} m{}, flight time {:.1} s\n",
        a.range_m, spread, a.flight_time_s
    ));
    s.push_str(&format!(
        "  source     {}{}\n",
        a.source,
        a.fallback_reason
            .as_ref()
            .map_or(String::new(), |r| format!(" ({r})"))
    ));
    s.push_str(&format!(
        "  limits     |ω| ≤ {} rad/s, {}\n",
        a.omega_max_rad_s,
        match (a.max_speed_m_s, a.escape_speed_m_s) {
            (Some(cap), Some(esc)) => format!(
                "v ≤ {cap:.4} m/s ({} × escape {esc:.4} m/s)",
                args.escape_fraction
            ),
            _ => "WARNING: no escape-speed limit (give --escape-speed or --body-radius)".to_owned(),
        }
    ));
    match &a.limited_by {
        Some(l) => s.push_str(&format!(
            "  LIMITED    by {l}: the hop is shorter than requested ({:.3} of {} m)\n",
            a.range_m, a.requested_distance_m
        )),
        None => s.push_str("  limited by none\n"),
    }
    s
}
