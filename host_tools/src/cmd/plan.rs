//! `host-tools plan`.

use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

/// Plan a hop with the onboard planner: given the table, the estimated sand friction, the
/// local gravity and the desired distance, pick the torquer speed ω and predict the hop.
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
    #[arg(long, default_value_t = 0.0)]
    pub mu_sigma: f64,
    /// Rolling friction μ_r (default: the table's middle value).
    #[arg(long = "mu-r")]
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
    /// Local escape speed, m/s; the hop stays below a safe fraction of it.
    #[arg(long)]
    pub escape_speed: Option<f64>,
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
    /// Predicted ballistic range 2 v_x v_y / g, m.
    pub range_m: f64,
    /// Predicted flight time 2 v_y / g, s.
    pub flight_time_s: f64,
    /// The limit the plan hit (`null` if none).
    pub limited_by: Option<String>,
    /// `"table"` or `"rigid-fallback"`.
    pub source: String,
    /// Range spread implied by the μ uncertainty, m (if given).
    pub range_spread_m: Option<f64>,
    /// Why the planner fell back, if it did.
    pub fallback_reason: Option<String>,
}

/// Runs `plan`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    for (name, v) in [
        ("--mu", args.mu),
        ("--g", args.g),
        ("--distance", args.distance),
    ] {
        if !(v.is_finite() && v > 0.0) {
            anyhow::bail!("{name} must be a positive number, not {v}");
        }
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

/// Calls the onboard planner.
fn compute(_args: &Args) -> anyhow::Result<PlanAnswer> {
    anyhow::bail!(
        "the onboard planner (hop_core::planner) is not in this build yet; `host-tools plan` \
         will call it once it lands"
    )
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
        "  predicted  θ = {:.2}° from vertical, v = {:.4} m/s\n",
        a.theta_deg, a.speed_m_s
    ));
    s.push_str(&format!(
        "             range {:.3} m{}, flight time {:.1} s\n",
        a.range_m,
        a.range_spread_m
            .map_or(String::new(), |r| format!(" ± {r:.3}")),
        a.flight_time_s
    ));
    s.push_str(&format!(
        "  source     {}{}\n",
        a.source,
        a.fallback_reason
            .as_ref()
            .map_or(String::new(), |r| format!(" ({r})"))
    ));
    if let Some(l) = &a.limited_by {
        s.push_str(&format!(
            "  LIMITED    by {l}: the hop is shorter than requested\n"
        ));
    }
    s
}
