//! hop-core's host verification, one test binary: physics against theory (`theory_*`),
//! the bed, the hop, determinism and golden digests, and refusals of bad input. One
//! binary instead of one per file, so the engine's generic code is compiled and linked
//! once for all of them. Run one group with `cargo test -p hop-tests --test verify
//! theory_hertz`. The on-target tests are the `qemu` and `qemu_onboard` binaries.

mod bad_input;
mod bed_settle;
mod determinism;
mod golden_digest;
mod graded_bed;
mod grid_vs_brute;
mod hop_bad_input;
mod hop_clump;
mod hop_mirror;
mod hop_release;
mod hop_rigid;
mod hop_sand;
mod law_batch;
mod neighbour_list;
mod parallel;
mod sliced_forces;
mod staged_forces;
mod theory_energy;
mod theory_hertz;
mod theory_oblique;
mod theory_restitution;
mod theory_rolling;
mod theory_tangential_energy;
