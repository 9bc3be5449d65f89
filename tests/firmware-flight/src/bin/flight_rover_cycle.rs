//! `rover_cycle`'s flight path: the hop cycle plan → torquer → observe → learn μ → plan,
//! the torquer and observer being the reduced patch.
#![no_std]
#![no_main]

use core::hint::black_box;
use hop_core::onboard::{HopCycle, PatchRover, PatchWorld};
use hop_core::planner::{Direction, Planner};
use hop_flight_firmware::scenario::{self, OnboardTable};
use hop_flight_firmware::{ConstStaticCell, halt, keep};

type Cycle = HopCycle<'static, { scenario::CYCLE_HISTORY }>;

static TABLE: ConstStaticCell<OnboardTable> = ConstStaticCell::new(OnboardTable::empty());
static CYCLE: ConstStaticCell<Option<Cycle>> = ConstStaticCell::new(None);
static WORLD: ConstStaticCell<PatchWorld> = ConstStaticCell::new(PatchWorld::new());

#[cortex_m_rt::entry]
fn main() -> ! {
    let (Some(table), Some(cycle), Some(world), Some(rigid), Some(limits)) = (
        TABLE.try_take(),
        CYCLE.try_take(),
        WORLD.try_take(),
        scenario::rigid(),
        scenario::limits(),
    ) else {
        halt()
    };
    if table.decode_into(black_box(scenario::PATCH_TABLE)).is_err() {
        halt()
    }
    let table: &'static OnboardTable = table;
    let planner = Planner::from_table(table, rigid, limits);
    let Ok(c) = HopCycle::new(
        planner,
        black_box(scenario::PRIOR),
        black_box(scenario::CYCLE),
    ) else {
        halt()
    };
    let cycle = cycle.insert(c);
    let mut rover = PatchRover::new(
        world,
        black_box(scenario::PATCH_BED),
        black_box(f64::from(scenario::G)),
    );
    for &d in &scenario::CYCLE_DISTANCES {
        keep(cycle.hop(black_box(d), Direction::Positive, &mut rover));
    }
    halt()
}
