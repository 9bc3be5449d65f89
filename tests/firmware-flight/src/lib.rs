//! The panic-never proof for the flight firmware (issue 20): every binary of this crate
//! runs one flight binary's hop-core path (`tests/firmware/src/bin/`: `onboard`,
//! `rover_cycle`, `graded`, `settle`) on inputs the optimiser cannot see
//! ([`core::hint::black_box`]), with a panic handler that calls a function no object
//! defines. If any panic path survives optimisation the handler is referenced and the link
//! fails (`undefined symbol: hop_core_has_a_panic_path`); a build that links is the proof.
//!
//! The crate links no logger and no semihosting: those are the test firmware's I/O, not
//! flight code, and keep their own panic paths (`tests/firmware` still has its logging
//! panic handler). The binaries are built, never run.
#![no_std]

use cortex_m as _;

#[allow(dead_code, reason = "each binary uses a part of the shared scenario")]
#[path = "../../firmware/src/scenario.rs"]
pub mod scenario;

/// A `static` holding a `T` in `.bss`, handed out once by `try_take` (the `static_cell`
/// crate's const-initialised cell: a world is never built on the stack).
pub use static_cell::ConstStaticCell;

/// Keep a result alive: the optimiser must compute it.
pub fn keep<T>(value: T) {
    core::hint::black_box(value);
}

/// Stop: what flight software does after its work here (the binaries are never run).
pub fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

#[cfg(not(feature = "find-panics"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    unsafe extern "C" {
        /// Defined nowhere: referencing it fails the link.
        fn hop_core_has_a_panic_path() -> !;
    }
    // SAFETY: never called in a binary that links; any call site fails the link instead.
    unsafe { hop_core_has_a_panic_path() }
}

#[cfg(feature = "find-panics")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    halt()
}
