//! Oblique impact of a sphere on a wall (the floor), no gravity (DESIGN §7, issue 2).
//!
//! Theory: Maw, Barber & Fawcett (1976, 1981), in the notation of Thornton et al. (2011):
//! for a sphere (radius of gyration k, k² = 2/5 R²) on a half-space of the same material,
//! * χ = (1−ν)/(2−ν) · (1 + R²/k²) = 3.5 (1−ν)/(2−ν) (= 1.556 for ν = 0.2);
//! * normalised incidence ψ₁ = 2(1−ν)/(2−ν) · v_t / (μ v_n), where v_t is the tangential
//!   velocity of the contact point and v_n the normal approach speed;
//! * normalised reflection ψ₂ = 2(1−ν)/(2−ν) · v_t' / (μ v_n) (contact point, after).
//!
//! Rigid-body Coulomb theory: gross sliding throughout iff ψ₁ ≥ 2χ(1+e) (= 4χ for e = 1),
//! and then Δv_t(centre) = μ(1+e) v_n, Δω = (R/I) J_t, ψ₂ = ψ₁ − 2χ(1+e).
//! Elastic tangential compliance (MBF) extends gross sliding down to ψ₁ ≥ 4χ − 1 (e = 1);
//! below it the contact sticks for part of the impact (|J_t| < μ J_n) and in the
//! micro-slip range the contact point's tangential velocity reverses (ψ₂ < 0), which
//! rigid theory cannot give. At small ψ₁ the contact sticks throughout: the response is
//! linear, ψ₂/ψ₁ = the no-slip Hertz–Mindlin ratio (`hop_tests::no_slip_tangential_ratio`,
//! ≈ +1.03 for a solid sphere with ν = 0.2: the tangential oscillation of the contact
//! point nearly completes one period during the contact; a thin disc, χ ≈ 1.26, would
//! reverse instead).
//!
//! What is used: χ = 3.5(1−ν)/(2−ν), κ = k_t/S_n = 4G*/E* = 2(1−ν)/(2−ν) (same material).
//! Tolerances: sliding regime Δv_t = μ(1+e_n) v_n within 2 % (issue 2), with e_n the
//! measured normal rebound ratio, and ψ₂ = ψ₁ − 2χ(1+e_n) within 2 % of the jump; spin
//! consistent with the impulse, I Δω = R J_t, within δ_max/R + 0.5 % (the engine's lever
//! arm is R − δ) wherever |J_t| > 5 % of μ J_n; sticking throughout (ψ₁ ≤ 0.5): ψ₂/ψ₁
//! within 2 % of the no-slip ratio; transition (the smallest ψ₁ of the sweep at which
//! |J_t| reaches μ J_n within 0.5 %) within [4χ − 1.25, 4χ − 0.5] = MBF's 4χ − 1 with
//! ±0.25 / +0.5 slack for the sweep's step of 0.25 and the engine's total-spring form,
//! and strictly below the rigid-body 4χ; micro-slip: min ψ₂ < −0.5 (reversal).

use hop_core::World;
use hop_core::contact::damping::DampingModel;
use hop_core::material::Material;
use hop_core::world::TimeStep;
use hop_tests::{
    Target, e_star, hertz_prediction, impact_config, record_impact, sphere_inertia, sphere_mass,
};

type W = World<f64, 4, 4, 1024>;
const R: f64 = 6.3e-4;
const VN: f64 = 0.1;

struct Outcome {
    psi1: f64,
    psi2: f64,
    /// |J_t| / (μ J_n)
    ratio: f64,
    /// measured normal rebound ratio
    e_n: f64,
    /// |Δv_x| / (μ (1 + e_n) v_n)
    slide: f64,
    /// I Δω / (R J_t)
    spin: f64,
    max_overlap: f64,
}

fn impact(w: &mut W, mat: Material, psi1: f64) -> Outcome {
    let nu = mat.poisson;
    let kappa = 2.0 * (1.0 - nu) / (2.0 - nu);
    let mu = mat.friction;
    let vt = psi1 * mu * VN / kappa;
    let m = sphere_mass(R, mat.density);
    let tc = hertz_prediction(m, R, e_star(&mat, &mat), VN).contact_time;
    let size = 40.0 * R;
    w.configure(&impact_config(
        mat,
        R,
        size,
        TimeStep::Fixed(tc / 400.0),
        DampingModel::Calibrated,
    ))
    .expect("valid");
    let dt = w.dt();
    w.add_sphere(
        hop_core::Vec2::new(0.5 * size, R + 3.0 * VN * dt + 1e-4 * R),
        R,
    )
    .unwrap();
    w.grains_mut().vel[0] = hop_core::Vec2::new(vt, -VN);
    let imp = record_impact(w, 0, Target::Floor, 1_000_000).expect("impact");
    let [v0, v1] = imp.v_i;
    let [w0, w1] = imp.w_i;
    let jn = m * (v1[1] - v0[1]);
    let jt = m * (v1[0] - v0[0]);
    let e_n = -v1[1] / v0[1];
    let inertia = sphere_inertia(R, mat.density);
    // contact-point tangential velocity v_x + ω R (engine: lever (0, −R), spin ω ẑ × r)
    let vc1 = v1[0] + w1 * R;
    Outcome {
        psi1: kappa * (v0[0] + w0 * R) / (mu * VN),
        psi2: kappa * vc1 / (mu * VN),
        ratio: jt.abs() / (mu * jn),
        e_n,
        slide: (v1[0] - v0[0]).abs() / (mu * (1.0 + e_n) * VN),
        spin: inertia * (w1 - w0) / (R * jt),
        max_overlap: imp.max_overlap,
    }
}

fn sweep(mat: Material, psis: &[f64]) -> Vec<Outcome> {
    let mut w: Box<W> = bytemuck::zeroed_box();
    let out: Vec<Outcome> = psis.iter().map(|&p| impact(&mut w, mat, p)).collect();
    for o in &out {
        eprintln!(
            "  ψ1={:6.3} ψ2={:7.3} |Jt|/μJn={:.4} e_n={:.4} |Δv_t|/μ(1+e_n)v_n={:.4} IΔω/(R Jt)={:.4} δmax/R={:.4}",
            o.psi1,
            o.psi2,
            o.ratio,
            o.e_n,
            o.slide,
            o.spin,
            o.max_overlap / R
        );
    }
    out
}

fn psis() -> Vec<f64> {
    let mut p: Vec<f64> = (1..=40).map(|k| 0.25 * k as f64).collect();
    p.extend([12.0, 16.0, 25.0, 40.0]);
    p
}

#[test]
fn elastic_oblique_impact_follows_mbf_regimes() {
    let mut mat = Material::sand(0.3, 0.0);
    mat.restitution = 1.0;
    let nu = mat.poisson;
    let chi = 3.5 * (1.0 - nu) / (2.0 - nu);
    eprintln!(
        "e=1 μ=0.3 ν={nu}: χ={chi:.4}, MBF gross slip ψ1 ≥ 4χ−1 = {:.3}, rigid-body 4χ = {:.3}",
        4.0 * chi - 1.0,
        4.0 * chi
    );
    let no_slip = hop_tests::no_slip_tangential_ratio(2.0 * (1.0 - nu) / (2.0 - nu), 3.5);
    eprintln!("no-slip Hertz–Mindlin ψ2/ψ1 = {no_slip:.4}");
    let out = sweep(mat, &psis());
    let mut transition = None;
    let mut min_psi2 = f64::INFINITY;
    for o in &out {
        // Coulomb: the impulse never exceeds μ J_n
        assert!(o.ratio <= 1.0 + 1e-3, "ψ1={} |Jt|/μJn={}", o.psi1, o.ratio);
        // spin consistent with the tangential impulse
        if o.ratio > 0.05 {
            assert!(
                (o.spin - 1.0).abs() < o.max_overlap / R + 0.005,
                "ψ1={}: IΔω/(R Jt)={}",
                o.psi1,
                o.spin
            );
        }
        if transition.is_none() && o.ratio > 0.995 {
            transition = Some(o.psi1);
        }
        min_psi2 = min_psi2.min(o.psi2);
        if o.psi1 >= 4.0 * chi - 0.5 {
            // gross sliding: Δv_t = μ (1 + e_n) v_n, ψ2 = ψ1 − 2χ(1+e_n)
            assert!(
                (o.slide - 1.0).abs() < 0.02,
                "sliding ψ1={}: {}",
                o.psi1,
                o.slide
            );
            let psi2 = o.psi1 - 2.0 * chi * (1.0 + o.e_n);
            assert!(
                (o.psi2 - psi2).abs() < 0.02 * 2.0 * chi * (1.0 + o.e_n),
                "ψ2={} vs {psi2}",
                o.psi2
            );
        }
        if o.psi1 <= 4.0 * chi - 1.5 {
            assert!(
                o.ratio < 0.98,
                "partial sticking expected at ψ1={}: ratio {}",
                o.psi1,
                o.ratio
            );
        }
        if o.psi1 <= 0.5 {
            let r = o.psi2 / o.psi1;
            assert!(
                (r - no_slip).abs() < 0.02 * no_slip,
                "sticking throughout at ψ1={}: ψ2/ψ1={r}, no-slip theory {no_slip}",
                o.psi1
            );
        }
    }
    let t = transition.expect("a sliding regime");
    eprintln!(
        "transition to gross sliding at ψ1 ≈ {t:.2} (MBF {:.3}, rigid {:.3}); min ψ2 = {min_psi2:.3}",
        4.0 * chi - 1.0,
        4.0 * chi
    );
    assert!(
        t >= 4.0 * chi - 1.25 && t <= 4.0 * chi - 0.5,
        "transition at ψ1={t}, expected in [4χ−1.25, 4χ−0.5] = [{:.3}, {:.3}]",
        4.0 * chi - 1.25,
        4.0 * chi - 0.5
    );
    assert!(
        min_psi2 < -0.5,
        "no tangential reversal in the micro-slip range"
    );
}

#[test]
fn damped_oblique_impact_sliding_regime() {
    // e = 0.5 (calibrated), μ = 0.5: sliding where ψ1 ≥ 2χ(1+e_n) (rigid limit), checked
    // at 2 %, with e_n the measured normal rebound ratio
    let mut mat = Material::sand(0.5, 0.0);
    mat.restitution = 0.5;
    let nu = mat.poisson;
    let chi = 3.5 * (1.0 - nu) / (2.0 - nu);
    eprintln!("e=0.5 μ=0.5: 2χ(1+e) = {:.3}", 2.0 * chi * 1.5);
    let out = sweep(mat, &[0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0]);
    for o in &out {
        assert!(o.ratio <= 1.0 + 1e-3);
        if o.psi1 >= 2.0 * chi * (1.0 + o.e_n) {
            assert!(
                (o.slide - 1.0).abs() < 0.02,
                "sliding ψ1={}: |Δv_t|/μ(1+e_n)v_n = {}",
                o.psi1,
                o.slide
            );
        }
        if o.psi1 <= 1.0 {
            assert!(o.ratio < 0.98, "ψ1={} should stick", o.psi1);
        }
    }
}
