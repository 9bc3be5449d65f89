//! The onboard planner and one reduced-patch hop prediction on the Cortex-M4F (issue 5,
//! item 3): decode the host-built table from flash, run forward and inverse plans and a
//! ground-learning update, then predict one hop on the reduced DEM patch (a settled bed
//! from flash, loaded into a static world).
//!
//! Logs one `REC tag [words]` line per result (raw f32/f64 bits, compared by the host
//! with the same `scenario` code run on x86-64), one `COUNT what insns` line per timed
//! step (instructions under `qemu -icount shift=0`), and a closing `RESULT` line.
//! Exits 0, or 2 if the table does not decode or the patch hop cannot be set up.
#![no_std]
#![no_main]

use hop_core::onboard::{self, PatchWorld};
use hop_core::planner::{GroundEstimator, Planner};
use hop_firmware::scenario::{self, OnboardTable};
use hop_firmware::{ConstStaticCell, EXIT_ENGINE_ERROR, EXIT_PANIC, exit, icount, stack};

static TABLE: ConstStaticCell<OnboardTable> = ConstStaticCell::new(OnboardTable::empty());
static WORLD: ConstStaticCell<PatchWorld> = ConstStaticCell::new(PatchWorld::new());

fn rec(tag: &str, words: &[u32]) {
    defmt::println!("REC {=str} {=[?]}", tag, words);
}

#[cortex_m_rt::entry]
fn main() -> ! {
    let (Some(cp), Some(table), Some(world), Some(rigid), Some(limits)) = (
        cortex_m::Peripherals::take(),
        TABLE.try_take(),
        WORLD.try_take(),
        scenario::rigid(),
        scenario::limits(),
    ) else {
        exit(EXIT_PANIC)
    };
    let counter = icount::Counter::start(cp.SYST);
    let mut emit = rec;

    let t = counter.insns();
    let decoded = table.decode_into(scenario::HOST_TABLE);
    let decode_insns = counter.insns() - t;
    defmt::println!("COUNT decode {=u64}", decode_insns);
    if let Err(e) = decoded {
        defmt::error!("table rejected: {}", e);
        exit(EXIT_ENGINE_ERROR)
    }
    let table: &'static OnboardTable = table;
    let planner = Planner::from_table(table, rigid, limits);
    rec("source", &[u32::from(planner.table().is_some())]);

    for q in &scenario::FORWARD_QUERIES {
        let t = counter.insns();
        let r = planner.forward(core::hint::black_box(q));
        let n = counter.insns() - t;
        defmt::println!("COUNT forward {=u64}", n);
        scenario::emit_prediction(&mut emit, &r);
    }
    for q in &scenario::PLAN_REQUESTS {
        let t = counter.insns();
        let r = planner.plan(core::hint::black_box(q));
        let n = counter.insns() - t;
        defmt::println!("COUNT plan {=u64}", n);
        scenario::emit_plan(&mut emit, &r);
    }
    let t = counter.insns();
    let learned = planner.observe(&scenario::OBSERVATION);
    let mut ground = GroundEstimator::<{ scenario::CYCLE_HISTORY }>::new(scenario::PRIOR);
    let fused = match (&learned, ground.as_mut()) {
        (Ok(o), Ok(g)) => g.update(o).ok(),
        _ => None,
    };
    defmt::println!("COUNT learn {=u64}", counter.insns() - t);
    match learned {
        Ok(o) => rec("learn", &scenario::mu_words(&o)),
        Err(e) => rec("learn", &[0, scenario::plan_error_code(&e)]),
    }
    if let Some(e) = fused {
        rec("fused", &scenario::estimate_words(&e));
    }

    let t = counter.insns();
    let hop = onboard::predict_hop(
        world,
        scenario::PATCH_BED,
        scenario::PREDICT_OMEGA,
        f64::from(scenario::G),
    );
    let hop_insns = counter.insns() - t;
    let report = match hop {
        Ok(r) => r,
        Err(e) => {
            defmt::error!("patch hop failed: {}", e);
            exit(EXIT_ENGINE_ERROR)
        }
    };
    defmt::println!("COUNT patch_hop {=u64}", hop_insns);
    rec("hop", &scenario::hop_words(&report));
    rec(
        "world",
        &[
            (world.digest() >> 32) as u32,
            world.digest() as u32,
            world.grains().len() as u32,
        ],
    );
    defmt::println!("patch hop: {}", report);
    defmt::println!(
        "RESULT name=onboard decode_insns={=u64} patch_hop_insns={=u64} hop_steps={=u64} spheres={=usize} stack={=usize} outcome={=str}",
        decode_insns,
        hop_insns,
        report.steps,
        world.grains().len(),
        stack::high_water(),
        report.outcome.name()
    );
    exit(0)
}
