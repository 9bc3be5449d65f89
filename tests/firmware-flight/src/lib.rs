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

use core::cell::UnsafeCell;
use core::sync::atomic::{AtomicBool, Ordering};

use cortex_m as _;

#[allow(dead_code, reason = "each binary uses a part of the shared scenario")]
#[path = "../../firmware/src/scenario.rs"]
pub mod scenario;

/// A `static` holding a `T` that is handed out once as `&'static mut T` (a world lives in
/// `.bss`, not on the stack).
pub struct StaticCell<T> {
    taken: AtomicBool,
    value: UnsafeCell<T>,
}

// SAFETY: the value is reachable only through the single `&'static mut` that `take` hands out.
unsafe impl<T: Send> Sync for StaticCell<T> {}

impl<T> StaticCell<T> {
    /// A cell holding `value`.
    pub const fn new(value: T) -> Self {
        StaticCell {
            taken: AtomicBool::new(false),
            value: UnsafeCell::new(value),
        }
    }

    /// The value, the first time; `None` afterwards.
    #[allow(clippy::mut_from_ref, reason = "handed out once (the `taken` flag)")]
    pub fn take(&'static self) -> Option<&'static mut T> {
        if self.taken.swap(true, Ordering::AcqRel) {
            None
        } else {
            // SAFETY: `taken` guarantees this is the only reference ever created.
            Some(unsafe { &mut *self.value.get() })
        }
    }
}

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
