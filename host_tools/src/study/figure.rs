//! The patch study's figure: each candidate's worst θ and v differences against its
//! RAM, one series per bed family.

use super::{Comparison, Criteria};
use crate::plot::{DATA_COLORS, Figure, Panel, REF_COLOR, Series, XScale};
use std::collections::BTreeMap;

pub(crate) fn figure(rows: &[Comparison], c: &Criteria, reference: &str) -> Figure {
    // One series per (coarse-graining, substrate, width, inlay, level fill): along it, more
    // spheres = a deeper bed.
    type SeriesKey = (u64, u64, u64, bool, bool);
    let mut groups: BTreeMap<SeriesKey, Vec<&Comparison>> = BTreeMap::new();
    for r in rows {
        let f = &r.footprint;
        groups
            .entry((
                f.coarse_grain.to_bits(),
                f.layout.substrate_grain().to_bits(),
                f.width_m.to_bits(),
                f.layout.is_inlaid(),
                f.layout.is_level(),
            ))
            .or_default()
            .push(r);
    }
    // x: log10 of the world's KiB (the candidates span 60 KiB to over 1 MiB).
    let x = |r: &Comparison| (r.footprint.target_world_bytes as f64 / 1024.0).log10();
    let mut theta = Vec::new();
    let mut speed = Vec::new();
    for (i, (_, mut g)) in groups.into_iter().enumerate() {
        g.sort_by(|a, b| x(a).total_cmp(&x(b)));
        // A candidate of one seed has no seed mean: drawn hollow.
        let one_seed: Vec<usize> = (0..g.len()).filter(|&k| g[k].seeds < 2).collect();
        let f = &g[0].footprint;
        // A curve only where the beds differ in depth alone (the same fine layer, or none):
        // graded beds of different fine layers are separate designs, not a curve.
        let joined = g
            .iter()
            .all(|r| r.footprint.layout.surface_count() == f.layout.surface_count());
        let color = DATA_COLORS[i % DATA_COLORS.len()];
        // Each point says which bed it is: spheres (fine ones) and seeds.
        let notes: Vec<(usize, String)> = g
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let fine = match r.footprint.layout.surface_count() {
                    0 => String::new(),
                    s => format!("/{s}"),
                };
                (k, format!("{}{fine}, {}s", r.footprint.spheres, r.seeds))
            })
            .collect();
        let label = if f.layout.substrate_grain() > 1.0 {
            format!(
                "{}× sand {} {}× substrate, {} m box",
                f.coarse_grain,
                match (f.layout.is_inlaid(), f.layout.is_level()) {
                    (true, true) => "poured level, inlaid in",
                    (true, false) => "inlaid in",
                    (false, true) => "poured level on",
                    (false, false) => "on",
                },
                f.layout.substrate_grain(),
                f.width_m
            )
        } else {
            format!("{}× sand, {} m box", f.coarse_grain, f.width_m)
        };
        theta.push(Series {
            label: label.clone(),
            color,
            dashed: false,
            points: g
                .iter()
                .map(|r| (x(r), r.max_abs_dtheta_deg, f64::NAN))
                .collect(),
            hollow: one_seed.clone(),
            joined,
            notes: notes.clone(),
        });
        speed.push(Series {
            label,
            color,
            dashed: false,
            points: g
                .iter()
                .map(|r| (x(r), 100.0 * r.max_abs_dspeed_rel, f64::NAN))
                .collect(),
            hollow: one_seed,
            joined,
            notes,
        });
    }
    let budget_x = (c.world_budget_bytes as f64 / 1024.0).log10();
    let (x_lo, x_hi) = rows
        .iter()
        .map(x)
        .fold((budget_x, budget_x), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let line = |label: &str, y: f64| Series {
        label: label.into(),
        color: REF_COLOR,
        dashed: true,
        points: vec![(x_lo, y, f64::NAN), (x_hi, y, f64::NAN)],
        hollow: vec![],
        joined: true,
        notes: vec![],
    };
    let budget = |top: f64| Series {
        label: format!("RAM budget {:.0} KiB", c.world_budget_bytes as f64 / 1024.0),
        color: 6,
        dashed: true,
        points: vec![(budget_x, 0.0, f64::NAN), (budget_x, top, f64::NAN)],
        hollow: vec![],
        joined: true,
        notes: vec![],
    };
    let top_t = rows
        .iter()
        .map(|r| r.max_abs_dtheta_deg)
        .fold(c.theta_tol_deg, f64::max);
    let top_v = rows
        .iter()
        .map(|r| 100.0 * r.max_abs_dspeed_rel)
        .fold(100.0 * c.speed_tol, f64::max);
    theta.push(line(
        &format!("tolerance {}°", c.theta_tol_deg),
        c.theta_tol_deg,
    ));
    theta.push(budget(top_t));
    speed.push(line(
        &format!("tolerance {:.0} %", 100.0 * c.speed_tol),
        100.0 * c.speed_tol,
    ));
    speed.push(budget(top_v));
    Figure {
        stem: "patch_study".into(),
        panels: vec![
            Panel {
                title: format!("hop angle: worst cell vs the {reference} bed"),
                x_label: "patch world on target (f32), KiB (log)".into(),
                y_label: "max |θ − θ_ref| (°)".into(),
                x_scale: XScale::Log10,
                series: theta,
            },
            Panel {
                title: format!("hop speed: worst cell vs the {reference} bed"),
                x_label: "patch world on target (f32), KiB (log)".into(),
                y_label: "max |v − v_ref| / v_ref (%)".into(),
                x_scale: XScale::Log10,
                series: speed,
            },
        ],
        caption: format!(
            "host-tools patch-study, {} {}: seed means per cell over the quick grid; {} candidate{}, {}",
            crate::scenario::engine_version(),
            crate::GIT_DESCRIBE,
            rows.len(),
            if rows.len() == 1 { "" } else { "s" },
            seeds_caption(rows)
        ),
    }
}

/// The figure caption's seed counts: "2 seeds each", or the range and the hollow marker.
pub(crate) fn seeds_caption(rows: &[Comparison]) -> String {
    let lo = rows.iter().map(|r| r.seeds).min().unwrap_or(0);
    let hi = rows.iter().map(|r| r.seeds).max().unwrap_or(0);
    let range = if lo == hi {
        format!("{lo} seeds each")
    } else {
        format!("{lo}–{hi} seeds per candidate")
    };
    if lo < 2 {
        format!("{range} (hollow: one seed)")
    } else {
        range
    }
}
