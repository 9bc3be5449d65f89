//! `host-tools compare-tables A B`: two tables of one grid side by side (a model choice
//! against another: tangential spring, rover shape, bed): per cell θ and v of each with
//! their standard errors s/√n, the difference, and whether it exceeds one combined
//! standard error √(se_A² + se_B²). Writes `comparison.md` (the table, with the mean
//! differences), `comparison.csv` and a figure of θ and v against μ per ω.

use crate::plot::{Figure, Panel, Series, XScale, render};
use crate::table_file::{LoadedTable, read_table};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `compare-tables`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The reference table (`table.bin`).
    pub a: PathBuf,
    /// The table compared with it, on the same axes.
    pub b: PathBuf,
    /// Name of A in the outputs.
    #[arg(long, default_value = "A")]
    pub a_name: String,
    /// Name of B in the outputs.
    #[arg(long, default_value = "B")]
    pub b_name: String,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// One cell of both tables.
struct Row {
    omega: f64,
    mu: f64,
    mu_r: f64,
    g: f64,
    /// (θ, se θ, v, se v) of A and of B; None where the cell is not a valid hop.
    a: Option<[f64; 4]>,
    b: Option<[f64; 4]>,
}

fn values(t: &LoadedTable, idx: [usize; 4]) -> Option<[f64; 4]> {
    let c = t.cell(idx);
    if c.validity != hop_core::table::Validity::Hop {
        return None;
    }
    let n = f64::from(c.seeds_used.max(1)).sqrt();
    Some([
        f64::from(c.theta_deg),
        f64::from(c.theta_spread_deg) / n,
        f64::from(c.speed_m_s),
        f64::from(c.speed_spread_m_s) / n,
    ])
}

/// Runs `compare-tables`.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let (ta, _) = read_table(&a.a)?;
    let (tb, _) = read_table(&a.b)?;
    let (va, vb) = (ta.axis_values(), tb.axis_values());
    if va != vb {
        anyhow::bail!(
            "{} and {} have different axes: a comparison needs the same grid",
            a.a.display(),
            a.b.display()
        );
    }
    let [no, nm, nr, ng] = ta.dims();
    let mut rows = Vec::new();
    for l in 0..ng {
        for k in 0..nr {
            for j in 0..nm {
                for i in 0..no {
                    rows.push(Row {
                        omega: va[0][i],
                        mu: va[1][j],
                        mu_r: va[2][k],
                        g: va[3][l],
                        a: values(&ta, [i, j, k, l]),
                        b: values(&tb, [i, j, k, l]),
                    });
                }
            }
        }
    }
    std::fs::create_dir_all(&a.out)?;
    let (an, bn) = (&a.a_name, &a.b_name);
    let mut md = format!(
        "| ω (rad/s) | μ | μ_r | g (m/s²) | θ {an} (°) | θ {bn} (°) | Δθ (°) | v {an} (m/s) | v {bn} (m/s) | Δv |\n\
         |---|---|---|---|---|---|---|---|---|---|\n"
    );
    let mut csv = format!(
        "# hopdem compare-tables: A = {} ({an}), B = {} ({bn}); se = spread/sqrt(seeds); git {}\n\
         omega_rad_s,mu,mu_r,g_m_s2,theta_a,se_theta_a,theta_b,se_theta_b,speed_a,se_speed_a,speed_b,se_speed_b\n",
        a.a.display(),
        a.b.display(),
        crate::GIT_DESCRIBE
    );
    let (mut dtheta, mut dv, mut both, mut beyond_theta, mut beyond_v) = (0.0, 0.0, 0, 0, 0);
    for r in &rows {
        let cellv = |v: Option<[f64; 4]>| v.map_or([f64::NAN; 4], |x| x);
        let (x, y) = (cellv(r.a), cellv(r.b));
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            r.omega, r.mu, r.mu_r, r.g, x[0], x[1], y[0], y[1], x[2], x[3], y[2], y[3]
        );
        let mark = |d: f64, se: f64| if d.abs() > se { " *" } else { "" };
        let (dt, dvr) = (y[0] - x[0], y[2] / x[2] - 1.0);
        let set = x[1].hypot(y[1]);
        let sev = x[3].hypot(y[3]);
        if r.a.is_some() && r.b.is_some() {
            both += 1;
            dtheta += dt;
            dv += dvr;
            beyond_theta += usize::from(dt.abs() > set);
            beyond_v += usize::from((y[2] - x[2]).abs() > sev);
        }
        let fmt = |v: f64, se: f64, d: usize| {
            if v.is_nan() {
                "—".to_string()
            } else {
                format!("{v:.d$} ± {se:.d$}")
            }
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.omega,
            r.mu,
            r.mu_r,
            r.g,
            fmt(x[0], x[1], 2),
            fmt(y[0], y[1], 2),
            if dt.is_nan() {
                "—".into()
            } else {
                format!("{dt:+.2}{}", mark(dt, set))
            },
            fmt(x[2], x[3], 4),
            fmt(y[2], y[3], 4),
            if dvr.is_nan() {
                "—".into()
            } else {
                format!("{:+.1} %{}", 100.0 * dvr, mark(y[2] - x[2], sev))
            },
        );
    }
    let summary = format!(
        "{both} cells valid in both; mean Δθ {:+.2}°, mean Δv {:+.1} %; beyond one combined \
         standard error (*): θ in {beyond_theta}, v in {beyond_v}",
        dtheta / both.max(1) as f64,
        100.0 * dv / both.max(1) as f64
    );
    let _ = writeln!(md, "\n{summary}.");
    crate::outfile::write_file(&a.out.join("comparison.md"), md.as_bytes())?;
    crate::outfile::write_file(&a.out.join("comparison.csv"), csv.as_bytes())?;
    // θ and v against μ, one curve per ω and table (the first μ_r and g).
    let curve = |t: usize, i: usize, what: usize| -> Vec<(f64, f64, f64)> {
        rows.iter()
            .filter(|r| r.omega == va[0][i] && r.mu_r == va[2][0] && r.g == va[3][0])
            .map(|r| {
                let v = if t == 0 { r.a } else { r.b };
                v.map_or((r.mu, f64::NAN, f64::NAN), |x| (r.mu, x[what], x[what + 1]))
            })
            .collect()
    };
    let panel = |what: usize, title: &str, y: &str| Panel {
        title: title.into(),
        x_label: "sand friction μ".into(),
        y_label: y.into(),
        x_scale: XScale::Linear,
        series: (0..no)
            .flat_map(|i| {
                [(0, an), (1, bn)].map(|(t, name)| Series {
                    label: format!("{name}, ω {}", va[0][i]),
                    color: i,
                    dashed: t == 1,
                    points: curve(t, i, what),
                    hollow: Vec::new(),
                    joined: true,
                    notes: Vec::new(),
                })
            })
            .collect(),
    };
    let fig = Figure {
        stem: "comparison".into(),
        panels: vec![
            panel(0, "hop angle θ (± standard error)", "θ from vertical (°)"),
            panel(2, "hop speed v (± standard error)", "v (m/s)"),
        ],
        caption: format!("{an} solid, {bn} dashed; {summary}"),
    };
    render(&fig, &a.out)?;
    println!("{summary}\nwrote {}", a.out.display());
    Ok(ExitCode::SUCCESS)
}
