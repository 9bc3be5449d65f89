//! The study's figures from a table, as PNG and SVG.
//!
//! Text is drawn with DejaVu Sans compiled into the binary (the `dejavu` crate, plotters'
//! `ab_glyph` feature), so PNGs show their labels on a machine without fonts or
//! fontconfig.

use crate::table_file::LoadedTable;
use anyhow::{Context, anyhow};
use hop_core::table::{Cell, Validity};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// One curve: points `(x, y, spread)`; a NaN `y` is a gap (invalid cell).
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Colour index.
    pub color: usize,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// The points. A NaN spread draws no error bar.
    pub points: Vec<(f64, f64, f64)>,
    /// Indices of points drawn hollow (mixed cells: not every seed hopped).
    pub hollow: Vec<usize>,
    /// Points joined by a line (false: markers only, for points that are not a curve).
    pub joined: bool,
    /// Short texts drawn beside points: (point index, text).
    pub notes: Vec<(usize, String)>,
}

/// How x tick labels read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XScale {
    /// The value.
    Linear,
    /// x holds log₁₀ of the value; ticks read `1e-4`.
    Log10,
}

/// One chart.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// x axis label with unit.
    pub x_label: String,
    /// y axis label with unit.
    pub y_label: String,
    /// x scale.
    pub x_scale: XScale,
    /// Curves.
    pub series: Vec<Series>,
}

/// A figure: one or two panels side by side and a caption under them.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File stem (`theta_vs_mu` → `theta_vs_mu.png`, `theta_vs_mu.svg`).
    pub stem: String,
    /// Panels.
    pub panels: Vec<Panel>,
    /// The caption (provenance): one or more lines, split at `\n`.
    pub caption: String,
}

const COLORS: [RGBColor; 11] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(0, 0, 0),
    RGBColor(117, 60, 170),
    RGBColor(140, 90, 40),
    RGBColor(190, 30, 70),
];
/// Colour index of reference (rigid-ground) curves: black.
pub const REF_COLOR: usize = 7;
/// Colour indices for data series, distinct from grey (6) and the reference's black.
pub const DATA_COLORS: [usize; 9] = [0, 1, 2, 3, 4, 5, 8, 9, 10];

const WIDTH: u32 = 1100;
const HEIGHT: u32 = 720;
const CAPTION_H: u32 = 34;
/// Height of each further caption line (px).
const CAPTION_LINE: u32 = 19;

pub(crate) fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Cannot fail for the font the crate ships; if it did, text would be missing and
        // the figure still drawn.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Draws a figure to `dir/stem.png` and `dir/stem.svg`; returns both paths.
pub fn render(fig: &Figure, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    register_fonts();
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let width = if fig.panels.len() > 1 {
        WIDTH * 3 / 2
    } else {
        WIDTH
    };
    let png = dir.join(format!("{}.png", fig.stem));
    let svg = dir.join(format!("{}.svg", fig.stem));
    write_png(&png, (width, HEIGHT), |root| {
        draw(root, fig).with_context(|| format!("drawing {}", png.display()))
    })?;
    crate::outfile::write_with(&svg, |tmp| {
        let root = SVGBackend::new(tmp, (width, HEIGHT)).into_drawing_area();
        draw(&root, fig).with_context(|| format!("drawing {}", svg.display()))?;
        root.present()
            .map_err(|e| anyhow!("writing {}: {e}", svg.display()))
    })?;
    Ok(vec![png, svg])
}

/// Draws a `size` (width, height) picture with `paint` into an RGB buffer and writes it to
/// `path` as an 8-bit RGB PNG (the `png` crate's encoder; through
/// [`crate::outfile::write_file`]).
pub(crate) fn write_png(
    path: &Path,
    size: (u32, u32),
    paint: impl for<'b> FnOnce(&DrawingArea<BitMapBackend<'b>, Shift>) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let (w, h) = size;
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        paint(&root)?;
        root.present()
            .map_err(|e| anyhow!("drawing {}: {e}", path.display()))?;
    }
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder
        .write_header()
        .with_context(|| format!("encoding {}", path.display()))?;
    writer
        .write_image_data(&rgb)
        .with_context(|| format!("encoding {}", path.display()))?;
    writer
        .finish()
        .with_context(|| format!("encoding {}", path.display()))?;
    crate::outfile::write_file(path, &bytes)
}

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("{e}")
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure) -> anyhow::Result<()> {
    root.fill(&WHITE).map_err(err)?;
    let (_, h) = root.dim_in_pixel();
    let lines = fig.caption.lines().count().max(1) as u32;
    let caption_h = CAPTION_H + CAPTION_LINE * (lines - 1);
    let (top, bottom) = root.split_vertically(h.saturating_sub(caption_h));
    for (k, line) in fig.caption.lines().enumerate() {
        bottom
            .draw(&Text::new(
                line.to_string(),
                (12, 8 + (CAPTION_LINE as i32) * k as i32),
                ("sans-serif", 15).into_font().color(&RGBColor(60, 60, 60)),
            ))
            .map_err(err)?;
    }
    let areas = top.split_evenly((1, fig.panels.len().max(1)));
    for (area, panel) in areas.iter().zip(&fig.panels) {
        draw_panel(area, panel)?;
    }
    Ok(())
}

fn range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * hi.abs().max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - d, hi + d);
    }
    (lo, hi)
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> anyhow::Result<()> {
    let (x0, x1) = range(p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0)));
    let (y0, y1) = range(p.series.iter().flat_map(|s| {
        s.points.iter().flat_map(|&(_, y, sp)| {
            let sp = if sp.is_finite() { sp } else { 0.0 };
            [y - sp, y + sp]
        })
    }));
    // Room on the right for the notes beside the last points.
    let has_notes = p.series.iter().any(|s| !s.notes.is_empty());
    let xpad = (x1 - x0) * 0.04;
    let xpad_right = if has_notes { (x1 - x0) * 0.12 } else { xpad };
    let ypad = (y1 - y0) * 0.08;
    let y_lo = if y0 >= 0.0 && y0 - ypad < 0.0 {
        0.0
    } else {
        y0 - ypad
    };
    // Room above the data for the legend, so that it hides no point: its rows (one per
    // series, ≈ 24 px each at its 16 px font, plus the border) as a part of the plot's
    // height (the area less caption, margins and x labels).
    let plot_px = (f64::from(area.dim_in_pixel().1) - 24.0 - 28.0 - 52.0).max(100.0);
    let legend_part = ((p.series.len() as f64 * 24.0 + 16.0) / plot_px).min(0.6);
    let y_top = y_lo + (y1 + ypad - y_lo) / (1.0 - legend_part);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 24))
        .margin(14)
        .x_label_area_size(52)
        .y_label_area_size(78)
        .build_cartesian_2d((x0 - xpad)..(x1 + xpad_right), y_lo..y_top)
        .map_err(err)?;
    let log = p.x_scale == XScale::Log10;
    // Log axes: one tick per decade, labelled `1e-4`; within one decade, five ticks
    // labelled with three significant digits (`141`, `178`, `224`).
    let decades = x1.floor() - x0.ceil();
    let x_ticks = if !log {
        8
    } else if decades >= 1.0 {
        (decades as usize + 1).clamp(2, 12)
    } else {
        5
    };
    let fmt_x = move |x: &f64| {
        if !log {
            format!("{}", (x * 1e6).round() / 1e6)
        } else if decades >= 1.0 {
            format!("{:.0e}", 10f64.powf(*x))
        } else {
            three_significant(10f64.powf(*x))
        }
    };
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .axis_desc_style(("sans-serif", 19))
        .label_style(("sans-serif", 15))
        .x_label_formatter(&fmt_x)
        .x_labels(x_ticks)
        .y_labels(8)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    // Pixel boxes of the point notes drawn so far, so that the next avoids them.
    let mut placed: Vec<[i32; 4]> = Vec::new();
    for s in &p.series {
        let color = COLORS[s.color % COLORS.len()];
        let style = ShapeStyle::from(&color).stroke_width(2);
        // Contiguous runs of valid points, so that an invalid cell is a gap.
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for &(x, y, _) in &s.points {
            if y.is_finite() {
                if let Some(r) = runs.last_mut() {
                    r.push((x, y));
                }
            } else if runs.last().is_some_and(|r| !r.is_empty()) {
                runs.push(Vec::new());
            }
        }
        let mut labelled = false;
        let joined = s.joined || s.dashed;
        for run in runs.iter().filter(|r| !r.is_empty()) {
            // A markers-only series draws an empty line, which carries its legend entry.
            let line = if joined { run.clone() } else { Vec::new() };
            let anno = if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(line, 10, 6, style))
                    .map_err(err)?
            } else {
                chart
                    .draw_series(LineSeries::new(line, style))
                    .map_err(err)?
            };
            if !labelled {
                let dashed = s.dashed;
                anno.label(s.label.as_str()).legend(move |(x, y)| {
                    if dashed {
                        PathElement::new(vec![(x, y), (x + 8, y)], style)
                    } else {
                        PathElement::new(vec![(x, y), (x + 22, y)], style)
                    }
                });
                labelled = true;
            }
        }
        if !s.dashed {
            // Markers: filled, or hollow (white with a coloured ring) for `hollow` points.
            let finite = s.points.iter().enumerate().filter(|(_, q)| q.1.is_finite());
            chart
                .draw_series(finite.flat_map(|(i, &(x, y, _))| {
                    if s.hollow.contains(&i) {
                        vec![
                            Circle::new((x, y), 5, WHITE.filled()),
                            Circle::new((x, y), 5, color.stroke_width(2)),
                        ]
                    } else {
                        vec![Circle::new((x, y), 4, color.filled())]
                    }
                }))
                .map_err(err)?;
        }
        let font = ("sans-serif", 13).into_font().color(&color);
        let mut texts = Vec::new();
        for (i, text) in &s.notes {
            let Some(&(x, y, _)) = s.points.get(*i).filter(|q| q.1.is_finite()) else {
                continue;
            };
            let at = chart.backend_coord(&(x, y));
            let offset = note_offset(at, text, &mut placed);
            texts.push(EmptyElement::at((x, y)) + Text::new(text.clone(), offset, font.clone()));
        }
        chart.draw_series(texts).map_err(err)?;
        chart
            .draw_series(
                s.points
                    .iter()
                    .filter(|q| q.1.is_finite() && q.2.is_finite() && q.2 > 0.0)
                    .map(|&(x, y, sp)| ErrorBar::new_vertical(x, y - sp, y, y + sp, style, 8)),
            )
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 16))
        .border_style(RGBColor(150, 150, 150))
        .background_style(WHITE.mix(0.85))
        .position(legend_corner(p, (x0, x1), (y_lo, y1 + ypad)))
        .draw()
        .map_err(err)?;
    Ok(())
}

/// Where a point's note goes, relative to the point at pixel `at`: the first of a few
/// places (above right, below right, higher, lower) whose box (≈ 7 px per character,
/// 14 px high at the notes' 13 px font) overlaps no note in `placed`; the box is added.
fn note_offset(at: (i32, i32), text: &str, placed: &mut Vec<[i32; 4]>) -> (i32, i32) {
    let w = 7 * text.chars().count() as i32;
    let boxed = |(dx, dy): (i32, i32)| [at.0 + dx, at.1 + dy, at.0 + dx + w, at.1 + dy + 14];
    let overlaps =
        |a: &[i32; 4], b: &[i32; 4]| a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
    let tries = [
        (7, -16),
        (7, 4),
        (7, -32),
        (7, 20),
        (-w - 7, -16),
        (-w - 7, 4),
    ];
    let offset = tries
        .into_iter()
        .find(|&o| !placed.iter().any(|p| overlaps(p, &boxed(o))))
        .unwrap_or(tries[0]);
    placed.push(boxed(offset));
    offset
}

/// `v` rounded to three significant digits, without exponent (`141`, `0.0125`).
fn three_significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = 2 - v.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits);
    let r = (v * scale).round() / scale;
    format!("{:.*}", digits.max(0) as usize, r)
}

/// The upper corner whose quarter of the chart holds fewer data points (the legend goes
/// there, so it hides as little as possible).
fn legend_corner(p: &Panel, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> SeriesLabelPosition {
    let (xm, ym) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (mut left, mut right) = (0usize, 0usize);
    for s in p.series.iter().filter(|s| !s.dashed) {
        for &(x, _, _) in s.points.iter().filter(|q| q.1.is_finite() && q.1 > ym) {
            if x < xm {
                left += 1;
            } else {
                right += 1;
            }
        }
    }
    if right < left {
        SeriesLabelPosition::UpperRight
    } else {
        SeriesLabelPosition::UpperLeft
    }
}

/// Rigid-ground hop speed for (ω, μ), if this build has the rigid-ground model.
fn rigid_speed(_omega: f64, _mu: f64) -> Option<f64> {
    // hop_core's rigid-ground reference (DESIGN §2.6) is not in this build yet.
    None
}

/// Picks at most `max` indices out of `n`, evenly, including both ends.
fn pick(n: usize, max: usize) -> Vec<usize> {
    if n <= max {
        return (0..n).collect();
    }
    let mut v: Vec<usize> = (0..max).map(|i| i * (n - 1) / (max - 1)).collect();
    v.dedup();
    v
}

/// The figures a table's axes support, each a pure function of the table.
pub fn figures(t: &LoadedTable) -> (Vec<Figure>, Vec<String>) {
    let [om, mu, mur, gv] = t.axis_values();
    let [no, nm, nr, ng] = t.dims();
    let pv = &t.provenance;
    let omegas = pick(no, 6);
    let kr = nr / 2;
    let lg = 0;
    let jm = nm / 2;
    let (mu_r, g, mu_mid) = (mur[kr], gv[lg], mu[jm]);
    let caption = format!(
        "{} · scenario {:016x} · bed {} spheres · {} seeds/cell\npoints: seed means, bars ±1 s.d., hollow: mixed cell · host-tools {} ({})",
        t.engine(),
        pv.scenario_hash,
        pv.bed_spheres,
        pv.seeds_per_cell,
        env!("CARGO_PKG_VERSION"),
        crate::GIT_DESCRIBE
    );
    let has = |c: &Cell| c.validity.has_values();
    // One series per ω along one axis: `at(i, n)` gives the cell index of point n.
    let per_omega = |xs: &[f64],
                     at: &dyn Fn(usize, usize) -> [usize; 4],
                     f: &dyn Fn(&Cell) -> (f64, f64)|
     -> Vec<Series> {
        omegas
            .iter()
            .enumerate()
            .map(|(ci, &i)| {
                let cells: Vec<&Cell> = (0..xs.len()).map(|n| t.cell(at(i, n))).collect();
                Series {
                    label: format!("ω = {} rad/s", om[i]),
                    color: ci,
                    dashed: false,
                    points: cells
                        .iter()
                        .zip(xs)
                        .map(|(c, &x)| {
                            if has(c) {
                                let (y, sp) = f(c);
                                (x, y, sp)
                            } else {
                                (x, f64::NAN, f64::NAN)
                            }
                        })
                        .collect(),
                    hollow: cells
                        .iter()
                        .enumerate()
                        .filter(|(_, c)| c.validity == Validity::Mixed)
                        .map(|(n, _)| n)
                        .collect(),
                    joined: true,
                    notes: Vec::new(),
                }
            })
            .collect()
    };
    let theta = |c: &Cell| (f64::from(c.theta_deg), f64::from(c.theta_spread_deg));
    let speed = |c: &Cell| (f64::from(c.speed_m_s), f64::from(c.speed_spread_m_s));
    let vx = |c: &Cell| (f64::from(c.vx_m_s), f64::NAN);
    let vy = |c: &Cell| (f64::from(c.vy_m_s), f64::NAN);
    let ratio = |c: &Cell| (f64::from(c.vx_m_s) / f64::from(c.vy_m_s), f64::NAN);
    let along_mu = |i: usize, j: usize| [i, j, kr, lg];
    let reference = |label: &str, pts: Vec<(f64, f64, f64)>| Series {
        label: label.into(),
        color: REF_COLOR,
        dashed: true,
        points: pts,
        hollow: Vec::new(),
        joined: true,
        notes: Vec::new(),
    };
    let mut figs = Vec::new();
    let mut skipped = Vec::new();

    if nm >= 2 {
        let slice = format!("μ_r = {mu_r}, g = {g} m/s²");
        let atan_mu = crate::sweep::axis::linspace(mu[0], mu[nm - 1], 50)
            .into_iter()
            .map(|m| (m, m.atan().to_degrees(), f64::NAN))
            .collect::<Vec<_>>();
        let mut theta_series = per_omega(&mu, &along_mu, &theta);
        theta_series.push(reference("rigid ground: θ = atan μ", atan_mu));
        figs.push(Figure {
            stem: "theta_vs_mu".into(),
            panels: vec![Panel {
                title: format!("Hop angle against sand friction ({slice})"),
                x_label: "sand friction μ".into(),
                y_label: "hop angle θ from vertical (deg)".into(),
                x_scale: XScale::Linear,
                series: theta_series.clone(),
            }],
            caption: caption.clone(),
        });
        let mut speed_series = per_omega(&mu, &along_mu, &speed);
        let mut rigid_note = "";
        for (ci, &i) in omegas.iter().enumerate() {
            let pts: Vec<(f64, f64, f64)> = mu
                .iter()
                .filter_map(|&m| rigid_speed(om[i], m).map(|v| (m, v, f64::NAN)))
                .collect();
            if pts.is_empty() {
                rigid_note = "; no rigid-ground speed in this build";
            } else {
                let mut r = reference(&format!("rigid ground, ω = {} rad/s", om[i]), pts);
                r.color = ci;
                speed_series.push(r);
            }
        }
        figs.push(Figure {
            stem: "speed_vs_mu".into(),
            panels: vec![Panel {
                title: format!("Hop speed against sand friction ({slice}){rigid_note}"),
                x_label: "sand friction μ".into(),
                y_label: "hop speed v (m/s)".into(),
                x_scale: XScale::Linear,
                series: speed_series,
            }],
            caption: caption.clone(),
        });
        figs.push(Figure {
            stem: "vxvy_vs_mu".into(),
            panels: vec![
                Panel {
                    title: format!("Horizontal launch velocity ({slice})"),
                    x_label: "sand friction μ".into(),
                    y_label: "v_x (m/s)".into(),
                    x_scale: XScale::Linear,
                    series: per_omega(&mu, &along_mu, &vx),
                },
                Panel {
                    title: format!("Vertical launch velocity ({slice})"),
                    x_label: "sand friction μ".into(),
                    y_label: "v_y (m/s)".into(),
                    x_scale: XScale::Linear,
                    series: per_omega(&mu, &along_mu, &vy),
                },
            ],
            caption: caption.clone(),
        });
        let mut ratio_series = per_omega(&mu, &along_mu, &ratio);
        ratio_series.push(reference(
            "rigid ground: v_x / v_y = μ",
            mu.iter().map(|&m| (m, m, f64::NAN)).collect(),
        ));
        figs.push(Figure {
            stem: "sand_vs_rigid".into(),
            panels: vec![
                Panel {
                    title: format!("θ on sand and on rigid ground ({slice})"),
                    x_label: "friction μ".into(),
                    y_label: "hop angle θ (deg)".into(),
                    x_scale: XScale::Linear,
                    series: theta_series,
                },
                Panel {
                    title: "Launch ratio v_x / v_y on sand and on rigid ground".into(),
                    x_label: "friction μ".into(),
                    y_label: "v_x / v_y (1)".into(),
                    x_scale: XScale::Linear,
                    series: ratio_series,
                },
            ],
            caption: caption.clone(),
        });
    } else {
        skipped.push(
            "θ, v, v_x, v_y against μ and sand against rigid ground: the table has one μ value"
                .into(),
        );
    }

    if nr >= 2 {
        figs.push(Figure {
            stem: "theta_vs_mu_r".into(),
            panels: vec![Panel {
                title: format!("Hop angle against rolling friction (μ = {mu_mid}, g = {g} m/s²)"),
                x_label: "rolling friction μ_r".into(),
                y_label: "hop angle θ from vertical (deg)".into(),
                x_scale: XScale::Linear,
                series: per_omega(&mur, &|i, k| [i, jm, k, lg], &theta),
            }],
            caption: caption.clone(),
        });
    } else {
        skipped.push("θ against μ_r: the table has one μ_r value".into());
    }

    if ng >= 2 {
        let log_g: Vec<f64> = gv.iter().map(|g| g.log10()).collect();
        figs.push(Figure {
            stem: "theta_vs_g".into(),
            panels: vec![Panel {
                title: format!("Hop angle against gravity (μ = {mu_mid}, μ_r = {mu_r})"),
                x_label: "gravity g (m/s², log scale)".into(),
                y_label: "hop angle θ from vertical (deg)".into(),
                x_scale: XScale::Log10,
                series: per_omega(&log_g, &|i, l| [i, jm, kr, l], &theta),
            }],
            caption: caption.clone(),
        });
    } else {
        skipped.push("θ against g: the table has one g value".into());
    }
    (figs, skipped)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A series' `hollow` points are drawn as rings (white inside), the others filled; a
    /// markers-only series draws no line; notes are written beside their points.
    #[test]
    fn hollow_points_rings_and_notes_reach_the_svg() {
        let series = |joined: bool, color: usize| Series {
            label: format!("joined {joined}"),
            color,
            dashed: false,
            points: vec![
                (1.0, 1.0, f64::NAN),
                (2.0, 2.0, f64::NAN),
                (3.0, 1.5, f64::NAN),
            ],
            hollow: vec![1],
            joined,
            notes: vec![(0, "first-note".into()), (2, "third-note".into())],
        };
        let fig = Figure {
            stem: "t".into(),
            panels: vec![Panel {
                title: "t".into(),
                x_label: "x".into(),
                y_label: "y".into(),
                x_scale: XScale::Linear,
                series: vec![series(false, 0), series(true, 1)],
            }],
            caption: "c".into(),
        };
        let dir = tempfile::tempdir().unwrap();
        render(&fig, dir.path()).unwrap();
        let svg = std::fs::read_to_string(dir.path().join("t.svg")).unwrap();
        let circles: Vec<&str> = svg.lines().filter(|l| l.contains("<circle")).collect();
        let of = |hex: &str| circles.iter().filter(|l| l.contains(hex)).count();
        // Series 0 (#0072B2): 2 filled dots and one ring; the ring's white disc is extra.
        assert_eq!(of("#0072B2"), 3, "{circles:#?}");
        assert_eq!(of("#D55E00"), 3, "{circles:#?}");
        assert_eq!(of("#FFFFFF"), 2, "{circles:#?}");
        assert_eq!(svg.matches("first-note").count(), 2);
        assert_eq!(svg.matches("third-note").count(), 2);
        // The joined series draws its polyline through 3 points; the other none.
        let lines: Vec<&str> = svg.lines().filter(|l| l.contains("<polyline")).collect();
        assert_eq!(
            lines.iter().filter(|l| l.contains("#D55E00")).count(),
            2,
            "{lines:#?}"
        );
        assert_eq!(
            lines.iter().filter(|l| l.contains("#0072B2")).count(),
            1,
            "{lines:#?}"
        );
    }

    #[test]
    fn log_ticks_within_a_decade_read_as_plain_numbers() {
        assert_eq!(three_significant(140.9), "141");
        assert_eq!(three_significant(224.0), "224");
        assert_eq!(three_significant(1000.0), "1000");
        assert_eq!(three_significant(0.012_53), "0.0125");
        assert_eq!(three_significant(2.5), "2.50");
    }
}
