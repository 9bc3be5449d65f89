//! `host-tools law-check`: the contact law's forms against Chung & Ooi's test 5
//! ([`crate::law_check`]): a table of summed errors, a CSV and a figure.

use crate::law_check::{TEST5_FEM, TEST5_STICKING, test5_curve};
use crate::plot::{Figure, Panel, Series, XScale, render};
use hop_core::contact::tangential::TangentialModel;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `law-check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folder (`chung_ooi_test5.csv`, `chung_ooi_test5.png` and `.svg`).
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `law-check`.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    std::fs::create_dir_all(&a.out)?;
    let mut csv = format!(
        "# hopdem law-check: Chung & Ooi (2011) test 5, R omega'/(mu V_n) against V_t/(mu V_n); \
         steel-like sphere R 2.5 mm, E 200 GPa, nu 0.3, mu 0.4, e 1, V_n 5 m/s, dt t_c/400, wall of \
         the same material ({}, git {})\nincidence,fem",
        crate::scenario::engine_version(),
        crate::GIT_DESCRIBE
    );
    let mut series = vec![Series {
        label: "FEM (Maw, Barber & Fawcett)".into(),
        color: 0,
        dashed: false,
        points: TEST5_FEM.iter().map(|&(x, y)| (x, y, f64::NAN)).collect(),
        hollow: Vec::new(),
        joined: false,
        notes: Vec::new(),
    }];
    let mut curves = Vec::new();
    for (k, model) in TangentialModel::ALL.into_iter().enumerate() {
        let (ys, whole) = test5_curve(model, f64::INFINITY)?;
        let (_, sticking) = test5_curve(model, TEST5_STICKING)?;
        println!(
            "{:13} summed error {:5.1} % over the whole curve, {:5.1} % for V_t/(mu V_n) <= {TEST5_STICKING}",
            model.name(),
            100.0 * whole,
            100.0 * sticking
        );
        let _ = write!(csv, ",{}", model.name());
        series.push(Series {
            label: format!(
                "{} ({:.0} % / {:.0} %)",
                model.name(),
                100.0 * whole,
                100.0 * sticking
            ),
            color: k + 1,
            dashed: false,
            points: TEST5_FEM
                .iter()
                .zip(&ys)
                .map(|(&(x, _), &y)| (x, y, f64::NAN))
                .collect(),
            hollow: Vec::new(),
            joined: true,
            notes: Vec::new(),
        });
        curves.push(ys);
    }
    csv.push('\n');
    for (i, &(x, y)) in TEST5_FEM.iter().enumerate() {
        let _ = write!(csv, "{x},{y}");
        for c in &curves {
            let _ = write!(csv, ",{}", c[i]);
        }
        csv.push('\n');
    }
    crate::outfile::write_file(&a.out.join("chung_ooi_test5.csv"), csv.as_bytes())?;
    let fig = Figure {
        stem: "chung_ooi_test5".into(),
        panels: vec![Panel {
            title: "Chung & Ooi test 5: rebound spin of an elastic sphere".into(),
            x_label: "incidence V_t / (μ V_n)".into(),
            y_label: "rebound spin R ω′ / (μ V_n)".into(),
            x_scale: XScale::Linear,
            series,
        }],
        caption: format!(
            "legend: form (summed error whole curve / V_t/(μV_n) ≤ {TEST5_STICKING}); {} git {}",
            crate::scenario::engine_version(),
            crate::GIT_DESCRIBE
        ),
    };
    for p in render(&fig, &a.out)? {
        println!("wrote {}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}
