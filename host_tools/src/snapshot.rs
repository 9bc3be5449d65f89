//! Pictures of bed and rover at one instant: spheres coloured by speed.

use crate::scenario::HostWorld;
use anyhow::anyhow;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::path::Path;

/// Positions, radii and speeds of the spheres and the rover's pose at one instant.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// `(x, y, r, speed)` of each active sphere.
    pub spheres: Vec<(f64, f64, f64, f64)>,
    /// Rover `(x, y, angle, half side)` if present.
    pub rover: Option<(f64, f64, f64, f64)>,
    /// `(x, y, r)` of a clumped rover's spheres (empty for the smooth rover).
    pub clump: Vec<(f64, f64, f64)>,
    /// What instant this is.
    pub label: String,
    /// Time since torquer start (s).
    pub time: f64,
    /// Box width (m).
    pub width: f64,
}

impl Snapshot {
    /// Copy the state of `world`.
    pub fn capture(world: &HostWorld, label: &str, time: f64) -> Self {
        let g = &world.grains();
        let n = g.len();
        let spheres = (0..n)
            .filter(|&i| g.active.get(i).copied().unwrap_or(false))
            .filter_map(|i| Some((g.pos.get(i)?, g.radius.get(i)?, g.vel.get(i)?)))
            .map(|(p, r, v)| (p.x, p.y, *r, hop_core::math::norm(v)))
            .collect();
        let r = &world.rover;
        let rover = r
            .enabled
            .then(|| (r.pos.x, r.pos.y, r.angle, r.half_inner + r.corner_radius));
        let clump = if r.enabled {
            (0..r.clump.count)
                .map(|k| {
                    let c = r.clump_centre(k);
                    (c.x, c.y, r.clump.radius)
                })
                .collect()
        } else {
            Vec::new()
        };
        Snapshot {
            spheres,
            rover,
            clump,
            label: label.into(),
            time,
            width: world.width(),
        }
    }
}

/// Draw `snap` to a PNG at `path`, with `caption` under it.
/// The file is written through [`crate::outfile::write_with`].
pub fn draw_snapshot(snap: &Snapshot, path: &Path, caption: &str) -> anyhow::Result<()> {
    crate::plot::register_fonts();
    let (w, h) = (1200u32, 720u32);
    crate::plot::write_png(path, (w, h), |root| draw_into(snap, root, path, caption))
}

/// Draws into `root`, a `w × h` bitmap; messages name `path`.
fn draw_into(
    snap: &Snapshot,
    root: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    path: &Path,
    caption: &str,
) -> anyhow::Result<()> {
    let (w, h) = root.dim_in_pixel();
    let e = |e: DrawingAreaErrorKind<_>| anyhow!("drawing {}: {e}", path.display());
    root.fill(&WHITE).map_err(e)?;
    let (cx, cy) = snap
        .rover
        .map(|r| (r.0, r.1))
        .unwrap_or((0.5 * snap.width, 0.03));
    // A window 0.16 m wide around the rover (the whole box if narrower), aspect 1:1.
    let half_w = (0.5 * snap.width).min(0.08);
    let x0 = (cx - half_w).max(0.0);
    let x1 = x0 + 2.0 * half_w;
    let span_y = (x1 - x0) * (h as f64 - 80.0) / (w as f64 - 80.0);
    // Show the floor when the view is deep enough to include it.
    let y0 = if cy < 0.6 * span_y {
        0.0
    } else {
        cy - 0.6 * span_y
    };
    let y1 = y0 + span_y;
    let vmax = {
        let mut s: Vec<f64> = snap.spheres.iter().map(|s| s.3).collect();
        s.sort_by(f64::total_cmp);
        s.get(s.len().saturating_sub(1) * 99 / 100)
            .copied()
            .unwrap_or(0.0)
            .max(1e-9)
    };
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "{} — t = {:.2} ms (colour: sphere speed, yellow ≥ {:.3} m/s)",
                snap.label,
                snap.time * 1e3,
                vmax
            ),
            ("sans-serif", 20),
        )
        .margin(12)
        .margin_bottom(36)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0 * 100.0..x1 * 100.0, y0 * 100.0..y1 * 100.0)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("x (cm)")
        .y_desc("y (cm)")
        .axis_desc_style(("sans-serif", 16))
        .disable_mesh()
        .draw()
        .map_err(e)?;
    let px_per_m = (w as f64 - 80.0) / (x1 - x0);
    chart
        .draw_series(
            snap.spheres
                .iter()
                .filter(|s| s.0 > x0 - s.2 && s.0 < x1 + s.2 && s.1 > y0 - s.2 && s.1 < y1 + s.2)
                .map(|&(x, y, r, v)| {
                    let c = ViridisRGB::get_color_normalized((v / vmax).min(1.0), 0.0, 1.0);
                    Circle::new(
                        (x * 100.0, y * 100.0),
                        ((r * px_per_m) as i32).max(1),
                        c.filled(),
                    )
                }),
        )
        .map_err(e)?;
    if let Some((x, y, a, hs)) = snap.rover {
        let (c, s) = (a.cos(), a.sin());
        let pts: Vec<(f64, f64)> = [(-hs, -hs), (hs, -hs), (hs, hs), (-hs, hs), (-hs, -hs)]
            .iter()
            .map(|&(u, v)| ((x + c * u - s * v) * 100.0, (y + s * u + c * v) * 100.0))
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                pts.clone(),
                RGBAColor(200, 60, 40, 0.35).filled(),
            )))
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                pts,
                RGBColor(160, 30, 20).stroke_width(2),
            )))
            .map_err(e)?;
        // A clumped rover: its spheres, the contact surface.
        chart
            .draw_series(snap.clump.iter().map(|&(x, y, r)| {
                Circle::new(
                    (x * 100.0, y * 100.0),
                    ((r * px_per_m) as i32).max(1),
                    RGBColor(160, 30, 20).stroke_width(1),
                )
            }))
            .map_err(e)?;
    }
    root.draw(&Text::new(
        caption.to_string(),
        (12, h as i32 - 22),
        ("sans-serif", 15),
    ))
    .map_err(e)?;
    Ok(())
}
