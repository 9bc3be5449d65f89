//! The staged force evaluation (`World::step_staged`, core/src/world/staged.rs) gives the
//! serial pass's state bit for bit, for any number of chunks and on real threads.
//!
//! * The graded firmware patch (2 630 spheres of two species, f32) with the smooth rover
//!   and with a clumped one: the state after every step of the rest and the spin-up (4 ms
//!   of hop) is the serial one: 1 and 8 chunks run in order, 2 on threads (smooth rover);
//!   3 on threads (clump).
//! * A 300-sphere graded bed in f64 falling onto the floor with a clumped rover on it
//!   (many new contacts each step): the same for 1, 2 and 5 chunks on threads and 64 in
//!   order.
//! * A settled 200-sphere bed under full gravity in a pool of one entry per sphere: the
//!   same for 3 chunks on threads.
//! * A failure is the serial failure: an overlap too deep, planted in one chunk.
//!
//! "The same" is the digest and the contact pool's peaks after every step. The chunks
//! enter their contacts in the pool at once when it has room for the new entries beside
//! the old ones (the graded patch and the falling bed) and in one serial sweep otherwise
//! (the crowded pool): both paths are checked. The hop reads nothing but the world, so a
//! hop whose steps are the serial ones is the serial hop.

use hop_core::rover::{RoverParams, RoverShape};
use hop_core::world::{Chunk, FixedChunk, InOrder, Staged, Stepper};
use hop_core::{Real, Vec2, World};

use super::parallel::{
    Threads, Tiny, clump_on_small_bed, crowded_bed, graded_hop_states, graded_world, small_bed,
    state,
};

/// `n` chunks of fixed capacity M (a graded-patch chunk holds at most its ≈ 3 000
/// contacts; the crowded bed's 200 spheres ≈ 400).
fn chunks<R: Real, const M: usize>(n: usize) -> Vec<Chunk<FixedChunk<R, M>>> {
    (0..n).map(|_| Chunk::new(FixedChunk::new())).collect()
}

/// The graded patch's hop in the firmware's world type (no mass table).
fn graded_hop_digests(rover: RoverParams, stepper: &mut impl Stepper<f32>) -> Vec<[u64; 3]> {
    graded_hop_states::<
        { hop_core::onboard::GRADED_SPHERES as usize },
        { hop_core::onboard::GRADED_POOL_PER_SPHERE },
        { hop_core::onboard::GRADED_CELLS },
        0,
    >(rover, stepper)
}

#[test]
fn staged_steps_on_the_graded_patch_are_the_serial_steps() {
    let (_, sand, _) = graded_world::<
        { hop_core::onboard::GRADED_SPHERES as usize },
        { hop_core::onboard::GRADED_POOL_PER_SPHERE },
        { hop_core::onboard::GRADED_CELLS },
        0,
    >();
    let smooth = RoverParams::study(sand);
    let clump = smooth.with_shape(RoverShape::Clump { spheres: None });
    for (name, rover) in [("smooth", smooth), ("clump", clump)] {
        let serial = graded_hop_digests(rover, &mut hop_core::world::Serial);
        assert!(serial.len() > 500, "{name}: {} steps", serial.len());
        eprintln!("{name}: {} steps compared", serial.len());
        let runs: &[(usize, bool)] = if name == "smooth" {
            &[(1, false), (8, false), (2, true)]
        } else {
            &[(3, true)]
        };
        for &(n, threads) in runs {
            let mut c = chunks::<f32, 4096>(n);
            let staged = if threads {
                graded_hop_digests(
                    rover,
                    &mut Staged {
                        exec: &Threads,
                        chunks: &mut c,
                    },
                )
            } else {
                graded_hop_digests(
                    rover,
                    &mut Staged {
                        exec: &InOrder,
                        chunks: &mut c,
                    },
                )
            };
            assert_eq!(staged, serial, "{name}: {n} chunks, threads {threads}");
        }
    }
}

/// The digest after each of `steps` steps of the small bed with a clumped rover on it,
/// each taken by `stepper`.
fn falling_clump_digests<Rl: Real, const K: usize>(
    stepper: &mut impl Stepper<Rl>,
    steps: usize,
) -> Vec<[u64; 3]> {
    let mut w = clump_on_small_bed::<Rl, K>(None);
    (0..steps)
        .map(|_| {
            stepper.step(&mut *w).expect("step");
            state(&*w)
        })
        .collect()
}

#[test]
fn staged_steps_of_a_falling_bed_with_a_clump_are_the_serial_steps() {
    let serial = falling_clump_digests::<f64, 4>(&mut hop_core::world::Serial, 1200);
    // 64 chunks run in order (a thread per chunk and stage would only cost time).
    for n in [1, 2, 5, 64] {
        let mut c = chunks::<f64, 1024>(n);
        let staged = if n <= 5 {
            falling_clump_digests::<f64, 4>(
                &mut Staged {
                    exec: &Threads,
                    chunks: &mut c,
                },
                1200,
            )
        } else {
            falling_clump_digests::<f64, 4>(
                &mut Staged {
                    exec: &InOrder,
                    chunks: &mut c,
                },
                1200,
            )
        };
        assert_eq!(staged, serial, "{n} chunks");
    }
}

#[test]
fn staged_steps_with_a_crowded_pool_are_the_serial_steps() {
    // A settled 200-sphere bed under full gravity in a pool of one entry per sphere: more
    // than half of it in use, so the chunks cannot enter their contacts at once and the
    // serial sweep runs.
    type Crowded = World<f64, 512, 1, 2048>;
    let bed = crowded_bed::<1>();
    let run = |stepper: &mut dyn FnMut(&mut Crowded)| {
        let mut w: Box<Crowded> = bytemuck::zeroed_box();
        *w = *bed;
        (0..400)
            .map(|_| {
                stepper(&mut w);
                state(&*w)
            })
            .collect::<Vec<_>>()
    };
    let serial = run(&mut |w| {
        w.step().expect("step");
    });
    let mut c = chunks::<f64, 1024>(3);
    let staged = run(&mut |w| {
        w.step_staged(&Threads, &mut c).expect("step");
    });
    assert_eq!(staged, serial);
}

#[test]
fn a_staged_failure_is_the_serial_failure() {
    // Two spheres planted deep into each other near the end of the index range (in the
    // last chunk): both passes report the same penetration.
    let p = small_bed();
    let run = |stepper: &mut dyn FnMut(&mut Tiny<f64>) -> Result<(), hop_core::StepError>| {
        let mut w: Box<Tiny<f64>> = bytemuck::zeroed_box();
        hop_core::bed::place_lattice(&mut *w, &p).expect("lattice");
        let n = w.grains().len();
        let (a, b) = (n - 3, n - 2);
        let g = w.grains_mut();
        let r = g.radius[a];
        g.pos[b] = g.pos[a] + Vec2::new(0.2 * r, 0.0);
        stepper(&mut w)
    };
    let serial = run(&mut |w| w.step().map(|_| ()));
    assert!(serial.is_err(), "the planted overlap must fail");
    for n in [1, 2, 3, 7] {
        let mut c = chunks::<f64, 1024>(n);
        let staged = run(&mut |w| w.step_staged(&Threads, &mut c).map(|_| ()));
        assert_eq!(staged, serial, "{n} chunks");
    }
}
