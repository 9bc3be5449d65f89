//! `host-tools law-check`: the contact law's forms against Chung & Ooi's tests 5 and 6
//! ([`crate::law_check`]): for each test a table of summed errors, a CSV and a figure.

use crate::law_check::{LawCheck, TEST5, TEST6};
use crate::plot::{Figure, Panel, Series, XScale, render};
use hop_core::contact::tangential::TangentialModel;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `law-check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folder (`chung_ooi_test5.csv`, `.png`, `.svg` and the same for test 6).
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `law-check`.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    std::fs::create_dir_all(&a.out)?;
    // Test 6 spans two decades of x, most points below 3: a log axis shows them.
    check(&TEST5, XScale::Linear, &a.out)?;
    check(&TEST6, XScale::Log10, &a.out)?;
    Ok(ExitCode::SUCCESS)
}

/// The range of x a test calls its sticking part, in words.
fn sticking_range(t: &LawCheck) -> String {
    let x = t.x_short;
    match t.sticking {
        (lo, hi) if hi.is_infinite() => format!("{x} ≥ {lo}"),
        (lo, hi) if lo <= 0.0 => format!("{x} ≤ {hi}"),
        (lo, hi) => format!("{lo} ≤ {x} ≤ {hi}"),
    }
}

/// Runs test `t` for every tangential form: prints the summed errors, writes the CSV and
/// the figure (x drawn on `scale`) into `out`.
fn check(t: &LawCheck, scale: XScale, out: &Path) -> anyhow::Result<()> {
    let sx = |x: f64| if scale == XScale::Log10 { x.log10() } else { x };
    let sticking = sticking_range(t);
    println!(
        "Chung & Ooi test {}: {} against {}",
        t.number, t.ascii.1, t.ascii.0
    );
    let mut csv = format!(
        "# hopdem law-check: Chung & Ooi (2011) test {}, {} against {}; {} ({}, git {})\nx,reference",
        t.number,
        t.ascii.1,
        t.ascii.0,
        t.setting,
        crate::scenario::engine_version(),
        crate::GIT_DESCRIBE
    );
    let mut series = vec![Series {
        label: t.reference_label.into(),
        color: 0,
        dashed: false,
        points: t
            .reference
            .iter()
            .map(|&(x, y)| (sx(x), y, f64::NAN))
            .collect(),
        hollow: Vec::new(),
        joined: false,
        notes: Vec::new(),
    }];
    let mut curves = Vec::new();
    for (k, model) in TangentialModel::ALL.into_iter().enumerate() {
        let c = t.curve(model)?;
        println!(
            "{:13} summed error {:5.1} % over the whole curve, {:5.1} % for {sticking} (sticking), \
             {:5.1} % elsewhere",
            model.name(),
            100.0 * c.whole,
            100.0 * c.sticking,
            100.0 * c.sliding
        );
        let _ = write!(csv, ",{}", model.name());
        series.push(Series {
            label: format!(
                "{} ({:.0} % / {:.0} %)",
                model.name(),
                100.0 * c.whole,
                100.0 * c.sticking
            ),
            color: k + 1,
            dashed: false,
            points: t
                .reference
                .iter()
                .zip(&c.ys)
                .map(|(&(x, _), &y)| (sx(x), y, f64::NAN))
                .collect(),
            hollow: Vec::new(),
            joined: true,
            notes: Vec::new(),
        });
        curves.push(c.ys);
    }
    csv.push('\n');
    for (i, &(x, y)) in t.reference.iter().enumerate() {
        let _ = write!(csv, "{x},{y}");
        for c in &curves {
            let _ = write!(csv, ",{}", c[i]);
        }
        csv.push('\n');
    }
    crate::outfile::write_file(&out.join(format!("{}.csv", t.stem)), csv.as_bytes())?;
    let fig = Figure {
        stem: t.stem.into(),
        panels: vec![Panel {
            title: t.title.into(),
            x_label: t.x_label.into(),
            y_label: t.y_label.into(),
            x_scale: scale,
            series,
        }],
        caption: format!(
            "legend: form (summed error whole curve / {sticking}); {} git {}",
            crate::scenario::engine_version(),
            crate::GIT_DESCRIBE
        ),
    };
    for p in render(&fig, out)? {
        println!("wrote {}", p.display());
    }
    Ok(())
}
