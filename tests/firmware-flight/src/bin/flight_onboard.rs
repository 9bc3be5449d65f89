//! `onboard`'s flight path: decode the table, plan forward and inverse, learn μ from an
//! observation, predict one hop on the reduced patch.
#![no_std]
#![no_main]

use core::hint::black_box;
use hop_core::onboard::{self, PatchWorld};
use hop_core::planner::{GroundEstimator, Planner};
use hop_flight_firmware::scenario::{self, OnboardTable};
use hop_flight_firmware::{ConstStaticCell, halt, keep};

static TABLE: ConstStaticCell<OnboardTable> = ConstStaticCell::new(OnboardTable::empty());
static WORLD: ConstStaticCell<PatchWorld> = ConstStaticCell::new(PatchWorld::new());

#[cortex_m_rt::entry]
fn main() -> ! {
    let (Some(table), Some(world), Some(rigid), Some(limits)) = (
        TABLE.try_take(),
        WORLD.try_take(),
        scenario::rigid(),
        scenario::limits(),
    ) else {
        halt()
    };
    if table.decode_into(black_box(scenario::HOST_TABLE)).is_err() {
        halt()
    }
    let table: &'static OnboardTable = table;
    let planner = Planner::from_table(table, rigid, limits);
    for q in &scenario::FORWARD_QUERIES {
        keep(planner.forward(black_box(q)));
    }
    for q in &scenario::PLAN_REQUESTS {
        keep(planner.plan(black_box(q)));
    }
    let learned = planner.observe(black_box(&scenario::OBSERVATION));
    let mut ground =
        GroundEstimator::<{ scenario::CYCLE_HISTORY }>::new(black_box(scenario::PRIOR));
    if let (Ok(o), Ok(g)) = (&learned, ground.as_mut()) {
        keep(g.update(o));
    }
    keep(onboard::predict_hop(
        world,
        black_box(scenario::PATCH_BED),
        black_box(scenario::PREDICT_OMEGA),
        black_box(f64::from(scenario::G)),
    ));
    halt()
}
