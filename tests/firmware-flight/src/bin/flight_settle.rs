//! `settle`'s flight path: prepare the reduced patch's bed (lattice, settle, relax).
#![no_std]
#![no_main]

use core::hint::black_box;
use hop_flight_firmware::scenario::{self, PatchWorld};
use hop_flight_firmware::{ConstStaticCell, halt, keep};

static WORLD: ConstStaticCell<PatchWorld> = ConstStaticCell::new(PatchWorld::new());

#[cortex_m_rt::entry]
fn main() -> ! {
    let Some(world) = WORLD.try_take() else {
        halt()
    };
    if black_box(false) {
        keep(scenario::settle_prefix(world, black_box(1000)));
    } else {
        keep(scenario::settle(world));
    }
    keep(world.digest());
    #[cfg(feature = "planted-panic")]
    keep(black_box(&[1u8, 2, 3][..])[black_box(7)]);
    halt()
}
