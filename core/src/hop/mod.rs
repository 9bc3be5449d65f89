//! The hop (DESIGN §2.5): place the rover on the bed, spin up the torquer, follow the
//! DEM until the rover is released (`release`), and report the launch state.

pub mod outcome;
pub mod release;
pub mod rigid;
pub mod run;

pub use outcome::{HopOutcome, HopReport, HopResult, HopSample, NoHop, NoHopReason};
pub use release::{HORIZON, ReleaseRule};
pub use rigid::{RigidGround, run_rigid_hop};
pub use run::{
    HOP_STEPS, HopParamError, HopParams, MAX_TIME, REST_TIME, STUCK_SPEED, place_rover_on_bed,
    run_hop, run_hop_with, run_placed_hop_with,
};

use crate::bed::BedParams;
use crate::error::ParamError;
use crate::world::GRAVITY;

/// Check a hop on sand against every physical range before any work (DESIGN §2.8): the
/// bed ([`BedParams::check_ranges`]), the hop's engine rules and ranges
/// ([`HopParams::validate`], [`HopParams::check_ranges`]), the scenario gravity `g` and
/// the hop's step count at the bed's time step.
///
/// # Errors
/// The first refusal; a quantity outside its range is [`ParamError::OutOfRange`].
pub fn check_scenario(bed: &BedParams, hop: &HopParams, g: f64) -> Result<(), ParamError> {
    bed.check_ranges()?;
    hop.validate()?;
    hop.check_ranges()?;
    GRAVITY.check(g)?;
    hop.steps(bed.world_config()?.dt()?)?;
    Ok(())
}

/// [`check_scenario`] for the rigid-ground reference: the ground's material and gravity,
/// the mean radius it stands in for, and the hop.
///
/// # Errors
/// As [`check_scenario`].
pub fn check_rigid_scenario(ground: &RigidGround, hop: &HopParams) -> Result<(), ParamError> {
    ground.ground.check_ranges()?;
    GRAVITY.check(ground.gravity)?;
    crate::bed::MEAN_RADIUS.check(ground.mean_radius)?;
    hop.validate()?;
    hop.check_ranges()?;
    hop.steps(ground.world_config().dt()?)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;
    use crate::range::RangeError;
    use crate::rover::RoverParams;

    fn study(mu: f64, mu_r: f64, omega: f64) -> HopParams {
        HopParams::study(RoverParams::study(Material::sand(mu, mu_r)), omega)
    }

    fn range_of(e: ParamError) -> RangeError {
        match e {
            ParamError::OutOfRange(r) => r,
            other => panic!("expected a range error, got {other:?}"),
        }
    }

    #[test]
    fn every_default_and_preset_lies_in_its_ranges() {
        for (mu, mu_r) in [(0.1, 0.1), (0.5, 0.2), (0.7, 0.3)] {
            for omega in [500.0, 1000.0, -2000.0] {
                let hop = study(mu, mu_r, omega);
                for bed in [
                    BedParams::new(2400, 0.16, mu, mu_r, 0),
                    BedParams::paper(mu, mu_r, 0),
                    BedParams::patch256(mu, mu_r, 0),
                    crate::onboard::patch_bed(mu, mu_r, 0),
                    crate::onboard::graded_patch_bed(mu, mu_r, 1),
                ] {
                    for g in [1.0e-6, 1.0e-5, 1.0e-4, 1.0e-3, 9.81] {
                        assert_eq!(check_scenario(&bed, &hop, g), Ok(()), "{bed:?}");
                    }
                }
                let sand = Material::sand(mu, mu_r);
                assert_eq!(
                    crate::onboard::patch_hop(sand, omega).check_ranges(),
                    Ok(())
                );
                for g in [1.0e-4, 1.0] {
                    assert_eq!(
                        check_rigid_scenario(&RigidGround::study(mu, g), &hop),
                        Ok(())
                    );
                }
            }
        }
    }

    #[test]
    fn the_issues_absurd_values_are_refused_naming_their_quantity() {
        let bed = BedParams::new(2400, 0.16, 0.5, 0.2, 0);
        let hop = study(0.5, 0.2, 1000.0);
        for mu in [0.0, 1.0e308, 4.9e-324] {
            let bed = BedParams::new(2400, 0.16, mu, 0.2, 0);
            let e = range_of(check_scenario(&bed, &study(mu, 0.2, 1000.0), 1e-4).unwrap_err());
            assert_eq!(e.range, &crate::material::FRICTION);
            assert_eq!(e.value.to_bits(), mu.to_bits());
        }
        let mut long = study(0.5, 0.2, 1.0e-3);
        long.max_time = 1.0e300;
        // The run limits are checked first; with a valid limit, ω is refused.
        let e = range_of(check_scenario(&bed, &long, 1e-4).unwrap_err());
        assert_eq!(e.range, &MAX_TIME);
        let mut slow = long;
        slow.max_time = 2.0;
        let e = range_of(check_scenario(&bed, &slow, 1e-4).unwrap_err());
        assert_eq!(e.range, &crate::rover::TORQUER_SPEED);
        assert_eq!(e.value, 1.0e-3);
        // The engine's own check refuses it too, before any step.
        assert_eq!(
            long.validate(),
            Err(ParamError::OutOfRange(RangeError {
                range: &MAX_TIME,
                value: 1.0e300
            }))
        );
        let mut rest = hop;
        rest.rest_time = 1.0e300;
        assert_eq!(range_of(rest.validate().unwrap_err()).range, &REST_TIME);
        // One sphere in a 0.2 m box: the rover would rest on the floor.
        let e =
            range_of(check_scenario(&BedParams::new(1, 0.2, 0.5, 0.2, 0), &hop, 1e-4).unwrap_err());
        assert_eq!(e.range, &crate::bed::BED_DEPTH);
        // Gravity outside [1e-6, 10].
        for g in [0.0, 1.0e-7, 11.0, f64::NAN] {
            let e = range_of(check_scenario(&bed, &hop, g).unwrap_err());
            assert_eq!(e.range, &GRAVITY);
        }
        // A minute of hop at a hundredth of the Rayleigh time is too many steps.
        let mut fine = bed;
        fine.time_step = crate::world::TimeStep::RayleighFraction(0.01);
        let mut minute = hop;
        minute.max_time = 60.0;
        let e = range_of(check_scenario(&fine, &minute, 1e-4).unwrap_err());
        assert_eq!(e.range, &HOP_STEPS);
        assert_eq!(check_scenario(&bed, &minute, 1e-4), Ok(()));
    }
}
