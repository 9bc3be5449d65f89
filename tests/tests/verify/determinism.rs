//! Determinism (DESIGN §7, STYLE §4.11.5, issue 2).
//!
//! * the same seed and parameters give a bit-identical `digest()` after a bed build, in
//!   f32 and in f64; a different seed gives a different digest;
//! * save → load gives the same digest, and continuing N steps after loading gives the
//!   same digest as continuing without the round trip;
//! * f32 and f64 settles of the same bed agree statistically: area fraction within 0.5 %
//!   (relative), surface height within one mean radius. No tolerance on digests.

use hop_core::World;
use hop_core::bed::{BedParams, BedReport, build_bed, load, save};
use hop_core::{Real, bed::BedError};

type W<Rl> = World<Rl, 512, 8, 2048>;

/// The bed of the statistical comparison: 400 spheres, fully settled.
fn params(seed: u64) -> BedParams {
    let mut p = BedParams::new(400, 0.03, 0.5, 0.1, seed);
    p.headroom = 0.01;
    p
}

/// A quicker bed for the bit-identity checks: 200 spheres, looser settle threshold
/// (1e-2 m g r per sphere) — still the full build path (lattice, settle, switch, relax).
fn quick(seed: u64) -> BedParams {
    let mut p = BedParams::new(200, 0.02, 0.5, 0.1, seed);
    p.headroom = 0.01;
    p.settle_energy_ratio = 1e-2;
    p
}

fn build<Rl: Real>(seed: u64) -> (Box<W<Rl>>, BedReport) {
    build_with::<Rl>(&params(seed))
}

fn build_with<Rl: Real>(p: &BedParams) -> (Box<W<Rl>>, BedReport) {
    let seed = p.seed;
    let mut w: Box<W<Rl>> = bytemuck::zeroed_box();
    let t = std::time::Instant::now();
    let rep = build_bed(&mut *w, p).expect("bed builds");
    eprintln!(
        "{} seed {seed}: {} steps in {:.2} s, φ={:.5}, surface={:.5} m, digest {:016x}",
        Rl::NAME,
        rep.settle_steps + rep.relax_steps,
        t.elapsed().as_secs_f64(),
        rep.stats.area_fraction,
        rep.stats.surface,
        w.digest()
    );
    (w, rep)
}

fn same_seed_same_digest<Rl: Real>() -> BedReport {
    let (a, ra) = build_with::<Rl>(&quick(1));
    let (b, _) = build_with::<Rl>(&quick(1));
    assert_eq!(
        a.digest(),
        b.digest(),
        "{}: same seed, different state",
        Rl::NAME
    );
    let (c, _) = build_with::<Rl>(&quick(2));
    assert_ne!(
        a.digest(),
        c.digest(),
        "{}: different seed, same state",
        Rl::NAME
    );
    ra
}

#[test]
fn bed_digest_is_reproducible_and_seed_dependent_f64() {
    same_seed_same_digest::<f64>();
}

#[test]
fn bed_digest_is_reproducible_and_seed_dependent_f32() {
    same_seed_same_digest::<f32>();
}

fn save_load_continue<Rl: Real>() -> Result<(), BedError> {
    let p = quick(3);
    let (mut a, _) = build_with::<Rl>(&p);
    let cfg = p.world_config()?;
    let mut buf = vec![0u8; 1 << 20];
    let len = save(&*a, &cfg, &mut buf)?;
    let mut b: Box<W<Rl>> = bytemuck::zeroed_box();
    let cfg_back = load(&mut *b, &buf[..len])?;
    assert_eq!(cfg_back, cfg);
    eprintln!(
        "{}: saved {len} bytes; digest before {:016x}, after load {:016x}",
        Rl::NAME,
        a.digest(),
        b.digest()
    );
    assert_eq!(a.digest(), b.digest(), "load does not restore the state");
    // perturb nothing, continue both
    for _ in 0..2000 {
        a.step().unwrap();
        b.step().unwrap();
    }
    eprintln!(
        "{}: after 2000 more steps {:016x} vs {:016x}",
        Rl::NAME,
        a.digest(),
        b.digest()
    );
    assert_eq!(a.digest(), b.digest(), "continuation after load diverges");
    // the continuation actually moved something: the digest differs from the saved one
    let mut c: Box<W<Rl>> = bytemuck::zeroed_box();
    load(&mut *c, &buf[..len])?;
    assert_ne!(c.digest(), a.digest());
    Ok(())
}

#[test]
fn save_load_continue_is_bit_identical_f64() {
    save_load_continue::<f64>().unwrap();
}

#[test]
fn save_load_continue_is_bit_identical_f32() {
    save_load_continue::<f32>().unwrap();
}

#[test]
fn f32_and_f64_settles_agree_statistically() {
    let mut phi = [0.0f64; 2];
    let mut surf = [0.0f64; 2];
    let seeds = [11u64, 12];
    for &s in &seeds {
        let (_, r64) = build::<f64>(s);
        let (_, r32) = build::<f32>(s);
        phi[0] += r64.stats.area_fraction / seeds.len() as f64;
        phi[1] += r32.stats.area_fraction / seeds.len() as f64;
        surf[0] += r64.stats.surface / seeds.len() as f64;
        surf[1] += r32.stats.surface / seeds.len() as f64;
    }
    let rel = (phi[1] - phi[0]).abs() / phi[0];
    eprintln!(
        "mean over seeds {seeds:?}: φ f64={:.5} f32={:.5} (rel diff {:.3}%), surface f64={:.5} f32={:.5}",
        phi[0],
        phi[1],
        100.0 * rel,
        surf[0],
        surf[1]
    );
    assert!(rel < 0.005, "area fractions differ by {:.3}%", 100.0 * rel);
    assert!((surf[1] - surf[0]).abs() < 6.3e-4);
}
