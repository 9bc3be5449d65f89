//! Graded beds: a fine surface layer over (or set into) a substrate of spheres F times
//! larger made of the similarity-scaled sand (E/F, ρ/F; `Material::coarse_grained`).
//!
//! Checks, with their theory:
//! * **Similarity.** A head-on collision of two coarse spheres at speed v is the fine one
//!   scaled: Hertz gives t_c ∝ (m*² / (R* E*² v))^{1/5}, and m* → F² m*, R* → F R*,
//!   E* → E*/F, so t_c → F t_c; the restitution (a function of e alone for this damping)
//!   is unchanged; the peak acceleration F_max / m → F^{-2/5}·F^{1/5}·F^{6/5}/F² = 1/F
//!   (F_max ∝ E*^{2/5} R*^{1/5} m*^{3/5} v^{6/5}): the same change of velocity over F
//!   times the time. Tolerance: 1 % on each (the coarse contact is resolved by F times
//!   more steps, so the two differ only by Δt resolution, ≈ 0.1 % here).
//! * **Species from radius.** A radius in the fine range is fine, in F × that range coarse,
//!   anything else is refused.
//! * **Bed.** A small graded bed with a surface layer narrower than the box settles with
//!   every sphere kept, without exhausting the contact pool; its fine spheres stay near
//!   their place, on the substrate (none deeper than the dips between its top spheres), and
//!   fine sand is what the rover would meet in the middle; the coarse spheres weigh ρ/F · 4/3 π r³, and it saves (format version 2)
//!   and loads back to a world that continues bit-identically.
//! * **Inlaid layer.** Set into a pocket between substrate shoulders of its height, the fine
//!   layer stays in the pocket (within a coarse radius) and settles level with the
//!   shoulders (mean tops within a coarse diameter: both lattices settle by about the
//!   same fraction), fine on top where the rover stands.
//! * **Level fill.** Poured onto the settled substrate to a level top, a fine layer's
//!   surface does not copy the substrate's waves, which a block of equal rows does: over
//!   the middle of a wall-to-wall layer the column tops spread over at most 3 fine
//!   diameters (the full 16 081-sphere bed: 2.4) and under 0.6 × the block's.
//! * **Bad layouts** give `ParamError::Layout`, the rule they break named.

use hop_core::World;
use hop_core::bed::{
    BedLayout, BedParams, GRADED_BED_FORMAT_VERSION, Graded, LayoutError, LayoutFields, build_bed,
    load, save, surface_relief,
};
use hop_core::contact::damping::DampingModel;
use hop_core::error::{ParamError, SetupError, WorldParamError};
use hop_core::material::Material;
use hop_core::math::Vec2;
use hop_core::world::{Species, TimeStep};
use hop_tests::{Target, impact_config, record_impact, rel_err};

type Small = World<f64, 8, 8, 4096>;
type Bed = World<f64, 700, 8, 4096>;

/// Two spheres of radius `r` (species by radius) approaching head-on at `v` each way.
fn collide(coarse_grain: f64, r: f64, v: f64) -> (hop_tests::Impact, f64) {
    let sand = Material::sand(0.5, 0.1);
    let r_fine = 5.0e-4;
    let mut cfg = impact_config(
        sand,
        r_fine,
        0.05,
        TimeStep::Fixed(2.0e-7),
        DampingModel::Seed,
    );
    cfg.coarse_grain = coarse_grain;
    let mut w: Box<Small> = bytemuck::zeroed_box();
    w.configure(&cfg).expect("configure");
    let y = 0.025;
    let a = w
        .add_sphere(Vec2::new(0.025 - r - 1e-6, y), r)
        .expect("add") as usize;
    let b = w
        .add_sphere(Vec2::new(0.025 + r + 1e-6, y), r)
        .expect("add") as usize;
    w.grains_mut().vel[a] = Vec2::new(v, 0.0);
    w.grains_mut().vel[b] = Vec2::new(-v, 0.0);
    let m = w.grains().mass(a);
    let imp = record_impact(&mut *w, a, Target::Sphere(b), 200_000).expect("impact");
    (imp, m)
}

#[test]
fn a_coarse_collision_is_the_fine_one_scaled() {
    let f = 3.0;
    let v = 0.05;
    let (fine, m_f) = collide(1.0, 5.0e-4, v);
    let (coarse, m_c) = collide(f, f * 5.0e-4, v);
    let restitution = |i: &hop_tests::Impact| (i.v_j[1][0] - i.v_i[1][0]) / (2.0 * v);
    eprintln!(
        "fine: t_c {:.4e} s, e {:.5}, F/m {:.4e}; coarse: t_c {:.4e} s, e {:.5}, F/m {:.4e}",
        fine.contact_time,
        restitution(&fine),
        fine.max_force / m_f,
        coarse.contact_time,
        restitution(&coarse),
        coarse.max_force / m_c
    );
    assert!((m_c / m_f - f * f).abs() < 1e-9 * f * f, "mass ratio");
    assert!(rel_err(coarse.contact_time / fine.contact_time, f) < 0.01);
    assert!(rel_err(restitution(&coarse), restitution(&fine)) < 0.01);
    let force_per_mass = (coarse.max_force / m_c) / (fine.max_force / m_f);
    assert!(rel_err(force_per_mass, 1.0 / f) < 0.01, "{force_per_mass}");
}

#[test]
fn species_follow_the_radius() {
    let mut cfg = impact_config(
        Material::sand(0.5, 0.1),
        5.0e-4,
        0.05,
        TimeStep::RayleighFraction(0.15),
        DampingModel::Seed,
    );
    cfg.min_radius = 4.5e-4;
    cfg.max_radius = 5.5e-4;
    cfg.coarse_grain = 2.0;
    let mut w: Box<Small> = bytemuck::zeroed_box();
    w.configure(&cfg).expect("configure");
    let p = Vec2::new(0.01, 0.01);
    let fine = w.add_sphere(p, 5.0e-4).expect("fine") as usize;
    let coarse = w.add_sphere(Vec2::new(0.03, 0.01), 1.0e-3).expect("coarse") as usize;
    assert_eq!(w.grains().species[fine], Species::Fine);
    assert_eq!(w.grains().species[coarse], Species::Coarse);
    let rho = 2650.0;
    let m = |r: f64, rho: f64| 4.0 / 3.0 * std::f64::consts::PI * r * r * r * rho;
    assert!(rel_err(w.grains().mass(fine), m(5.0e-4, rho)) < 1e-12);
    assert!(rel_err(w.grains().mass(coarse), m(1.0e-3, rho / 2.0)) < 1e-12);
    for r in [7.0e-4, 1.2e-3, 4.0e-4] {
        assert_eq!(
            w.add_sphere(Vec2::new(0.02, 0.02), r),
            Err(SetupError::Param(ParamError::World(
                WorldParamError::Radius
            ))),
            "radius {r} between or outside the species"
        );
    }
    // The Rayleigh time of the coarse species is F times the fine one: Δt is the fine's.
    let mut one = cfg;
    one.coarse_grain = 1.0;
    assert_eq!(cfg.dt(), one.dt());
}

type BedGrains = hop_core::grains::Grains<f64, 700>;

/// The topmost sphere of every strip one fine diameter wide over `x0..x1` is fine.
fn assert_fine_on_top(g: &BedGrains, x0: f64, x1: f64) {
    let strip = 2.0 * 6.3e-4;
    let mut x = x0;
    while x < x1 {
        let top = (0..g.len())
            .filter(|&i| (x..x + strip).contains(&g.pos[i].x))
            .max_by(|&a, &b| (g.pos[a].y + g.radius[a]).total_cmp(&(g.pos[b].y + g.radius[b])))
            .expect("a sphere in the strip");
        assert_eq!(
            g.species[top],
            Species::Fine,
            "strip at x = {x}: top sphere {top} is coarse"
        );
        x += strip;
    }
}

fn graded_bed() -> BedParams {
    // 60 mm box: 10 full rows of a 3 × substrate (14 columns, 140 spheres), and on them
    // a 30 mm wide layer of 6 rows of 21 fine spheres.
    let mut p = BedParams::new(266, 0.06, 0.5, 0.2, 7).with_coarse_substrate(3.0, 126);
    p.layout = Graded::new(3.0, 126).plateau(0.03).into();
    p.headroom = 0.01;
    p.relax_time = p.default_relax_time();
    p
}

#[test]
fn a_graded_bed_settles_keeps_its_layers_and_round_trips() {
    let p = graded_bed();
    let mut w: Box<Bed> = bytemuck::zeroed_box();
    let rep = build_bed(&mut *w, &p).expect("graded bed settles");
    let g = &w.grains();
    let n = g.len();
    eprintln!(
        "graded bed: {} spheres, settle {} + relax {} steps, surface {:.4} m, max overlap/r {:.4}",
        rep.stats.spheres,
        rep.settle_steps,
        rep.relax_steps,
        rep.stats.surface,
        rep.stats.max_overlap_ratio
    );
    assert_eq!(rep.stats.spheres, 266, "no sphere lost");
    assert!(rep.stats.max_overlap_ratio < 0.01);
    let fine: Vec<usize> = (0..n).filter(|&i| g.species[i] == Species::Fine).collect();
    assert_eq!(fine.len(), 126);
    assert!(fine.iter().all(|&i| i < 126), "fine spheres come first");
    // Fine spheres stay near the pocket (released onto the settled substrate, the layer
    // spreads over its rims by up to two coarse diameters here) …
    let xs: Vec<f64> = fine.iter().map(|&i| g.pos[i].x).collect();
    let (lo, hi) = (
        xs.iter().copied().fold(f64::INFINITY, f64::min),
        xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    eprintln!("fine x range {lo:.4}..{hi:.4} m (pocket 0.015..0.045)");
    let rim = 2.0 * 3.0 * 6.93e-4;
    assert!(
        lo > 0.015 - 2.0 * rim && hi < 0.045 + 2.0 * rim,
        "fine sand left the pocket"
    );
    // … and the rover meets fine sand: over the pocket's middle third (a coarse rim
    // sphere may roll onto its edge while settling), the topmost sphere of
    // every strip one fine diameter wide is fine.
    assert_fine_on_top(g, 0.025, 0.035);
    // … with no fine sphere deeper than the dips between the substrate's top spheres
    // (one coarse diameter below the highest coarse centre): none rained into its pores.
    let middle = |i: &usize| (0.025..0.035).contains(&g.pos[*i].x);
    let lowest_fine = fine
        .iter()
        .filter(|i| middle(i))
        .map(|&i| g.pos[i].y)
        .fold(f64::INFINITY, f64::min);
    let highest_coarse = (0..n)
        .filter(|i| g.species[*i] == Species::Coarse && middle(i))
        .map(|i| g.pos[i].y)
        .fold(f64::NEG_INFINITY, f64::max);
    eprintln!(
        "middle third: lowest fine centre {lowest_fine:.4} m, highest coarse centre {highest_coarse:.4} m"
    );
    let coarse_diameter = 2.0 * 3.0 * 6.3e-4;
    assert!(
        lowest_fine > highest_coarse - coarse_diameter,
        "fine sand inside the substrate"
    );
    // Coarse spheres: ρ/F.
    let i = (0..n)
        .find(|&i| g.species[i] == Species::Coarse)
        .expect("a coarse sphere");
    let r = g.radius[i];
    let m = 4.0 / 3.0 * std::f64::consts::PI * r * r * r * 2650.0 / 3.0;
    assert!(rel_err(g.mass(i), m) < 1e-12);

    let cfg = p.world_config().expect("config");
    let mut buf = vec![0u8; 400 * 1024];
    let len = save(&*w, &cfg, &mut buf).expect("save");
    // Postcard: the 4 magic bytes, then the version as a varint (one byte).
    assert_eq!(u16::from(buf[4]), GRADED_BED_FORMAT_VERSION);
    let mut v: Box<Bed> = bytemuck::zeroed_box();
    let loaded = load(&mut *v, &buf[..len]).expect("load");
    assert_eq!(loaded.coarse_grain, 3.0);
    assert_eq!(v.digest(), w.digest());
    for _ in 0..200 {
        w.step().expect("step");
        v.step().expect("step");
    }
    assert_eq!(
        v.digest(),
        w.digest(),
        "the loaded bed continues bit-identically"
    );
}

/// The mean of the column tops of `species` spheres over `x0..x1`, in columns `col` wide
/// (a column without such a sphere is skipped).
fn mean_top(g: &BedGrains, species: Species, x0: f64, x1: f64, col: f64) -> f64 {
    let columns = ((x1 - x0) / col).round() as usize;
    let mut tops = vec![f64::NEG_INFINITY; columns];
    for i in 0..g.len() {
        let x = g.pos[i].x;
        if g.species[i] == species && (x0..x1).contains(&x) {
            let c = (((x - x0) / col) as usize).min(columns - 1);
            tops[c] = tops[c].max(g.pos[i].y + g.radius[i]);
        }
    }
    let found: Vec<f64> = tops.into_iter().filter(|t| t.is_finite()).collect();
    found.iter().sum::<f64>() / found.len() as f64
}

#[test]
fn an_inlaid_layer_settles_level_with_its_shoulders() {
    // The bed above with its fine layer inlaid: 12 more substrate spheres stand as
    // shoulders (3 columns × 2 rows each side) beside the 30 mm pocket.
    let mut p = graded_bed();
    p.count += 12;
    p.layout = Graded::new(3.0, 126).inlaid(0.03).into();
    let mut w: Box<Bed> = bytemuck::zeroed_box();
    let rep = build_bed(&mut *w, &p).expect("inlaid bed settles");
    let g = &w.grains();
    assert_eq!(rep.stats.spheres, 278, "no sphere lost");
    assert!(rep.stats.max_overlap_ratio < 0.01);
    // Confined: every fine sphere stays in the pocket, give or take one coarse radius
    // (a shoulder's inner face is a row of coarse spheres; fine ones fill the gaps).
    let coarse_r = 3.0 * 6.3e-4;
    let fine: Vec<usize> = (0..g.len())
        .filter(|&i| g.species[i] == Species::Fine)
        .collect();
    assert_eq!(fine.len(), 126);
    let outside = fine
        .iter()
        .filter(|&&i| !(0.015 - coarse_r..0.045 + coarse_r).contains(&g.pos[i].x))
        .count();
    assert_eq!(outside, 0, "fine sand left the pocket");
    // Level: the fine surface over the pocket's middle and the shoulders' tops agree
    // within a coarse diameter. Both lattices were the same height (8.48 mm) and settle
    // by about the same fraction, the fine one a little more as it also fills the dips of
    // the substrate under it (measured: 2.44 mm lower here, 1.3 coarse radii); a plateau
    // instead stands its whole settled height above the bare substrate.
    let fine_top = mean_top(g, Species::Fine, 0.02, 0.04, 2.0 * 6.3e-4);
    let shoulder_top = 0.5
        * (mean_top(g, Species::Coarse, 0.0, 0.0129, 6.0 * 6.3e-4)
            + mean_top(g, Species::Coarse, 0.0471, 0.06, 6.0 * 6.3e-4));
    eprintln!(
        "inlaid bed: fine surface {fine_top:.5} m, shoulders {shoulder_top:.5} m, settle {} + relax {} steps",
        rep.settle_steps, rep.relax_steps
    );
    assert!(
        (fine_top - shoulder_top).abs() < 2.0 * coarse_r,
        "fine surface {fine_top} vs shoulders {shoulder_top}"
    );
    // The rover meets fine sand over the middle third.
    assert_fine_on_top(g, 0.025, 0.035);
}

#[test]
fn a_level_filled_layer_does_not_copy_the_substrates_waves() {
    // 282 fine spheres (6 rows of 47) from wall to wall on the 140-sphere substrate above,
    // either lowered onto it as a block of equal rows or poured onto it to a level top.
    let relief_over_middle = |level: bool| {
        let mut p = graded_bed();
        p.layout = Graded {
            level,
            ..Graded::new(3.0, 282)
        }
        .into();
        p.count = 140 + 282;
        p.relax_time = p.default_relax_time();
        let mut w: Box<Bed> = bytemuck::zeroed_box();
        let rep = build_bed(&mut *w, &p).expect("bed settles");
        assert_eq!(rep.stats.spheres, 422, "no sphere lost");
        assert!(rep.stats.max_overlap_ratio < 0.01);
        assert_fine_on_top(w.grains(), 0.01, 0.05);
        let r = surface_relief(&*w, 0.01, 0.05, 2.0 * 6.3e-4).expect("strip");
        eprintln!(
            "level {level}: column tops {:.5}–{:.5} m, relief {:.2} mm",
            r.lowest,
            r.highest,
            1e3 * r.relief()
        );
        r.relief()
    };
    let (block, level) = (relief_over_middle(false), relief_over_middle(true));
    // The settled substrate's top waves by several mm here (coarse spheres 3.8 mm). A block of
    // equal rows settles into it and copies it (measured: 6.03 mm over the middle 40 mm);
    // poured level (one lattice pitch before settling, `bed::settle` unit test), the top is as
    // rough as a uniform bed's (measured 3.08 mm; the 16 081-sphere bed 3.0 mm = 2.4 fine
    // diameters over 40 columns): at most 3 fine diameters, and under 0.6 × the block's.
    let d = 2.0 * 6.3e-4;
    assert!(level <= 3.0 * d, "relief {level} m");
    assert!(level < 0.6 * block, "level {level} m vs block {block} m");
}

#[test]
fn bad_graded_parameters_are_refused() {
    let base = BedParams::new(100, 0.04, 0.5, 0.2, 0);
    for (label, p, rule) in [
        // 1.2 < (1 + 0.1) / (1 − 0.1): the species' radius ranges would overlap.
        (
            "overlapping species",
            base.with_coarse_substrate(1.2, 50),
            LayoutError::SubstrateGrain,
        ),
        (
            "NaN factor",
            base.with_coarse_substrate(f64::NAN, 50),
            LayoutError::SubstrateGrain,
        ),
        (
            "no substrate",
            base.with_coarse_substrate(3.0, 100),
            LayoutError::SurfaceCount,
        ),
        (
            "no surface",
            base.with_coarse_substrate(3.0, 0),
            LayoutError::SurfaceCount,
        ),
        (
            "pocket as wide as the box",
            base.with_layout(Graded::new(3.0, 50).plateau(0.04).into()),
            LayoutError::SurfaceWidth,
        ),
    ] {
        assert_eq!(
            p.world_config(),
            Err(ParamError::Layout(rule)),
            "{label}: {p:?}"
        );
    }
    // A uniform bed's flat form holds no surface layer.
    let uniform = LayoutFields::default();
    for (label, f) in [
        (
            "pocket in a uniform bed",
            LayoutFields {
                surface_width: 0.02,
                ..uniform
            },
        ),
        (
            "surface count in a uniform bed",
            LayoutFields {
                surface_count: 10,
                ..uniform
            },
        ),
    ] {
        assert_eq!(
            BedLayout::from_fields(f),
            Err(LayoutError::UniformSurface),
            "{label}"
        );
    }
}
