//! Single-contact experiments that check the contact law's forms against published
//! references (docs/DESIGN.md §2.2, §7): Chung & Ooi (2011) tests 5 and 6, impacts of an
//! elastic sphere on a plane at a constant normal speed, against the reference curves
//! digitised for Kratos Multiphysics' DEM benchmarks (DEMApplication, benchmarks 5 and 6).
//!
//! * Test 5 ([`TEST5`]): the sphere arrives without spin at growing tangential speeds;
//!   the rebound spin R ω′/(μ V_n) against the incidence V_t/(μ V_n), against Maw, Barber
//!   & Fawcett's finite-element curve. The experiment is dimensionless: it depends on the
//!   law and on ν only. Here a steel-like sphere (R = 2.5 mm, E = 200 GPa, ν = 0.3,
//!   ρ = 7 800 kg/m³, μ = 0.4, e = 1) meets a wall of the same material (the FEM reference
//!   is a sphere on a half-space of its own material) at V_n = 5 m/s.
//! * Test 6 ([`TEST6`]): the sphere arrives with no tangential speed of its centre but
//!   spinning, its contact point moving at V_st = R ω₀; β = −v′_c/V_st (v′_c the contact
//!   point's tangential speed after the impact, v_c = v_t + R ω in the plane) against
//!   x = 3.5 μ (1 + e) V_n/V_st (3.5 = 1 + m R²/I: x < 1 is where a rigid sphere slides
//!   throughout, β = x − 1). The benchmark's aluminium-alloy sphere (R = 0.1 m, E = 70 GPa,
//!   ν = 0.33, ρ = 2 700 kg/m³, μ = 0.4, e = 0.5) meets a rigid plane (E = 10²⁰ Pa, as the
//!   benchmark's wall) at V_n = 0.2 m/s. Definitions: Chung & Ooi 2011; Kratos'
//!   `Chung_Ooi_class.py`, `Benchmark6.get_final_data`.
//!
//! Each impact runs at Δt = t_c/400 (t_c the Hertz contact time at V_n). The criterion is
//! Kratos' summed error Σ|y − y_ref| / Σ|y_ref| over the compared points, which its
//! benchmarks pass below 10 % (`Chung_Ooi_class.py`, `compute_errors`).

use hop_core::World;
use hop_core::contact::damping::DampingModel;
use hop_core::contact::tangential::TangentialModel;
use hop_core::material::Material;
use hop_core::world::{TimeStep, WorldConfig};
use hop_core::{Real, Vec2};

/// The FEM curve of test 5 (Maw, Barber & Fawcett, as plotted by Chung & Ooi 2011 and
/// digitised for Kratos' DEM benchmarks): (V_t/(μ V_n), R ω′/(μ V_n)).
pub const TEST5_FEM: [(f64, f64); 17] = [
    (0.005780, 0.0),
    (0.317919, -0.186570),
    (0.595376, -0.405635),
    (0.890173, -0.665286),
    (1.184971, -0.981770),
    (1.531792, -1.355060),
    (1.895954, -1.793294),
    (2.277457, -2.320827),
    (2.763006, -2.856424),
    (3.300578, -3.440706),
    (3.890173, -4.041199),
    (4.687861, -4.568508),
    (5.658960, -4.941460),
    (7.028902, -4.940718),
    (9.040462, -4.972106),
    (12.335260, -4.970322),
    (18.803468, -4.974940),
];

/// Incidence below which the FEM contact sticks over part of the impact (MBF's
/// 4χ − 1 for ν = 0.3, over κ = 2(1−ν)/(2−ν): 5.8; the FEM points up to 1.2 are the
/// mostly-sticking ones the seed's law misses).
pub const TEST5_STICKING: f64 = 1.2;

/// The reference curve of test 6 for the aluminium-alloy sphere (Chung & Ooi 2011, as
/// digitised for Kratos' DEM benchmarks: `paper_data/benchmark6_graph1.dat`, the
/// "Al. alloy" set): (x = 3.5 μ (1 + e) V_n/V_st, β = −v′_c/V_st).
pub const TEST6_REF: [(f64, f64); 17] = [
    (0.176211, -0.820027),
    (0.352423, -0.633471),
    (0.550661, -0.444719),
    (0.770925, -0.242798),
    (0.969163, -0.027709),
    (1.189427, 0.097394),
    (1.453744, 0.119342),
    (1.740088, 0.099588),
    (2.092511, 0.057888),
    (2.488987, 0.005213),
    (2.995595, -0.049657),
    (3.634361, -0.100137),
    (4.515419, -0.139643),
    (5.748899, -0.174760),
    (7.819383, -0.207682),
    (11.894273, -0.258162),
    (24.008811, -0.341564),
];

/// The test-6 incidence above which a rigid sphere would stop slipping before it leaves
/// (x = 1): the sticking part of the curve is x > 1, the sliding part x < 1.
pub const TEST6_STICKING: f64 = 1.0;

type ImpactWorld = World<f64, 4, 4, 1024>;

/// The test-5 sphere's material with the tangential form `model`.
pub fn test5_material(model: TangentialModel) -> Material {
    Material {
        young: 2.0e11,
        poisson: 0.3,
        density: 7800.0,
        restitution: 1.0,
        friction: 0.4,
        rolling_friction: 0.0,
        rolling_damping: 0.0,
        tangential: model,
    }
}

/// The test-6 sphere's material (Kratos' benchmark 6, aluminium alloy) with the tangential
/// form `model`.
pub fn test6_material(model: TangentialModel) -> Material {
    Material {
        young: 7.0e10,
        poisson: 0.33,
        density: 2700.0,
        restitution: 0.5,
        friction: 0.4,
        rolling_friction: 0.0,
        rolling_damping: 0.0,
        tangential: model,
    }
}

/// Hertz contact time of a sphere of mass `m`, radius `r` on a half-space of effective
/// modulus `e_star` at speed `v`: 2.868 (m²/(R E*² v))^{1/5}.
fn hertz_contact_time(m: f64, r: f64, e_star: f64, v: f64) -> f64 {
    2.868 * (m * m / (r * e_star * e_star * v)).powf(0.2)
}

/// One impact: a sphere of radius `r` and material `sphere` meets the floor (material
/// `wall`, which sets the surface's constants) with velocity `vel` (`vel.y` < 0) and spin
/// `omega`. Returns the velocity and spin when the sphere leaves the floor.
///
/// # Errors
/// A failed step, or no rebound within 10⁶ steps.
fn impact(
    sphere: Material,
    wall: Material,
    damping: DampingModel,
    r: f64,
    vel: Vec2<f64>,
    omega: f64,
) -> anyhow::Result<(Vec2<f64>, f64)> {
    let vn = -vel.y;
    let m = 4.0 / 3.0 * core::f64::consts::PI * r * r * r * sphere.density;
    let e_star = 1.0
        / ((1.0 - sphere.poisson * sphere.poisson) / sphere.young
            + (1.0 - wall.poisson * wall.poisson) / wall.young);
    let tc = hertz_contact_time(m, r, e_star, vn);
    let size = 40.0 * r;
    let cfg = WorldConfig {
        sand: sphere,
        wall,
        damping,
        width: size,
        height: size,
        gravity: 0.0,
        min_radius: r,
        max_radius: r,
        time_step: TimeStep::Fixed(tc / 400.0),
        max_speed: 100.0,
        coarse_grain: 1.0,
    };
    let mut w: Box<ImpactWorld> = bytemuck::zeroed_box();
    w.configure(&cfg)?;
    let dt = w.dt().to_f64();
    w.add_sphere(Vec2::new(0.5 * size, r + 3.0 * vn * dt + 1e-4 * r), r)?;
    w.grains_mut().vel[0] = vel;
    w.grains_mut().omega[0] = omega;
    let mut touched = false;
    for _ in 0..1_000_000 {
        w.step()?;
        let overlap = r - w.grains().pos[0].y;
        if overlap > 0.0 {
            touched = true;
        } else if touched {
            return Ok((w.grains().vel[0], w.grains().omega[0]));
        }
    }
    anyhow::bail!("no rebound within 10⁶ steps (velocity {vel:?}, spin {omega})")
}

/// R ω′/(μ V_n) after a test-5 impact at incidence `x` = V_t/(μ V_n) with the
/// tangential form `model`.
///
/// # Errors
/// A failed step of the impact, or no rebound within 10⁶ steps.
pub fn test5_spin(model: TangentialModel, x: f64) -> anyhow::Result<f64> {
    let mat = test5_material(model);
    let (r, vn) = (2.5e-3, 5.0);
    let vel = Vec2::new(x * mat.friction * vn, -vn);
    let (_, omega) = impact(mat, mat, DampingModel::Seed, r, vel, 0.0)?;
    Ok(r * omega / (mat.friction * vn))
}

/// β = −v′_c/V_st after a test-6 impact at x = 3.5 μ (1 + e) V_n/V_st with the tangential
/// form `model`. The restitution is calibrated (a head-on impact rebounds at exactly
/// e = 0.5, the e in x).
///
/// # Errors
/// A failed step of the impact, or no rebound within 10⁶ steps.
pub fn test6_beta(model: TangentialModel, x: f64) -> anyhow::Result<f64> {
    let mat = test6_material(model);
    let rigid = Material {
        young: 1.0e20,
        ..mat
    };
    let (r, vn) = (0.1, 0.2);
    let v_st = 3.5 * mat.friction * (1.0 + mat.restitution) * vn / x;
    let (vel, omega) = impact(
        mat,
        rigid,
        DampingModel::Calibrated,
        r,
        Vec2::new(0.0, -vn),
        v_st / r,
    )?;
    Ok(-(vel.x + r * omega) / v_st)
}

/// One of Chung & Ooi's tests as this module runs it: the reference curve, the part of it
/// where the reference contact sticks, and the engine's experiment at one abscissa.
#[derive(Clone, Copy, Debug)]
pub struct LawCheck {
    /// Test number in Chung & Ooi (2011).
    pub number: u32,
    /// File stem of the CSV and the figure (`chung_ooi_test5`).
    pub stem: &'static str,
    /// What the figure shows.
    pub title: &'static str,
    /// The abscissa, in words and symbols.
    pub x_label: &'static str,
    /// The ordinate, in words and symbols.
    pub y_label: &'static str,
    /// The abscissa and ordinate in ASCII (CSV header comment, console).
    pub ascii: (&'static str, &'static str),
    /// The abscissa's short name (figure caption, console).
    pub x_short: &'static str,
    /// Where the reference comes from (legend).
    pub reference_label: &'static str,
    /// The setting (CSV header comment).
    pub setting: &'static str,
    /// The reference points (x, y).
    pub reference: &'static [(f64, f64)],
    /// The sticking part: the points with x in this closed range.
    pub sticking: (f64, f64),
    /// The engine's y at x for a tangential form.
    pub run: fn(TangentialModel, f64) -> anyhow::Result<f64>,
}

/// Chung & Ooi test 5.
pub const TEST5: LawCheck = LawCheck {
    number: 5,
    stem: "chung_ooi_test5",
    title: "Chung & Ooi test 5: rebound spin of an elastic sphere",
    x_label: "incidence V_t / (μ V_n)",
    y_label: "rebound spin R ω′ / (μ V_n)",
    ascii: ("V_t/(mu V_n)", "R omega'/(mu V_n)"),
    x_short: "V_t/(μV_n)",
    reference_label: "FEM (Maw, Barber & Fawcett)",
    setting: "steel-like sphere R 2.5 mm, E 200 GPa, nu 0.3, mu 0.4, e 1, V_n 5 m/s, dt t_c/400, \
              wall of the same material",
    reference: &TEST5_FEM,
    sticking: (0.0, TEST5_STICKING),
    run: test5_spin,
};

/// Chung & Ooi test 6.
pub const TEST6: LawCheck = LawCheck {
    number: 6,
    stem: "chung_ooi_test6",
    title: "Chung & Ooi test 6: spinning Al-alloy sphere on a rigid plane",
    x_label: "x = 3.5 μ (1 + e) V_n / V_st (log scale)",
    y_label: "β = −v′_c / V_st (contact point)",
    ascii: ("x = 3.5 mu (1+e) V_n/V_st", "beta = -v'_c/V_st"),
    x_short: "x",
    reference_label: "Chung & Ooi, Al alloy",
    setting: "Al-alloy sphere R 0.1 m, E 70 GPa, nu 0.33, rho 2700, mu 0.4, e 0.5 (calibrated), \
              V_n 0.2 m/s, no centre tangential speed, spin V_st/R, dt t_c/400, rigid plane (E 1e20 Pa)",
    reference: &TEST6_REF,
    sticking: (TEST6_STICKING, f64::INFINITY),
    run: test6_beta,
};

/// The engine's curve for one form against a test's reference.
#[derive(Clone, Debug)]
pub struct CurveCheck {
    /// The engine's y at each reference abscissa.
    pub ys: Vec<f64>,
    /// Summed error over the whole curve.
    pub whole: f64,
    /// Summed error over the sticking part.
    pub sticking: f64,
    /// Summed error over the rest (the sliding part).
    pub sliding: f64,
}

/// Kratos' summed relative error Σ|y − y_ref| / Σ|y_ref| over the reference points whose x
/// satisfies `keep`.
pub fn summed_error(reference: &[(f64, f64)], ys: &[f64], keep: impl Fn(f64) -> bool) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (&(x, y_ref), y) in reference.iter().zip(ys) {
        if keep(x) {
            num += (y - y_ref).abs();
            den += y_ref.abs();
        }
    }
    num / den
}

impl LawCheck {
    /// Whether the reference contact sticks at `x`.
    pub fn is_sticking(&self, x: f64) -> bool {
        (self.sticking.0..=self.sticking.1).contains(&x)
    }

    /// The engine's curve for `model` at the reference abscissas and its summed errors.
    ///
    /// # Errors
    /// A failed impact.
    pub fn curve(&self, model: TangentialModel) -> anyhow::Result<CurveCheck> {
        let ys = self
            .reference
            .iter()
            .map(|&(x, _)| (self.run)(model, x))
            .collect::<anyhow::Result<Vec<f64>>>()?;
        Ok(CurveCheck {
            whole: summed_error(self.reference, &ys, |_| true),
            sticking: summed_error(self.reference, &ys, |x| self.is_sticking(x)),
            sliding: summed_error(self.reference, &ys, |x| !self.is_sticking(x)),
            ys,
        })
    }
}
