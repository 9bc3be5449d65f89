//! `graded`'s flight path: load the settled graded bed and run the study's hop on it.
#![no_std]
#![no_main]

use core::hint::black_box;
use hop_core::onboard::GradedPatchWorld;
use hop_flight_firmware::{ConstStaticCell, halt, keep, scenario};

static WORLD: ConstStaticCell<GradedPatchWorld> = ConstStaticCell::new(GradedPatchWorld::new());

#[cortex_m_rt::entry]
fn main() -> ! {
    let Some(world) = WORLD.try_take() else {
        halt()
    };
    let within = black_box(Some(scenario::GRADED_SEGMENT_S));
    keep(scenario::graded_hop(world, within));
    keep(world.digest());
    halt()
}
