//! The on-target settle: the 256-sphere patch bed (`scenario::settle`) in f32 on the
//! Cortex-M4F, with the world in a `static` (`.bss`).
//!
//! Logs (defmt) one `RESULT` line: the state digest, step and particle counts, and the
//! instruction counts (exact under `qemu -icount shift=0`); then one `STATE` line per sphere
//! with the raw bits of its state, so that the host can report the exact difference if the
//! digests ever disagree. Exits 0 on success, 2 on an engine error.
//!
//! With the semihosting argument `steps=N` (`qemu … -append steps=N`) it runs only
//! `scenario::settle_prefix(N)`: the lattice and N steps, for cheap repeated boots.
#![no_std]
#![no_main]

use hop_firmware::scenario::{self, PatchWorld};
use hop_firmware::{ConstStaticCell, EXIT_ENGINE_ERROR, EXIT_PANIC, exit, icount, stack};

static WORLD: ConstStaticCell<PatchWorld> = ConstStaticCell::new(PatchWorld::new());

/// `Some(N)` if the command line holds `steps=N`.
fn prefix_steps() -> Option<u64> {
    let args = semihosting::experimental::env::args::<128>().ok()?;
    args.skip(1)
        .flatten()
        .find_map(|a| a.strip_prefix("steps=")?.parse().ok())
}

#[cortex_m_rt::entry]
fn main() -> ! {
    let Some(cp) = cortex_m::Peripherals::take() else {
        exit(EXIT_PANIC)
    };
    let Some(world) = WORLD.try_take() else {
        exit(EXIT_PANIC)
    };
    let prefix = prefix_steps();
    let counter = icount::Counter::start(cp.SYST);
    let outcome = match prefix {
        Some(n) => scenario::settle_prefix(world, n).map(|()| None),
        None => scenario::settle(world).map(Some),
    };
    let insns = counter.insns();
    let report = match outcome {
        Ok(r) => r,
        Err(e) => {
            defmt::error!("settle failed after {=u64} steps: {}", world.steps(), e);
            exit(EXIT_ENGINE_ERROR)
        }
    };
    let steps = world.steps();
    let particles = world.grains().len() as u64;
    let (settle_steps, relax_steps) =
        report.map_or((steps, 0), |r| (r.settle_steps, r.relax_steps));
    defmt::println!(
        "RESULT name=settle mode={=str} digest={=u64} steps={=u64} settle_steps={=u64} relax_steps={=u64} particles={=u64} insns={=u64} insns_per_step={=u64} insns_per_particle_step_x100={=u64} stack={=usize} contacts={=usize}",
        if prefix.is_some() { "prefix" } else { "full" },
        world.digest(),
        steps,
        settle_steps,
        relax_steps,
        particles,
        insns,
        insns / steps.max(1),
        insns * 100 / (steps * particles).max(1),
        stack::high_water(),
        world.contact_count()
    );
    if let Some(r) = report {
        defmt::println!(
            "bed: area fraction {=f64}, max overlap/r {=f64}, surface {=f64} m, settle energy {=f64} J (threshold {=f64} J)",
            r.stats.area_fraction,
            r.stats.max_overlap_ratio,
            r.stats.surface,
            r.settle_energy,
            r.energy_threshold
        );
    }
    for i in 0..world.grains().len() {
        if let Some(b) = scenario::sphere_bits(world, i) {
            defmt::println!(
                "STATE {=usize} {=u32} {=u32} {=u32} {=u32} {=u32}",
                i,
                b[0],
                b[1],
                b[2],
                b[3],
                b[4]
            );
        }
    }
    exit(0)
}
