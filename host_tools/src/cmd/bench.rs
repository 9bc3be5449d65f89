//! `host-tools bench`: engine throughput on a settled bed, on one thread or with the force
//! evaluation spread over several (BENCHMARKS.md).

use anyhow::anyhow;
use hop_core::world::Stepper;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The bed to time.
    #[command(flatten)]
    pub settled: super::SettledBed,
    /// Steps to time (after 200 warm-up steps).
    #[arg(long, default_value_t = 2000)]
    pub steps: u64,
    /// Threads for the force evaluation (1: the serial pass).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=64))]
    pub threads: u16,
}

/// Runs `bench`: prints particle-steps per second of `World::step` (one thread) or of
/// `World::step_staged` (`--threads` > 1), per CPU-second and per wall-second.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let t = Instant::now();
    let (mut world, built) = a.settled.world()?;
    let prep = t.elapsed().as_secs_f64();
    if let Some(r) = built {
        println!(
            "bed {}: built in {prep:.1} s wall ({} settle + {} relax steps, area fraction {:.4})",
            a.settled.bed, r.settle_steps, r.relax_steps, r.stats.area_fraction
        );
    }
    let mut stepper = crate::threads::Threaded::new(usize::from(a.threads))?;
    for _ in 0..200 {
        stepper.step(&mut *world).map_err(|e| anyhow!("{e}"))?;
    }
    let n = world.grains().active_count() as f64;
    let builds0 = world.neighbour_builds();
    let t = Instant::now();
    let cpu0 = cpu_seconds();
    for _ in 0..a.steps {
        stepper.step(&mut *world).map_err(|e| anyhow!("{e}"))?;
    }
    let wall = t.elapsed().as_secs_f64();
    let cpu_end = cpu_seconds();
    println!(
        "neighbour list: {} entries ({:.2} per sphere, capacity {}), rebuilt {} times in {} steps",
        world.neighbour_entries(),
        world.neighbour_entries() as f64 / n,
        hop_core::neighbours::ENTRIES_PER_SPHERE,
        world.neighbour_builds() - builds0,
        a.steps
    );
    let cpu = cpu_end - cpu0;
    let rate = n * a.steps as f64 / wall;
    // On a shared machine the CPU time is the fair measure; wall time is printed too.
    println!(
        "CPU time {cpu:.2} s ({} thread(s)): {:.3e} particle-steps per CPU-second ({:.1} ns per particle-step)",
        a.threads,
        n * a.steps as f64 / cpu,
        1e9 * cpu / (n * a.steps as f64)
    );
    println!(
        "World<f64> step, bed {} ({} spheres, μ = {}, {} contacts): {} steps in {wall:.2} s = {:.3e} particle-steps/s ({:.1} ns per particle-step, Δt = {:.3e} s, {:.2} ms simulated per wall s)",
        a.settled.bed,
        n,
        a.settled.mu,
        world.contact_count(),
        a.steps,
        rate,
        1e9 / rate,
        world.dt(),
        world.dt() * a.steps as f64 / wall * 1e3
    );
    Ok(ExitCode::SUCCESS)
}

/// CPU time consumed by the process, all its threads (s).
fn cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_PROCESS_CPUTIME_ID is supported on
    // Linux.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    if rc == 0 {
        ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
    } else {
        f64::NAN
    }
}
