//! The reduced-patch study (issue 5, item 2): the same grid of hops on candidate patches
//! and on a reference bed, compared cell by cell, with each candidate's RAM on target.
//!
//! A candidate *passes* when every cell is valid on both beds and, in every cell,
//! |θ_candidate − θ_reference| ≤ the angle tolerance and |v_candidate − v_reference| /
//! v_reference ≤ the speed tolerance. Cell values are seed means (the sweep's aggregation
//! rule), so the comparison carries the seed-to-seed scatter of both beds; the report
//! states the reference's own scatter next to the errors.

pub mod figure;
pub mod plan;
pub mod report;
pub mod run;
pub mod runs;

use crate::bed_preset::BedPreset;
use crate::sweep::SweepParams;
use crate::table_file::SweepTable;
use hop_core::World;
use hop_core::bed::BedLayout;
use serde::Serialize;
use std::mem::size_of;

/// Contact pool entries per sphere of the world types [`target_world_bytes`] measures its
/// formula from (any K gives the same formula).
pub const MEASURED_POOL_PER_SPHERE: usize = 8;

/// Static RAM (bytes) of a target world `World<f32, spheres, per_sphere, cells, 0>` (no mass
/// table, as the firmware's worlds: `hop_core::onboard::PatchWorld`, `GradedPatchWorld`),
/// from the sizes of concrete instantiations: the world is fixed-size arrays, so its size
/// is linear in its three capacities up to alignment padding of its byte-sized arrays,
/// which this bound covers (tested: never below the true size, at most [`PADDING_BOUND`]
/// bytes above it).
pub fn target_world_bytes(spheres: usize, per_sphere: usize, cells: usize) -> usize {
    let entry = hop_core::contact::entry_bytes::<f32>();
    let measured = target_world_bytes_measured(spheres, cells);
    let fewer = MEASURED_POOL_PER_SPHERE.saturating_sub(per_sphere) * entry * spheres;
    let more = per_sphere.saturating_sub(MEASURED_POOL_PER_SPHERE) * entry * spheres;
    measured - fewer + more + ALIGNMENT_SLACK
}

/// Padding the linear formula cannot see: each of the world's arrays of 1- and 2-byte
/// elements (activity, species, partner codes, list entries) may be followed by up to 3
/// bytes that align the next f32 field; a small world shows it (`World<f32, 7, 8, 3>` is
/// 4 bytes above the line through the measured sizes).
const ALIGNMENT_SLACK: usize = 16;

fn target_world_bytes_measured(spheres: usize, cells: usize) -> usize {
    type W1 = World<f32, 1, MEASURED_POOL_PER_SPHERE, 1, 0>;
    type WN = World<f32, 1025, MEASURED_POOL_PER_SPHERE, 1, 0>;
    type WC = World<f32, 1, MEASURED_POOL_PER_SPHERE, 1025, 0>;
    let base = size_of::<W1>();
    let per_sphere = (size_of::<WN>() - base).div_ceil(1024);
    let per_cell = (size_of::<WC>() - base).div_ceil(1024);
    base + per_sphere * spheres.saturating_sub(1) + per_cell * cells.saturating_sub(1)
}

/// Bound on how far [`target_world_bytes`] may exceed the true size (alignment padding).
pub const PADDING_BOUND: usize = 128;

/// Geometry and memory of a bed, as the firmware would hold it.
#[derive(Clone, Debug, Serialize)]
pub struct BedFootprint {
    /// Spheres.
    pub spheres: u32,
    /// Box width, m.
    pub width_m: f64,
    /// Coarse-graining factor (mean radius / 0.63 mm).
    pub coarse_grain: f64,
    /// Uniform, or a coarse substrate under a fine surface layer: written as the radius
    /// factor of a graded bed's substrate (`substrate_grain`, 1 in a uniform bed), the
    /// spheres of its fine surface layer (`surface_spheres`, 0 in a uniform bed), and
    /// whether that layer is inlaid between substrate shoulders (`surface_inlaid`,
    /// `inlay=1`) or poured level onto the substrate (`surface_level`, `level=1`).
    #[serde(flatten, serialize_with = "footprint_layout")]
    pub layout: BedLayout,
    /// Mean sphere radius, m.
    pub mean_radius_m: f64,
    /// Depth of the initial square lattice, m (the settled bed is ≈ 0.77 × as deep).
    pub lattice_depth_m: f64,
    /// Grid cells of the domain (width × (depth + headroom) in cells of one diameter).
    pub cells: usize,
    /// Contact pool entries per sphere of the target world (`slots=`, default 8).
    pub pool_per_sphere: usize,
    /// `World<f32, spheres, pool_per_sphere, cells>` in bytes.
    pub target_world_bytes: usize,
}

/// The layout fields of a [`BedFootprint`].
fn footprint_layout<S: serde::Serializer>(l: &BedLayout, s: S) -> Result<S::Ok, S::Error> {
    #[derive(Serialize)]
    struct Fields {
        substrate_grain: f64,
        surface_spheres: u32,
        surface_inlaid: bool,
        surface_level: bool,
    }
    Fields {
        substrate_grain: l.substrate_grain(),
        surface_spheres: l.surface_count(),
        surface_inlaid: l.is_inlaid(),
        surface_level: l.is_level(),
    }
    .serialize(s)
}

/// The footprint of `bed` (its geometry does not depend on μ, μ_r or the seed).
pub fn footprint(bed: BedPreset) -> anyhow::Result<BedFootprint> {
    let p = bed.params(0.5, 0.2, 0);
    let cfg = p
        .world_config()
        .map_err(|e| anyhow::anyhow!("bed {bed}: {e}"))?;
    let cells = cfg.grid_cells();
    let (spec, target) = (bed.spec(), bed.target());
    Ok(BedFootprint {
        spheres: p.count,
        width_m: p.width,
        coarse_grain: spec.coarse_grain,
        layout: spec.layout,
        mean_radius_m: p.mean_radius,
        lattice_depth_m: cfg.height - p.headroom,
        cells,
        pool_per_sphere: target.pool_per_sphere,
        target_world_bytes: target_world_bytes(p.count as usize, target.pool_per_sphere, cells),
    })
}

/// One cell of the comparison.
#[derive(Clone, Debug, Serialize)]
pub struct CellComparison {
    /// ω, rad/s.
    pub omega_rad_s: f64,
    /// μ.
    pub mu: f64,
    /// Reference θ (seed mean), degrees.
    pub theta_ref_deg: f64,
    /// Candidate θ, degrees.
    pub theta_deg: f64,
    /// Reference speed, m/s.
    pub speed_ref_m_s: f64,
    /// Candidate speed, m/s.
    pub speed_m_s: f64,
    /// θ − θ_ref, degrees.
    pub dtheta_deg: f64,
    /// (v − v_ref) / v_ref.
    pub dspeed_rel: f64,
    /// Seed scatter of the reference θ, degrees.
    pub theta_ref_spread_deg: f64,
    /// Seed scatter of the candidate θ, degrees.
    pub theta_spread_deg: f64,
    /// Seed scatter of the candidate speed over its speed.
    pub speed_spread_rel: f64,
    /// Standard error of Δθ from both beds' seed scatter, degrees:
    /// √(s_c²/n_c + s_r²/n_r) over the seeds that hopped (0 with one seed each).
    pub dtheta_se_deg: f64,
    /// Standard error of Δv / v_ref, the same way.
    pub dspeed_se_rel: f64,
    /// Both cells valid.
    pub valid: bool,
}

/// A candidate against the reference.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// The candidate bed.
    pub bed: String,
    /// Its footprint.
    pub footprint: BedFootprint,
    /// Seeds per cell of the candidate's runs.
    pub seeds: u32,
    /// Cells.
    pub cells: Vec<CellComparison>,
    /// max |Δθ| over the valid cells, degrees.
    pub max_abs_dtheta_deg: f64,
    /// Mean Δθ (bias), degrees.
    pub mean_dtheta_deg: f64,
    /// max |Δv| / v_ref.
    pub max_abs_dspeed_rel: f64,
    /// Mean Δv / v_ref (bias).
    pub mean_dspeed_rel: f64,
    /// Mean over the valid cells of the candidate's seed scatter of θ (sample s.d.), degrees.
    pub theta_scatter_deg: f64,
    /// Mean over the valid cells of the candidate's seed scatter of v over v.
    pub speed_scatter_rel: f64,
    /// Cells valid on both beds, and all cells.
    pub valid_cells: usize,
    /// Every cell valid and within both tolerances.
    pub agrees: bool,
    /// The world fits the RAM budget for the patch.
    pub fits: bool,
}

/// Tolerances and budget of a study.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Criteria {
    /// |Δθ| bound, degrees.
    pub theta_tol_deg: f64,
    /// |Δv|/v bound.
    pub speed_tol: f64,
    /// Bytes of target RAM the patch world may use.
    pub world_budget_bytes: usize,
}

/// Compares `cand` to `reference` (same grid) cell by cell.
///
/// # Errors
/// Different grids.
pub fn compare(
    bed: BedPreset,
    cand: &SweepTable,
    reference: &SweepTable,
    criteria: &Criteria,
) -> anyhow::Result<Comparison> {
    if !same_grid(&cand.params, &reference.params) {
        anyhow::bail!("bed {bed}: its sweep grid differs from the reference's");
    }
    let grid = crate::sweep::run::Grid::new(&cand.params);
    let mut cells = Vec::with_capacity(cand.cells.len());
    for (i, (c, r)) in cand.cells.iter().zip(&reference.cells).enumerate() {
        let [io, im, _, _] = grid.cell_index(i);
        let valid = c.is_valid() && r.is_valid();
        let se = |sc: f64, sr: f64| {
            let var = |s: f64, n: u32| if n > 1 { s * s / f64::from(n) } else { 0.0 };
            (var(sc, c.hops) + var(sr, r.hops)).sqrt()
        };
        cells.push(CellComparison {
            omega_rad_s: cand.params.omega.values[io],
            mu: cand.params.mu.values[im],
            theta_ref_deg: r.theta_rad.to_degrees(),
            theta_deg: c.theta_rad.to_degrees(),
            speed_ref_m_s: r.speed_m_s,
            speed_m_s: c.speed_m_s,
            dtheta_deg: (c.theta_rad - r.theta_rad).to_degrees(),
            dspeed_rel: (c.speed_m_s - r.speed_m_s) / r.speed_m_s,
            theta_ref_spread_deg: r.theta_spread_rad.to_degrees(),
            theta_spread_deg: c.theta_spread_rad.to_degrees(),
            speed_spread_rel: c.speed_spread_m_s / c.speed_m_s,
            dtheta_se_deg: se(c.theta_spread_rad, r.theta_spread_rad).to_degrees(),
            dspeed_se_rel: se(c.speed_spread_m_s, r.speed_spread_m_s) / r.speed_m_s,
            valid,
        });
    }
    let ok: Vec<&CellComparison> = cells.iter().filter(|c| c.valid).collect();
    let n = ok.len().max(1) as f64;
    // NaN when no cell is valid (f64::max returns the other operand of a NaN).
    let max_abs =
        |f: fn(&CellComparison) -> f64| ok.iter().map(|c| f(c).abs()).fold(f64::NAN, f64::max);
    let max_abs_dtheta_deg = max_abs(|c| c.dtheta_deg);
    let max_abs_dspeed_rel = max_abs(|c| c.dspeed_rel);
    let footprint = footprint(bed)?;
    let valid_cells = ok.len();
    Ok(Comparison {
        bed: bed.to_string(),
        seeds: cand.params.seeds,
        fits: footprint.target_world_bytes <= criteria.world_budget_bytes,
        footprint,
        mean_dtheta_deg: ok.iter().map(|c| c.dtheta_deg).sum::<f64>() / n,
        mean_dspeed_rel: ok.iter().map(|c| c.dspeed_rel).sum::<f64>() / n,
        theta_scatter_deg: ok.iter().map(|c| c.theta_spread_deg).sum::<f64>() / n,
        speed_scatter_rel: ok.iter().map(|c| c.speed_spread_rel).sum::<f64>() / n,
        agrees: valid_cells == cells.len()
            && max_abs_dtheta_deg <= criteria.theta_tol_deg
            && max_abs_dspeed_rel <= criteria.speed_tol,
        max_abs_dtheta_deg,
        max_abs_dspeed_rel,
        valid_cells,
        cells,
    })
}

/// Whether two sweeps cover the same cells (axes), whatever their beds and seeds.
pub fn same_grid(a: &SweepParams, b: &SweepParams) -> bool {
    a.axes()
        .iter()
        .zip(b.axes().iter())
        .all(|(x, y)| x.values == y.values)
}

/// The smallest (by target world bytes) candidate that agrees and fits, if any.
pub fn choose(rows: &[Comparison]) -> Option<&Comparison> {
    rows.iter()
        .filter(|c| c.agrees && c.fits)
        .min_by_key(|c| c.footprint.target_world_bytes)
}

/// Worst cell error in units of the tolerances: max(|Δθ| / θ_tol, |Δv/v| / v_tol); ≤ 1
/// means the candidate agrees (infinite when a cell is invalid).
pub fn normalized_error(c: &Comparison, criteria: &Criteria) -> f64 {
    if c.valid_cells < c.cells.len() {
        return f64::INFINITY;
    }
    (c.max_abs_dtheta_deg / criteria.theta_tol_deg).max(c.max_abs_dspeed_rel / criteria.speed_tol)
}

/// The candidate that fits with the smallest [`normalized_error`] (all cells valid), if
/// any: the onboard preset when none agrees.
pub fn closest<'a>(rows: &'a [Comparison], criteria: &Criteria) -> Option<&'a Comparison> {
    rows.iter()
        .filter(|c| c.fits && normalized_error(c, criteria).is_finite())
        .min_by(|a, b| normalized_error(a, criteria).total_cmp(&normalized_error(b, criteria)))
}

/// The study's summary table in Markdown.
pub fn markdown(reference: &str, rows: &[Comparison], criteria: &Criteria) -> String {
    let mut s = format!(
        "Reference bed: `{reference}`. Pass: every cell valid, |Δθ| ≤ {}°, |Δv|/v ≤ {:.0} %; \
         fits: target world ≤ {:.0} KiB.\n\n",
        criteria.theta_tol_deg,
        100.0 * criteria.speed_tol,
        criteria.world_budget_bytes as f64 / 1024.0
    );
    s.push_str("| bed | spheres | width m | coarse | lattice depth cm | world KiB | seeds | valid cells | max abs dθ ° | mean dθ ° | max abs dv/v | mean dv/v | seed scatter θ ° | seed scatter v | worst / tolerance | agrees | fits |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for c in rows {
        let f = &c.footprint;
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {:.1} | {:.1} | {} | {}/{} | {:.2} | {:+.2} | {:.1} % | {:+.1} % | {:.2} | {:.1} % | {:.2} | {} | {} |\n",
            c.bed,
            f.spheres,
            f.width_m,
            f.coarse_grain,
            100.0 * f.lattice_depth_m,
            f.target_world_bytes as f64 / 1024.0,
            c.seeds,
            c.valid_cells,
            c.cells.len(),
            c.max_abs_dtheta_deg,
            c.mean_dtheta_deg,
            100.0 * c.max_abs_dspeed_rel,
            100.0 * c.mean_dspeed_rel,
            c.theta_scatter_deg,
            100.0 * c.speed_scatter_rel,
            normalized_error(c, criteria),
            if c.agrees { "yes" } else { "no" },
            if c.fits { "yes" } else { "no" },
        ));
    }
    s
}

/// The cells of one candidate in Markdown: each difference with its standard error
/// (from both beds' seed scatter), and whether it is within the tolerance.
pub fn cells_markdown(c: &Comparison, criteria: &Criteria) -> String {
    let mut s = format!(
        "Cells of `{}` (± one standard error of the difference of the seed means):\n\n| ω rad/s | μ | θ ref ° | θ ° | Δθ ° | Δv/v | within |\n|---|---|---|---|---|---|---|\n",
        c.bed
    );
    for e in &c.cells {
        let within = e.valid
            && e.dtheta_deg.abs() <= criteria.theta_tol_deg
            && e.dspeed_rel.abs() <= criteria.speed_tol;
        s.push_str(&format!(
            "| {} | {} | {:.2} | {:.2} | {:+.2} ± {:.2} | {:+.1} ± {:.1} % | {} |\n",
            e.omega_rad_s,
            e.mu,
            e.theta_ref_deg,
            e.theta_deg,
            e.dtheta_deg,
            e.dtheta_se_deg,
            100.0 * e.dspeed_rel,
            100.0 * e.dspeed_se_rel,
            if !e.valid {
                "invalid"
            } else if within {
                "yes"
            } else {
                "no"
            }
        ));
    }
    s
}

/// Every compared cell as CSV.
pub fn csv(rows: &[Comparison]) -> String {
    let mut s = String::from(
        "bed,spheres,width_m,coarse_grain,target_world_bytes,omega_rad_s,mu,theta_ref_deg,theta_deg,dtheta_deg,theta_ref_spread_deg,theta_spread_deg,speed_ref_m_s,speed_m_s,dspeed_rel,speed_spread_rel,dtheta_se_deg,dspeed_se_rel,valid\n",
    );
    for c in rows {
        for e in &c.cells {
            s.push_str(&format!(
                "\"{}\",{},{},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4},{:.6},{:.6},{:.5},{:.5},{:.4},{:.5},{}\n",
                c.bed,
                c.footprint.spheres,
                c.footprint.width_m,
                c.footprint.coarse_grain,
                c.footprint.target_world_bytes,
                e.omega_rad_s,
                e.mu,
                e.theta_ref_deg,
                e.theta_deg,
                e.dtheta_deg,
                e.theta_ref_spread_deg,
                e.theta_spread_deg,
                e.speed_ref_m_s,
                e.speed_m_s,
                e.dspeed_rel,
                e.speed_spread_rel,
                e.dtheta_se_deg,
                e.dspeed_se_rel,
                e.valid
            ));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The formula for `World<f32, N, K, C, 0>` is never below its true size, and at most
    /// [`PADDING_BOUND`] above it.
    fn formula_bounds<const N: usize, const K: usize, const C: usize>() -> bool {
        within_bound(
            target_world_bytes(N, K, C),
            size_of::<World<f32, N, K, C, 0>>(),
        )
    }

    fn within_bound(est: usize, actual: usize) -> bool {
        est >= actual && est <= actual + PADDING_BOUND
    }

    #[test]
    fn world_bytes_formula_matches_the_firmware_world() {
        use hop_core::onboard::{
            GRADED_CELLS, GRADED_POOL_PER_SPHERE, GRADED_SPHERES, GradedPatchWorld, PATCH_CAPACITY,
            PATCH_CELLS, PATCH_POOL_PER_SPHERE, PatchWorld,
        };
        const GRADED: usize = GRADED_SPHERES as usize;
        // The firmware's own world types, as they are declared.
        assert!(within_bound(
            target_world_bytes(PATCH_CAPACITY, PATCH_POOL_PER_SPHERE, PATCH_CELLS),
            size_of::<PatchWorld>()
        ));
        assert!(within_bound(
            target_world_bytes(GRADED, GRADED_POOL_PER_SPHERE, GRADED_CELLS),
            size_of::<GradedPatchWorld>()
        ));
        assert!(formula_bounds::<PATCH_CAPACITY, 8, PATCH_CELLS>());
        assert!(formula_bounds::<GRADED, GRADED_POOL_PER_SPHERE, GRADED_CELLS>());
        assert!(formula_bounds::<1000, 8, 3000>());
        assert!(formula_bounds::<7, 8, 3>());
        assert!(formula_bounds::<1680, 6, 20000>());
        assert!(formula_bounds::<300, 1, 50>());
    }

    #[test]
    fn footprint_of_the_paper_bed() {
        let f = footprint(BedPreset::Paper).unwrap();
        assert_eq!(f.spheres, 16081);
        // 16 081 spheres of 0.63 mm in 0.40 m: a square lattice of pitch 2.04 r_max, 8.3 cm
        // (it settles to ≈ 6.4 cm).
        assert!((0.08..0.09).contains(&f.lattice_depth_m), "{f:?}");
        assert!(f.target_world_bytes > 16081 * 100);
    }
}
