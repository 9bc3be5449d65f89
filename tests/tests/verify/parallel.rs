//! What the checks of the parallel force evaluations (`sliced_forces`, `staged_forces`)
//! share: a thread per job, the state compared after each step, and the two scenarios
//! (the graded patch's first 4 ms of hop; a 300-sphere graded bed with a clumped rover on
//! it).

use hop_core::bed::{BedParams, place_lattice};
use hop_core::hop::{HopParams, place_rover_on_bed, run_hop_with};
use hop_core::rover::{RoverParams, RoverShape, TorquerParams, rover_slab};
use hop_core::world::{Parallel, Stepper};
use hop_core::{Material, Real, World};

pub static GRADED_BED: &[u8] = include_bytes!("../../firmware/fixtures/graded_bed.bin");

/// Runs each job on a thread of its own (scoped threads, spawned per call).
pub struct Threads;

impl Parallel for Threads {
    fn run<T: Send, F: Fn(usize, &mut T) + Sync>(&self, items: &mut [T], job: F) {
        let job = &job;
        std::thread::scope(|s| {
            for (k, item) in items.iter_mut().enumerate() {
                s.spawn(move || job(k, item));
            }
        });
    }
}

/// What must match after a step: the world's digest and the contact pool's peaks (the
/// most entries in use, the most of one sphere).
pub fn state<Rl: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    w: &World<Rl, N, K, C, M>,
) -> [u64; 3] {
    [
        w.digest(),
        w.contact_pool_peak() as u64,
        w.one_sphere_contact_peak() as u64,
    ]
}

/// The graded fixture bed loaded into a world of type `World<f32, N, K, C, M>`, and its
/// sand.
pub fn graded_world<const N: usize, const K: usize, const C: usize, const M: usize>()
-> (Box<World<f32, N, K, C, M>>, Material, f64) {
    let mut w: Box<World<f32, N, K, C, M>> = bytemuck::zeroed_box();
    *w = World::new();
    let cfg = hop_core::bed::load(&mut *w, GRADED_BED).expect("fixture bed");
    w.set_gravity(1.0e-4).expect("g");
    let (sand, _, _) = w.materials();
    (w, sand, 0.5 * (cfg.min_radius + cfg.max_radius))
}

/// States after every step of the first 4 ms of a hop of `rover` on the graded patch in
/// a world of type `World<f32, N, K, C, M>`, each step taken by `stepper`.
pub fn graded_hop_states<const N: usize, const K: usize, const C: usize, const M: usize>(
    rover: RoverParams,
    stepper: &mut impl Stepper<f32>,
) -> Vec<[u64; 3]> {
    let (mut w, _, mean) = graded_world::<N, K, C, M>();
    let hop = HopParams {
        max_time: 0.004,
        ..HopParams::study(rover, 1000.0)
    };
    let mut states = Vec::new();
    run_hop_with(
        &mut *w,
        &hop,
        mean,
        &mut |_, world| states.push(state(world)),
        stepper,
    )
    .expect("hop runs");
    states
}

/// The small world of the bed scenarios.
pub type Tiny<Rl, const K: usize = 4> = World<Rl, 400, K, 4096>;

/// The 300-sphere graded bed's parameters.
pub fn small_bed() -> BedParams {
    let mut p = BedParams::new(300, 0.07, 0.5, 0.2, 7).with_coarse_substrate(2.0, 180);
    p.headroom = 0.01;
    p
}

/// The 300-sphere graded bed on its lattice, under `gravity` if given, with a clumped
/// rover on it and the torquer started.
pub fn clump_on_small_bed<Rl: Real, const K: usize>(gravity: Option<f64>) -> Box<Tiny<Rl, K>> {
    let p = small_bed();
    let mut w: Box<Tiny<Rl, K>> = bytemuck::zeroed_box();
    place_lattice(&mut *w, &p).expect("lattice");
    if let Some(g) = gravity {
        w.set_gravity(Rl::from_f64(g)).expect("g");
    }
    let sand = Material::sand(0.5, 0.2);
    let rover = RoverParams::study(sand).with_shape(RoverShape::Clump { spheres: None });
    let body = rover_slab::<Rl>(
        &rover,
        &sand,
        &w.coarse_sand(),
        &sand,
        Default::default(),
        p.mean_radius,
    )
    .expect("rover");
    place_rover_on_bed(&mut *w, body).expect("rover fits");
    w.start_torquer(&TorquerParams::study(1000.0))
        .expect("torquer");
    w
}

/// A settled 200-sphere bed under full gravity (every sphere keeps its contacts) in a
/// world of K pool entries per sphere: with K = 1 more than half of the pool is in use.
pub fn crowded_bed<const K: usize>() -> Box<World<f64, 512, K, 2048>> {
    let mut p = BedParams::new(200, 0.02, 0.5, 0.1, 1);
    p.headroom = 0.01;
    p.settle_energy_ratio = 1e-2;
    p.gravity = 9.81;
    let mut bed: Box<World<f64, 512, K, 2048>> = bytemuck::zeroed_box();
    hop_core::bed::build_bed(&mut *bed, &p).expect("bed builds");
    bed
}
