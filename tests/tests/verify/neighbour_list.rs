//! The Verlet neighbour list never misses a contact (core/src/neighbours.rs).
//!
//! Two worlds run the same spheres: one keeps its list as long as its displacement bound
//! allows, the other is forced to rebuild it before every step (`grains_mut`, which a grid
//! scan of every step amounts to). Their digests must agree bit for bit at every step: a
//! pair the list left out that came into contact would change a force. A dense gas of
//! spheres at up to 0.5 m/s under 9.81 m/s² (the settling regime) in f32 and f64, and a
//! graded pair of species (cells sized by the coarse radius).

use hop_core::World;
use hop_core::bed::{BedParams, place_lattice};
use hop_core::{Real, Vec2};
use hop_tests::SplitMix;

type W<Rl> = World<Rl, 600, 4, 4096>;

fn same_with_and_without_reuse<Rl: Real>(p: &BedParams, speed: f64, steps: u64) {
    let mut kept: Box<W<Rl>> = bytemuck::zeroed_box();
    place_lattice(&mut *kept, p).expect("lattice");
    let mut rng = SplitMix::new(11);
    for v in kept.grains_mut().vel.iter_mut().take(p.count as usize) {
        *v = Vec2::new(
            Rl::from_f64(rng.range(-speed, speed)),
            Rl::from_f64(rng.range(-speed, speed)),
        );
    }
    let mut fresh = kept.clone();
    let mut reused = 0;
    for k in 0..steps {
        let _ = fresh.grains_mut();
        kept.step().expect("step");
        fresh.step().expect("step");
        assert_eq!(
            kept.digest(),
            fresh.digest(),
            "{}: the kept list diverged at step {k}",
            Rl::NAME
        );
        reused = reused.max(k + 1 - kept.neighbour_builds());
    }
    assert!(reused > steps / 2, "the list was rebuilt nearly every step");
}

fn gas() -> BedParams {
    let mut p = BedParams::new(500, 0.03, 0.5, 0.2, 3);
    p.headroom = 0.02;
    p
}

#[test]
fn a_kept_neighbour_list_finds_every_contact_f64() {
    same_with_and_without_reuse::<f64>(&gas(), 0.5, 3000);
}

#[test]
fn a_kept_neighbour_list_finds_every_contact_f32() {
    same_with_and_without_reuse::<f32>(&gas(), 0.5, 3000);
}

#[test]
fn a_kept_neighbour_list_finds_every_contact_graded() {
    let mut p = BedParams::new(500, 0.06, 0.5, 0.2, 5).with_coarse_substrate(2.0, 300);
    p.headroom = 0.02;
    same_with_and_without_reuse::<f64>(&p, 0.5, 3000);
}

/// Two equal spheres two cells apart (cells exactly 2 r wide) but within r_i + r_j + skin
/// of each other, closing at 2 × 0.1 m/s: the list must hold the pair although a scan of
/// the 3 × 3 cells around either sphere does not reach the other one.
#[test]
fn a_pair_two_cells_apart_within_the_skin_is_listed() {
    use hop_core::contact::damping::DampingModel;
    use hop_core::material::Material;
    use hop_core::world::{TimeStep, WorldConfig};
    let r = 6.0e-4;
    let cfg = WorldConfig {
        sand: Material::sand(0.5, 0.2),
        wall: Material::sand(0.5, 0.2),
        damping: DampingModel::Seed,
        width: 20.0 * r,
        height: 20.0 * r,
        gravity: 0.0,
        min_radius: r,
        max_radius: r,
        time_step: TimeStep::RayleighFraction(0.15),
        max_speed: 10.0,
        coarse_grain: 1.0,
    };
    let mut kept: Box<W<f64>> = bytemuck::zeroed_box();
    kept.configure(&cfg).unwrap();
    // Cells [0, 2r), [2r, 4r), [4r, 6r): A near the right edge of the first, B near the
    // left edge of the third; 2.2 r apart (the skin is 0.3 r).
    let a = kept.add_sphere(Vec2::new(1.9 * r, 10.0 * r), r).unwrap() as usize;
    let b = kept.add_sphere(Vec2::new(4.1 * r, 10.0 * r), r).unwrap() as usize;
    kept.grains_mut().vel[a] = Vec2::new(0.1, 0.0);
    kept.grains_mut().vel[b] = Vec2::new(-0.1, 0.0);
    let mut fresh = kept.clone();
    let mut touched = false;
    for k in 0..400 {
        let _ = fresh.grains_mut();
        kept.step().unwrap();
        fresh.step().unwrap();
        touched |= fresh.contact_count() > 0;
        assert_eq!(kept.digest(), fresh.digest(), "diverged at step {k}");
    }
    assert!(touched, "the spheres met");
    assert!(
        kept.neighbour_builds() < 10,
        "{} builds",
        kept.neighbour_builds()
    );
}

/// Spheres put back on their sites between steps (`World::place_spheres`, as a graded bed
/// holds its fine layer while the substrate settles) keep the list, and give the same
/// bits as a world that forgets it (`grains_mut`) every step; a move across the box, into
/// the other spheres, makes the next step rebuild it.
#[test]
fn placing_spheres_keeps_the_list_and_every_contact() {
    let p = gas();
    let mut kept: Box<W<f64>> = bytemuck::zeroed_box();
    place_lattice(&mut *kept, &p).expect("lattice");
    let mut rng = SplitMix::new(5);
    for v in kept.grains_mut().vel.iter_mut().take(p.count as usize) {
        *v = Vec2::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3));
    }
    let held: Vec<Vec2<f64>> = kept.grains().pos[..40].to_vec();
    let mut fresh = kept.clone();
    let hold = |spheres: &mut hop_core::world::SpherePlacer<'_, f64, 600>| {
        for (i, at) in held.iter().enumerate() {
            assert!(spheres.place(i, *at, Vec2::zeros(), 0.0));
        }
    };
    let steps = 2000;
    for k in 0..steps {
        kept.step().expect("step");
        fresh.step().expect("step");
        kept.place_spheres(hold);
        let g = fresh.grains_mut();
        for (i, at) in held.iter().enumerate() {
            (g.pos[i], g.vel[i], g.omega[i]) = (*at, Vec2::zeros(), 0.0);
        }
        assert_eq!(kept.digest(), fresh.digest(), "diverged at step {k}");
    }
    let builds = kept.neighbour_builds();
    assert!(builds < steps / 2, "{builds} builds in {steps} steps");
    // Sphere 0 jumps across the box onto the highest sphere, pressing into it by 10⁻³ of
    // its radius and clear of every other one: the next step must find that contact.
    let g = kept.grains();
    let top = (1..g.len())
        .max_by(|&a, &b| g.pos[a].y.total_cmp(&g.pos[b].y))
        .expect("spheres");
    let reach = g.radius[top] + g.radius[0];
    let onto = g.pos[top] + Vec2::new(0.0, reach - 1.0e-3 * g.radius[0]);
    let gap = (1..g.len())
        .filter(|&j| j != top)
        .map(|j| hop_core::math::norm(&(g.pos[j] - onto)) - g.radius[j] - g.radius[0])
        .fold(f64::INFINITY, f64::min);
    assert!(gap > 0.0, "gap {gap}");
    assert!(
        hop_core::math::norm(&(onto - g.pos[0])) > 0.01,
        "not a jump"
    );
    let placed = kept.place_spheres(|s| s.place(0, onto, Vec2::zeros(), 0.0));
    assert!(placed);
    fresh.grains_mut().pos[0] = onto;
    fresh.grains_mut().vel[0] = Vec2::zeros();
    for k in 0..200 {
        kept.step().expect("step");
        fresh.step().expect("step");
        assert_eq!(
            kept.digest(),
            fresh.digest(),
            "diverged at step {k} after the jump"
        );
        assert!(k > 0 || fresh.contact_count() > 0);
    }
    assert!(
        kept.neighbour_builds() > builds,
        "the jump did not rebuild the list"
    );
    assert!(!kept.place_spheres(|s| s.place(600, onto, Vec2::zeros(), 0.0)));
}
