//! Chung & Ooi (2011) test 5 against the FEM curve of Maw, Barber & Fawcett, for every
//! form of the tangential spring (docs/DESIGN.md §2.2, §7; issue 21 item 1).
//!
//! Criteria: Kratos' summed error Σ|y − y_FEM| / Σ|y_FEM| over the whole curve ≤ 10 % for
//! every form. In the mostly-sticking range V_t/(μ V_n) ≤ 1.2 no form reaches the FEM
//! (measured 69 % `history`, 52 % `rescale`, 55 % `force`, 44 % `rescale_force` at
//! f5037e7): the test pins that the seed's total spring is the furthest and that every
//! other form comes closer, and checks the sliding plateau, R ω′/(μ V_n) = −(1+e)/0.4 = −5
//! (rigid-body Coulomb impulse, I = 0.4 m R²), within 1 %.

use hop_core::contact::tangential::TangentialModel;
use host_tools::law_check::{TEST5_FEM, TEST5_STICKING, test5_curve};

#[test]
fn test5_whole_curve_within_ten_percent_and_the_seed_spring_furthest_when_sticking() {
    let (_, seed_sticking) = test5_curve(TangentialModel::History, TEST5_STICKING).unwrap();
    for model in TangentialModel::ALL {
        let (ys, whole) = test5_curve(model, f64::INFINITY).unwrap();
        let (_, sticking) = test5_curve(model, TEST5_STICKING).unwrap();
        eprintln!(
            "{:13}: summed error {:.3} whole, {:.3} sticking",
            model.name(),
            whole,
            sticking
        );
        assert!(whole <= 0.10, "{}: {whole:.3}", model.name());
        if model != TangentialModel::History {
            assert!(
                sticking < seed_sticking,
                "{}: {sticking:.3} ≥ history's {seed_sticking:.3}",
                model.name()
            );
        }
        for (&(x, _), &y) in TEST5_FEM.iter().zip(&ys) {
            if x >= 7.0 {
                assert!((y + 5.0).abs() < 0.05, "{} at {x}: {y}", model.name());
            }
        }
    }
}
