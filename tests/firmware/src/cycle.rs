//! The rover cycle as flight software runs it (plan → command the torquer → observe →
//! update μ → plan again), on any patch world: the table decoded once from flash into a
//! static, the planner and the cycle in statics, the DEM patch with a hidden μ as the
//! torquer and the observer (`hop_core::onboard::PatchRover`).
//!
//! Logs one `REC cycle [words]` line per hop (compared bit for bit with the host), one
//! `COUNT hop insns` per hop and a closing `RESULT` line; exits 0, or 2 on an engine error.

use hop_core::World;
use hop_core::onboard::{HopCycle, PatchRover};
use hop_core::planner::{Direction, Planner};

use crate::scenario::{self, OnboardTable};
use crate::{EXIT_ENGINE_ERROR, exit, icount, stack};

/// The cycle the firmware keeps in a static.
pub type Cycle = HopCycle<'static, { scenario::CYCLE_HISTORY }>;

/// Runs [`scenario::CYCLE_DISTANCES`] as a cycle of hops planned from the table
/// `table_bytes` (decoded into `table`), each hop simulated in `world` on the saved bed
/// `bed`; `name` names the firmware in the `RESULT` line. Never returns.
pub fn run<const N: usize, const K: usize, const C: usize, const M: usize>(
    name: &str,
    counter: &icount::Counter,
    table: &'static mut OnboardTable,
    table_bytes: &[u8],
    slot: &'static mut Option<Cycle>,
    world: &mut World<f32, N, K, C, M>,
    bed: &[u8],
) -> ! {
    let (Some(rigid), Some(limits)) = (scenario::rigid(), scenario::limits()) else {
        exit(EXIT_ENGINE_ERROR)
    };
    if let Err(e) = table.decode_into(table_bytes) {
        defmt::error!("table rejected: {}", e);
        exit(EXIT_ENGINE_ERROR)
    }
    let table: &'static OnboardTable = table;
    let planner = Planner::from_table(table, rigid, limits);
    let Ok(c) = HopCycle::new(planner, scenario::PRIOR, scenario::CYCLE) else {
        exit(EXIT_ENGINE_ERROR)
    };
    let cycle = slot.insert(c);
    let mut rover = PatchRover::new(world, bed, f64::from(scenario::G));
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
        "RESULT name={=str} hops={=usize} mu={=f32} sigma={=f32} insns={=u64} stack={=usize}",
        name,
        scenario::CYCLE_DISTANCES.len(),
        e.mu,
        e.sigma,
        total,
        stack::high_water()
    );
    exit(0)
}

/// The statics and the entry point of a cycle firmware: `cycle_firmware!(name, World
/// type, table bytes, bed bytes)` keeps the table, the cycle and the world in statics and
/// runs [`run`].
#[macro_export]
macro_rules! cycle_firmware {
    ($name:literal, $world:ty, $table:expr, $bed:expr) => {
        static TABLE: $crate::ConstStaticCell<$crate::scenario::OnboardTable> =
            $crate::ConstStaticCell::new($crate::scenario::OnboardTable::empty());
        static CYCLE: $crate::ConstStaticCell<Option<$crate::cycle::Cycle>> =
            $crate::ConstStaticCell::new(None);
        static WORLD: $crate::ConstStaticCell<$world> =
            $crate::ConstStaticCell::new(<$world>::new());

        #[cortex_m_rt::entry]
        fn main() -> ! {
            let (Some(cp), Some(table), Some(slot), Some(world)) = (
                cortex_m::Peripherals::take(),
                TABLE.try_take(),
                CYCLE.try_take(),
                WORLD.try_take(),
            ) else {
                $crate::exit($crate::EXIT_PANIC)
            };
            let counter = $crate::icount::Counter::start(cp.SYST);
            $crate::cycle::run($name, &counter, table, $table, slot, world, $bed)
        }
    };
}
