//! The hop (DESIGN §2.5): place the rover on the bed, spin up the torquer, follow the
//! DEM until the rover is released (look-ahead), and report the launch state.

pub mod outcome;
pub mod release;
pub mod rigid;
pub mod run;

pub use outcome::{HopOutcome, HopReport, HopResult, HopSample, NoHop};
pub use rigid::{RigidGround, run_rigid_hop};
pub use run::{HopParams, place_rover_on_bed, run_hop};
