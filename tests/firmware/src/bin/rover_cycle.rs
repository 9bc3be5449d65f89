//! Example of hop-core in rover flight software (issue 5, item 4): the table in flash
//! (`include_bytes!`), table, planner cycle and patch world in statics (no allocator), and
//! the hop cycle plan → command the torquer → observe → update μ → plan again.
//!
//! The torquer and the observation are `hop_core::onboard::PatchRover`: commanding ω runs
//! the reduced DEM patch on a settled bed whose sand μ (0.6, `scenario::PATCH_TRUE_MU`)
//! the planner does not know; it starts from μ = 0.3 ± 0.2.
//!
//! Logs one `REC cycle [words]` line per hop (compared bit for bit with the host), one
//! `COUNT hop insns` per hop and a closing `RESULT` line. Exits 0, or 2 on an engine error.
#![no_std]
#![no_main]

use hop_core::onboard::{HopCycle, PatchRover, PatchWorld};
use hop_core::planner::{Direction, Planner};
use hop_firmware::scenario::{self, OnboardTable};
use hop_firmware::{ConstStaticCell, EXIT_ENGINE_ERROR, EXIT_PANIC, exit, icount, stack};

type Cycle = HopCycle<'static, { scenario::CYCLE_HISTORY }>;

static TABLE: ConstStaticCell<OnboardTable> = ConstStaticCell::new(OnboardTable::empty());
static CYCLE: ConstStaticCell<Option<Cycle>> = ConstStaticCell::new(None);
static WORLD: ConstStaticCell<PatchWorld> = ConstStaticCell::new(PatchWorld::new());

#[cortex_m_rt::entry]
fn main() -> ! {
    let (Some(cp), Some(table), Some(cycle), Some(world), Some(rigid), Some(limits)) = (
        cortex_m::Peripherals::take(),
        TABLE.try_take(),
        CYCLE.try_take(),
        WORLD.try_take(),
        scenario::rigid(),
        scenario::limits(),
    ) else {
        exit(EXIT_PANIC)
    };
    let counter = icount::Counter::start(cp.SYST);
    // The table in flash, decoded once into a static.
    if let Err(e) = table.decode_into(scenario::PATCH_TABLE) {
        defmt::error!("table rejected: {}", e);
        exit(EXIT_ENGINE_ERROR)
    }
    let table: &'static OnboardTable = table;
    let planner = Planner::from_table(table, rigid, limits);
    let Ok(c) = HopCycle::new(planner, scenario::PRIOR, scenario::CYCLE) else {
        exit(EXIT_ENGINE_ERROR)
    };
    let cycle = cycle.insert(c);
    // The integrator's torquer + observer: here the DEM patch with the hidden μ.
    let mut rover = PatchRover::new(world, scenario::PATCH_BED, f64::from(scenario::G));
    let mut total = 0u64;
    for (k, &d) in scenario::CYCLE_DISTANCES.iter().enumerate() {
        let t = counter.insns();
        let r = cycle.hop(d, Direction::Positive, &mut rover);
        let n = counter.insns() - t;
        total += n;
        match r {
            Ok(r) => {
                defmt::println!("COUNT hop {=u64}", n);
                defmt::println!(
                    "hop {=usize}: {=f32} m, ω {=f32} rad/s; predicted θ {=f32}° v {=f32} m/s; observed θ {=f32}° v {=f32} m/s; μ {=f32} ± {=f32} → {=f32} ± {=f32}",
                    k,
                    d,
                    r.plan.omega_rad_s,
                    r.plan.theta_deg,
                    r.plan.speed_m_s,
                    r.observed.theta_deg,
                    r.observed.speed_m_s,
                    r.estimate_before.mu,
                    r.estimate_before.sigma,
                    r.estimate.mu,
                    r.estimate.sigma
                );
                defmt::println!("REC cycle {=[?]}", scenario::cycle_words(&r).as_slice());
            }
            Err(e) => {
                defmt::error!("hop {=usize} failed: {}", k, e);
                exit(EXIT_ENGINE_ERROR)
            }
        }
    }
    let e = cycle.estimate();
    defmt::println!(
        "RESULT name=rover_cycle hops={=usize} mu={=f32} sigma={=f32} insns={=u64} stack={=usize}",
        scenario::CYCLE_DISTANCES.len(),
        e.mu,
        e.sigma,
        total,
        stack::high_water()
    );
    exit(0)
}
