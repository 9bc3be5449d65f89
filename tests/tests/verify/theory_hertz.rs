//! Two-sphere elastic head-on impact against Hertz theory (DESIGN §7, issue 2).
//!
//! Theory (derivation in `hop_tests::hertz_time_constant`): for relative approach speed v,
//! δ_max = (15 m* v² / (16 E* √R*))^{2/5}, t_c = 2.868 (m*²/(R* E*² v))^{1/5},
//! F_max = 4/3 E* √R* δ_max^{3/2}.
//! Tolerance: 2 % on t_c and δ_max at Δt = t_c/200 (issue 2); at the default Δt
//! (0.15 T_R, ≈ 20–35 steps per contact) the numbers are reported and held to 2 % too
//! where they hold (interpolated crossing times make that possible).

use hop_core::World;
use hop_core::contact::damping::DampingModel;
use hop_core::material::Material;
use hop_core::world::TimeStep;
use hop_core::{Real, Vec2};
use hop_tests::{
    HertzPrediction, Impact, Target, e_star, hertz_prediction, impact_config, record_impact,
    rel_err, sphere_mass,
};

type W64 = World<f64, 4, 4, 1024>;
type W32 = World<f32, 4, 4, 1024>;

/// Two equal spheres of `mat`, radius `r`, approaching at relative speed `v` along x.
fn head_on<R: Real>(
    w: &mut World<R, 4, 4, 1024>,
    mat: Material,
    r: f64,
    v: f64,
    ts: TimeStep,
) -> (Impact, HertzPrediction, f64) {
    let size = 24.0 * r;
    w.configure(&impact_config(mat, r, size, ts, DampingModel::Seed))
        .expect("valid config");
    let dt = w.dt().to_f64();
    // start a few steps apart so the first crossing is interpolated, not placed
    let gap = 3.0 * v * dt + 1e-3 * r;
    let (xc, yc) = (0.5 * size, 0.5 * size);
    w.add_sphere(
        Vec2::new(R::from_f64(xc - r - 0.5 * gap), R::from_f64(yc)),
        R::from_f64(r),
    )
    .unwrap();
    w.add_sphere(
        Vec2::new(R::from_f64(xc + r + 0.5 * gap), R::from_f64(yc)),
        R::from_f64(r),
    )
    .unwrap();
    w.grains_mut().vel[0] = Vec2::new(R::from_f64(0.5 * v), R::ZERO);
    w.grains_mut().vel[1] = Vec2::new(R::from_f64(-0.5 * v), R::ZERO);
    let m = sphere_mass(r, mat.density);
    let pred = hertz_prediction(0.5 * m, 0.5 * r, e_star(&mat, &mat), v);
    let imp = record_impact(w, 0, Target::Sphere(1), 1_000_000).expect("impact completes");
    (imp, pred, dt)
}

fn elastic(mut m: Material) -> Material {
    m.restitution = 1.0;
    m.friction = 0.0;
    m.rolling_friction = 0.0;
    m
}

fn report(label: &str, imp: &Impact, p: &HertzPrediction, dt: f64) -> (f64, f64, f64) {
    let et = rel_err(imp.contact_time, p.contact_time);
    let ed = rel_err(imp.max_overlap, p.max_overlap);
    let ef = rel_err(imp.max_force, p.max_force);
    eprintln!(
        "{label}: dt={dt:.3e} s ({:.0} steps/contact) t_c={:.4e} (theory {:.4e}, err {:.3}%; \
         step-count {:.4e}) δ_max={:.4e} (theory {:.4e}, err {:.3}%) F_max={:.4e} (theory {:.4e}, err {:.3}%)",
        p.contact_time / dt,
        imp.contact_time,
        p.contact_time,
        100.0 * et,
        imp.contact_time_steps,
        imp.max_overlap,
        p.max_overlap,
        100.0 * ed,
        imp.max_force,
        p.max_force,
        100.0 * ef
    );
    (et, ed, ef)
}

#[test]
fn sand_spheres_head_on_match_hertz_at_fine_dt() {
    let mat = elastic(Material::sand(0.0, 0.0));
    let r = 6.3e-4;
    let mut w: Box<W64> = bytemuck::zeroed_box();
    for v in [0.01, 0.1, 1.0, 5.0] {
        let m = sphere_mass(r, mat.density);
        let tc = hertz_prediction(0.5 * m, 0.5 * r, e_star(&mat, &mat), v).contact_time;
        let (imp, p, dt) = head_on(&mut *w, mat, r, v, TimeStep::Fixed(tc / 200.0));
        let (et, ed, _) = report(&format!("sand f64 v={v}"), &imp, &p, dt);
        assert!(et < 0.02, "contact time off by {:.3}% at v={v}", 100.0 * et);
        assert!(ed < 0.02, "max overlap off by {:.3}% at v={v}", 100.0 * ed);
        // regression guard: at this resolution the DEM is within 0.1 % (measured 0.001 %)
        assert!(
            et < 1e-3 && ed < 1e-3,
            "fine-dt accuracy degraded: {et} {ed}"
        );
        // elastic: the rebound speed equals the approach speed
        let e = (imp.v_j[1][0] - imp.v_i[1][0]) / v;
        eprintln!("  elastic rebound ratio {e:.6}");
        assert!((e - 1.0).abs() < 1e-3, "elastic rebound ratio {e}");
    }
}

#[test]
fn sand_spheres_head_on_at_default_dt() {
    let mat = elastic(Material::sand(0.0, 0.0));
    let r = 6.3e-4;
    let mut w: Box<W64> = bytemuck::zeroed_box();
    let mut w32: Box<W32> = bytemuck::zeroed_box();
    for v in [0.01, 0.1, 1.0, 5.0] {
        let (imp, p, dt) = head_on(&mut *w, mat, r, v, TimeStep::RayleighFraction(0.15));
        let (et, ed, _) = report(&format!("sand f64 default dt v={v}"), &imp, &p, dt);
        assert!(et < 0.02 && ed < 0.02, "default dt: t_c {et}, δ {ed}");
        let (imp, p, dt) = head_on(&mut *w32, mat, r, v, TimeStep::RayleighFraction(0.15));
        let (et, ed, _) = report(&format!("sand f32 default dt v={v}"), &imp, &p, dt);
        assert!(et < 0.02 && ed < 0.02, "f32 default dt: t_c {et}, δ {ed}");
    }
}

/// Chung & Ooi (2011), test 1: elastic normal impact of two identical glass spheres,
/// R = 10 mm, E = 48 GPa, ν = 0.2, ρ = 2800 kg/m³, each moving at 10 m/s towards the
/// other. Published: F_max ≈ 10.70 kN, δ_max ≈ 274 µm, t_c ≈ 40.3 µs.
///
/// Which configuration? With m* = m/2, R* = R/2, E* = E/(2(1−ν²)) = 25 GPa and the relative
/// speed v = 20 m/s, the Hertz formulas give δ_max = 274.0 µm, F_max = 10.69 kN and
/// t_c = 2.943 δ_max/v = 40.3 µs: the published values. A sphere on a rigid plane at
/// 10 m/s (m* = m, R* = R, E* = E/(1−ν²)) would give δ_max = 137 µm and t_c = 40.3 µs ×
/// 2^{-1/5}·… ≠ the published set, so test 1 is the sphere–sphere case (a rigid plane
/// cannot be modelled here anyway: walls have a finite modulus).
#[test]
fn chung_ooi_test_1_glass_spheres() {
    let glass = Material {
        young: 4.8e10,
        poisson: 0.2,
        density: 2800.0,
        restitution: 1.0,
        friction: 0.0,
        rolling_friction: 0.0,
        ..Material::ZERO
    };
    let r = 0.010;
    let m = sphere_mass(r, glass.density);
    let p = hertz_prediction(0.5 * m, 0.5 * r, e_star(&glass, &glass), 20.0);
    eprintln!(
        "Chung & Ooi test 1, Hertz: F_max={:.4} kN δ_max={:.2} µm t_c={:.2} µs",
        p.max_force * 1e-3,
        p.max_overlap * 1e6,
        p.contact_time * 1e6
    );
    // the published numbers are the Hertz values of this configuration (0.5 % rounding)
    assert!(rel_err(p.max_force, 10.70e3) < 0.005);
    assert!(rel_err(p.max_overlap, 274e-6) < 0.005);
    assert!(rel_err(p.contact_time, 40.3e-6) < 0.005);
    // the rigid-plane alternative does not reproduce them
    let rigid_plane_delta =
        (15.0 * m * 100.0 / (16.0 * glass.young / (1.0 - 0.04) * r.sqrt())).powf(0.4);
    eprintln!(
        "  (sphere on rigid plane at 10 m/s would give δ_max={:.1} µm)",
        rigid_plane_delta * 1e6
    );
    assert!(rel_err(rigid_plane_delta, 274e-6) > 0.3);

    let mut w: Box<W64> = bytemuck::zeroed_box();
    for (label, ts) in [
        ("fine dt", TimeStep::Fixed(p.contact_time / 200.0)),
        ("default dt", TimeStep::RayleighFraction(0.15)),
    ] {
        let (imp, p, dt) = head_on(&mut *w, glass, r, 20.0, ts);
        let (et, ed, ef) = report(&format!("Chung-Ooi 1 {label}"), &imp, &p, dt);
        assert!(rel_err(imp.max_force, 10.70e3) < 0.02, "{label} F_max");
        assert!(rel_err(imp.max_overlap, 274e-6) < 0.02, "{label} δ_max");
        assert!(rel_err(imp.contact_time, 40.3e-6) < 0.02, "{label} t_c");
        assert!(et < 0.02 && ed < 0.02 && ef < 0.02);
    }
}
