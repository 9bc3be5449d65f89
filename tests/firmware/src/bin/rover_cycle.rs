//! Example of hop-core in rover flight software: the table in flash (`include_bytes!`),
//! table, planner cycle and patch world in statics (no allocator), and the hop cycle
//! (`hop_firmware::cycle`) on the reduced patch.
//!
//! The torquer and the observation are `hop_core::onboard::PatchRover`: commanding ω runs
//! the reduced DEM patch on a settled bed whose sand μ (0.6, `scenario::PATCH_TRUE_MU`)
//! the planner does not know; it starts from μ = 0.3 ± 0.2, with the table built on the
//! same reduced patch (`scenario::PATCH_TABLE`).
#![no_std]
#![no_main]

use hop_core::onboard::PatchWorld;
use hop_firmware::cycle::{self, Cycle};
use hop_firmware::scenario::{self, OnboardTable};
use hop_firmware::{ConstStaticCell, EXIT_PANIC, exit, icount};

static TABLE: ConstStaticCell<OnboardTable> = ConstStaticCell::new(OnboardTable::empty());
static CYCLE: ConstStaticCell<Option<Cycle>> = ConstStaticCell::new(None);
static WORLD: ConstStaticCell<PatchWorld> = ConstStaticCell::new(PatchWorld::new());

#[cortex_m_rt::entry]
fn main() -> ! {
    let (Some(cp), Some(table), Some(slot), Some(world)) = (
        cortex_m::Peripherals::take(),
        TABLE.try_take(),
        CYCLE.try_take(),
        WORLD.try_take(),
    ) else {
        exit(EXIT_PANIC)
    };
    let counter = icount::Counter::start(cp.SYST);
    cycle::run(
        "rover_cycle",
        &counter,
        table,
        scenario::PATCH_TABLE,
        slot,
        world,
        scenario::PATCH_BED,
    )
}
