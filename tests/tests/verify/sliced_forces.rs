//! The sliced force evaluation (`World::step_sliced`, core/src/world/sliced.rs) gives the
//! serial pass's state bit for bit, for any number of slices and on real threads.
//!
//! * The graded firmware patch (2 630 spheres of two species, f32, in a host world with a
//!   mass table) with the smooth rover and with a clumped one: the state after every step
//!   of the rest and the spin-up (4 ms of hop) is the serial one for 2 slices on threads
//!   and 7 in order (smooth), 3 on threads (clump).
//! * A 300-sphere graded bed in f64 falling onto the floor with a clumped rover on it
//!   (many new contacts each step, rebuilt lists, boundary marks recomputed): the same for
//!   2 and 4 slices on threads and 64 in order.
//! * A settled 200-sphere bed under full gravity in a pool of one entry per sphere (the
//!   pool's peaks near its capacity): the same for 3 slices on threads.
//! * A failure is the serial failure: an overlap too deep planted in the last slice, and a
//!   pool too small for the contacts.
//! * A world without a mass table steps serially (the same bits, by construction).
//!
//! "The same" is the digest and the contact pool's peaks after every step.

use hop_core::bed::place_lattice;
use hop_core::onboard::{GRADED_CELLS, GRADED_POOL_PER_SPHERE, GRADED_SPHERES};
use hop_core::rover::{RoverParams, RoverShape};
use hop_core::world::{FixedSlice, InOrder, Slice, Sliced, Stepper};
use hop_core::{Real, Vec2, World};

use super::parallel::{
    Threads, Tiny, clump_on_small_bed, crowded_bed, graded_hop_states, graded_world, small_bed,
    state,
};

/// `n` slices of fixed capacity M per record kind.
fn slices<R: Real, const M: usize>(n: usize) -> Vec<Slice<R, FixedSlice<R, M>>> {
    (0..n).map(|_| Slice::new(FixedSlice::new())).collect()
}

/// The graded patch's hop in a host world: its mass table holds every sphere.
fn host_graded_hop(rover: RoverParams, stepper: &mut impl Stepper<f32>) -> Vec<[u64; 3]> {
    graded_hop_states::<
        { GRADED_SPHERES as usize },
        GRADED_POOL_PER_SPHERE,
        GRADED_CELLS,
        { GRADED_SPHERES as usize },
    >(rover, stepper)
}

#[test]
fn sliced_steps_on_the_graded_patch_are_the_serial_steps() {
    let (_, sand, _) = graded_world::<
        { GRADED_SPHERES as usize },
        GRADED_POOL_PER_SPHERE,
        GRADED_CELLS,
        { GRADED_SPHERES as usize },
    >();
    let smooth = RoverParams::study(sand);
    let clump = smooth.with_shape(RoverShape::Clump { spheres: None });
    for (name, rover, runs) in [
        ("smooth", smooth, &[(2, true), (7, false)][..]),
        ("clump", clump, &[(3, true)][..]),
    ] {
        let serial = host_graded_hop(rover, &mut hop_core::world::Serial);
        assert!(serial.len() > 500, "{name}: {} steps", serial.len());
        for &(n, threads) in runs {
            let mut s = slices::<f32, 4096>(n);
            let sliced = if threads {
                host_graded_hop(
                    rover,
                    &mut Sliced {
                        exec: &Threads,
                        slices: &mut s,
                    },
                )
            } else {
                host_graded_hop(
                    rover,
                    &mut Sliced {
                        exec: &InOrder,
                        slices: &mut s,
                    },
                )
            };
            assert_eq!(sliced, serial, "{name}: {n} slices, threads {threads}");
        }
    }
}

/// The small bed falling under full gravity with a clumped rover on it: the state after
/// each of `steps` steps, each taken by `stepper`, and the list builds.
fn falling_clump_states<Rl: Real, const K: usize>(
    stepper: &mut impl Stepper<Rl>,
    steps: usize,
) -> (Vec<[u64; 3]>, u64) {
    let mut w = clump_on_small_bed::<Rl, K>(Some(9.81));
    let states = (0..steps)
        .map(|_| {
            stepper.step(&mut *w).expect("step");
            state(&*w)
        })
        .collect();
    (states, w.neighbour_builds())
}

#[test]
fn sliced_steps_of_a_falling_bed_with_a_clump_are_the_serial_steps() {
    let serial = falling_clump_states::<f64, 4>(&mut hop_core::world::Serial, 3000);
    // The list is rebuilt many times while the bed falls, and the boundary marks with it.
    assert!(serial.1 > 10, "{} list builds", serial.1);
    for n in [2, 4, 64] {
        let mut s = slices::<f64, 1024>(n);
        let sliced = if n <= 4 {
            falling_clump_states::<f64, 4>(
                &mut Sliced {
                    exec: &Threads,
                    slices: &mut s,
                },
                3000,
            )
        } else {
            falling_clump_states::<f64, 4>(
                &mut Sliced {
                    exec: &InOrder,
                    slices: &mut s,
                },
                3000,
            )
        };
        assert_eq!(sliced, serial, "{n} slices");
    }
}

#[test]
fn sliced_steps_with_a_crowded_pool_are_the_serial_steps() {
    let bed = crowded_bed::<1>();
    let run = |stepper: &mut dyn FnMut(&mut World<f64, 512, 1, 2048>)| {
        let mut w = bed.clone();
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
    assert!(
        serial.iter().any(|s| s[1] > 256),
        "the pool is more than half full"
    );
    let mut s = slices::<f64, 1024>(3);
    let sliced = run(&mut |w| {
        w.step_sliced(&Threads, &mut s).expect("step");
    });
    assert_eq!(sliced, serial);
}

#[test]
fn a_sliced_failure_is_the_serial_failure() {
    // Two spheres planted deep into each other near the end of the index range (in the
    // last slice): both passes report the same penetration.
    let p = small_bed();
    let run = |stepper: &mut dyn FnMut(&mut Tiny<f64>) -> Result<(), hop_core::StepError>| {
        let mut w: Box<Tiny<f64>> = bytemuck::zeroed_box();
        place_lattice(&mut *w, &p).expect("lattice");
        let n = w.grains().len();
        let (a, b) = (n - 3, n - 2);
        let g = w.grains_mut();
        let r = g.radius[a];
        g.pos[b] = g.pos[a] + Vec2::new(0.2 * r, 0.0);
        stepper(&mut w)
    };
    let serial = run(&mut |w| w.step().map(|_| ()));
    assert!(serial.is_err(), "the planted overlap must fail");
    for n in [2, 3, 7] {
        let mut s = slices::<f64, 1024>(n);
        let sliced = run(&mut |w| w.step_sliced(&Threads, &mut s).map(|_| ()));
        assert_eq!(sliced, serial, "{n} slices");
    }
}

#[test]
fn a_pool_too_small_fails_as_in_the_serial_pass() {
    // 300 spheres in rows of touching spheres (each pressed 0.5 % of its radius into its
    // right and upper neighbours: two contacts to own, and the floor's) in a pool of 400
    // entries: the first step's contacts overflow it, and both passes report the same
    // error.
    let p = small_bed();
    let cfg = p.world_config().expect("config");
    let r = p.mean_radius;
    let run = |stepper: &mut dyn FnMut(&mut Tiny<f64, 1>) -> Result<(), hop_core::StepError>| {
        let mut w: Box<Tiny<f64, 1>> = bytemuck::zeroed_box();
        w.configure(&cfg).expect("configure");
        for k in 0..300 {
            let (col, row) = ((k % 30) as f64, (k / 30) as f64);
            let pos = Vec2::new(2.0 * r + 1.99 * r * col, 0.995 * r + 1.99 * r * row);
            w.add_sphere(pos, r).expect("sphere");
        }
        stepper(&mut w)
    };
    let serial = run(&mut |w| w.step().map(|_| ()));
    assert!(
        matches!(
            serial,
            Err(hop_core::StepError::Capacity(hop_core::CapacityError {
                what: hop_core::Capacity::Contacts,
                ..
            }))
        ),
        "the pool must overflow: {serial:?}"
    );
    for n in [2, 5] {
        let mut s = slices::<f64, 1024>(n);
        let sliced = run(&mut |w| w.step_sliced(&Threads, &mut s).map(|_| ()));
        assert_eq!(sliced, serial, "{n} slices");
    }
}

#[test]
fn a_world_without_a_mass_table_steps_serially() {
    type Bare = World<f64, 400, 4, 4096, 0>;
    let p = small_bed();
    let run = |stepper: &mut dyn FnMut(&mut Bare)| {
        let mut w: Box<Bare> = bytemuck::zeroed_box();
        place_lattice(&mut *w, &p).expect("lattice");
        (0..300)
            .map(|_| {
                stepper(&mut w);
                state(&*w)
            })
            .collect::<Vec<_>>()
    };
    let serial = run(&mut |w| {
        w.step().expect("step");
    });
    let mut s = slices::<f64, 1024>(3);
    let sliced = run(&mut |w| {
        w.step_sliced(&Threads, &mut s).expect("step");
    });
    assert_eq!(sliced, serial);
}
