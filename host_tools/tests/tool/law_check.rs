//! Chung & Ooi (2011) tests 5 and 6 against their reference curves, for every form of the
//! tangential spring (docs/DESIGN.md §2.2, §7; issue 21 item 1). The criterion is Kratos'
//! summed error Σ|y − y_ref| / Σ|y_ref|, which its benchmarks pass below 10 %.
//!
//! Test 5 (Maw, Barber & Fawcett's FEM): the summed error over the whole curve ≤ 10 % for
//! every form. In the mostly-sticking range V_t/(μ V_n) ≤ 1.2 no form reaches the FEM
//! (measured 69 % `history`, 52 % `rescale`, 55 % `force`, 44 % `rescale_force` at
//! f5037e7): the test pins that the seed's total spring is the furthest and that every
//! other form comes closer, and checks the sliding plateau, R ω′/(μ V_n) = −(1+e)/0.4 = −5
//! (rigid-body Coulomb impulse, I = 0.4 m R²), within 1 %.
//!
//! Test 6 (spinning Al-alloy sphere on a rigid plane; β = −v′_c/V_st against
//! x = 3.5 μ (1+e) V_n/V_st): where the sphere slides throughout (x < 1) every form gives
//! the rigid-body β = x − 1 within 0.002 and the reference within 0.02 (the digitised
//! points scatter up to 0.014 about that line), and Kratos' own compared points (its
//! "sliding regime", the six with x ≤ 1.19) pass its 10 %. Where the contact sticks
//! (x > 1) no form reaches the reference (summed errors 84–89 %, whole curve 37–39 %, at
//! c5a14c6); not every form is nearer than `history` there. The test pins what is
//! measured: those errors do not grow (whole ≤ 45 %, sticking ≤ 95 %), and for x ≥ 5.7,
//! where the reference contact point leaves still sliding forward at up to a third of
//! V_st (β_ref ≤ −0.17), every form's β lies between the reference and 0.

use hop_core::contact::tangential::TangentialModel;
use host_tools::law_check::{TEST5, TEST6, summed_error};

#[test]
fn test5_whole_curve_within_ten_percent_and_the_seed_spring_furthest_when_sticking() {
    let seed = TEST5.curve(TangentialModel::History).unwrap();
    for model in TangentialModel::ALL {
        let c = TEST5.curve(model).unwrap();
        eprintln!(
            "{:13}: summed error {:.3} whole, {:.3} sticking",
            model.name(),
            c.whole,
            c.sticking
        );
        assert!(c.whole <= 0.10, "{}: {:.3}", model.name(), c.whole);
        if model != TangentialModel::History {
            assert!(
                c.sticking < seed.sticking,
                "{}: {:.3} ≥ history's {:.3}",
                model.name(),
                c.sticking,
                seed.sticking
            );
        }
        for (&(x, _), &y) in TEST5.reference.iter().zip(&c.ys) {
            if x >= 7.0 {
                assert!((y + 5.0).abs() < 0.05, "{} at {x}: {y}", model.name());
            }
        }
    }
}

#[test]
fn test6_sliding_on_the_reference_and_the_sticking_miss_bounded() {
    for model in TangentialModel::ALL {
        let name = model.name();
        let c = TEST6.curve(model).unwrap();
        let kratos = summed_error(TEST6.reference, &c.ys, |x| x <= 1.19);
        eprintln!(
            "{name:13}: summed error {:.3} whole, {:.3} sticking, {:.3} sliding, {kratos:.3} \
             on Kratos' six points",
            c.whole, c.sticking, c.sliding
        );
        assert!(kratos <= 0.10, "{name}: {kratos:.3} on Kratos' points");
        assert!(
            c.whole <= 0.45,
            "{name}: {:.3} over the whole curve",
            c.whole
        );
        assert!(
            c.sticking <= 0.95,
            "{name}: {:.3} where it sticks",
            c.sticking
        );
        for (&(x, y_ref), &y) in TEST6.reference.iter().zip(&c.ys) {
            if x < 1.0 {
                assert!(
                    (y - (x - 1.0)).abs() <= 0.002,
                    "{name} at {x}: {y} vs x − 1"
                );
                assert!((y - y_ref).abs() <= 0.02, "{name} at {x}: {y} vs {y_ref}");
            }
            if x >= 5.7 {
                assert!((y_ref..=0.0).contains(&y), "{name} at {x}: {y} vs {y_ref}");
            }
        }
    }
}
