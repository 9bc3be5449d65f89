//! The hop cycle (`hop_firmware::cycle`) on the graded patch, planned from the table of
//! the full 16 081-sphere bed (`tables/paper_quick_4seeds`, `scenario::FULL_BED_TABLE`):
//! the onboard learner as a rover would fly it. The ground is the graded bed fixture
//! (sand μ 0.5, `scenario::GRADED_MU`, unknown to the planner, which starts from
//! μ = 0.3 ± 0.2). Four graded hops are 2.5·10¹¹ instructions: a benchmark, not part of
//! the test suite (`qemu_graded_cycle_matches_host`, ignored).
#![no_std]
#![no_main]

use hop_core::onboard::GradedPatchWorld;
use hop_firmware::cycle::{self, Cycle};
use hop_firmware::scenario::{self, OnboardTable};
use hop_firmware::{ConstStaticCell, EXIT_PANIC, exit, icount};

static TABLE: ConstStaticCell<OnboardTable> = ConstStaticCell::new(OnboardTable::empty());
static CYCLE: ConstStaticCell<Option<Cycle>> = ConstStaticCell::new(None);
static WORLD: ConstStaticCell<GradedPatchWorld> = ConstStaticCell::new(GradedPatchWorld::new());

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
        "graded_cycle",
        &counter,
        table,
        scenario::FULL_BED_TABLE,
        slot,
        world,
        scenario::GRADED_BED,
    )
}
