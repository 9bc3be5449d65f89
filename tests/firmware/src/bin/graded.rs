//! The graded patch on the Cortex-M4F (issue 5, item 2): load a settled graded bed (fine
//! sand on a 3 × substrate, `hop_core::onboard::graded_patch_bed`) from flash into a static
//! `GradedPatchWorld` (219.2 KiB) and run a bounded segment of the study's hop on it
//! (`scenario::graded_segment`: the 5 ms rest and 2 ms of torquer spin-up), or with the
//! semihosting argument `whole` (`qemu … -append whole`) the whole hop
//! (`scenario::graded_hop`, ≈ 10¹¹ instructions: a benchmark, not part of the test suite).
//!
//! Logs the segment's `REC` records (compared bit for bit by `tests/tests/qemu_onboard/graded.rs`
//! with the same f32 computation on x86-64), its instruction count (`COUNT`, under
//! `qemu -icount shift=0`) and a closing `RESULT` line. Exits 0, or 2 on an engine error.
#![no_std]
#![no_main]

use hop_core::onboard::GradedPatchWorld;
use hop_firmware::scenario;
use hop_firmware::{ConstStaticCell, EXIT_ENGINE_ERROR, EXIT_PANIC, exit, icount, stack};

static WORLD: ConstStaticCell<GradedPatchWorld> = ConstStaticCell::new(GradedPatchWorld::new());

/// The command line holds `whole`.
fn whole_hop() -> bool {
    semihosting::experimental::env::args::<128>()
        .ok()
        .is_some_and(|args| args.skip(1).flatten().any(|a| a == "whole"))
}

fn rec(tag: &str, words: &[u32]) {
    defmt::println!("REC {=str} {=[?]}", tag, words);
}

#[cortex_m_rt::entry]
fn main() -> ! {
    let (Some(cp), Some(world)) = (cortex_m::Peripherals::take(), WORLD.try_take()) else {
        exit(EXIT_PANIC)
    };
    let whole = whole_hop();
    let within = if whole {
        None
    } else {
        Some(scenario::GRADED_SEGMENT_S)
    };
    let counter = icount::Counter::start(cp.SYST);
    let t = counter.insns();
    let segment = scenario::graded_hop(world, within);
    let insns = counter.insns() - t;
    let report = match segment {
        Ok(r) => r,
        Err(e) => {
            defmt::error!("graded hop failed: {}", e);
            exit(EXIT_ENGINE_ERROR)
        }
    };
    defmt::println!(
        "COUNT {=str} {=u64}",
        if whole {
            "graded_hop"
        } else {
            "graded_segment"
        },
        insns
    );
    rec("hop", &scenario::hop_words(&report));
    let d = world.digest();
    rec(
        "world",
        &[(d >> 32) as u32, d as u32, world.grains().len() as u32],
    );
    defmt::println!(
        "RESULT name=graded mode={=str} insns={=u64} steps={=u64} spheres={=usize} stack={=usize} outcome={=str}",
        if whole { "whole" } else { "segment" },
        insns,
        report.steps,
        world.grains().len(),
        stack::high_water(),
        report.outcome.name()
    );
    exit(0)
}
