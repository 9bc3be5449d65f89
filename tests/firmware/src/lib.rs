//! Support library for the hop-core firmware that runs under QEMU `mps2-an386` (Cortex-M4F).
//!
//! Every binary and on-target test links this crate. It provides:
//! - the defmt global logger over semihosting, and the critical-section implementation
//!   (`use cortex_m as _`: a binary that never names `cortex_m` would not link it, EMBEDDED.md §1);
//! - [`exit`] with a real exit code (QEMU 7.2 supports `SYS_EXIT_EXTENDED`);
//! - a panic handler and a HardFault handler that log and exit, so a failure never hangs QEMU;
//! - [`icount`]: an instruction counter built on SysTick, exact under `qemu -icount shift=0`;
//! - [`stack`]: the stack high-water mark, from cortex-m-rt's `paint-stack`.
//!
//! The on-target tests (`tests/target.rs`) run under `defmt-test`.
//!
//! Exit codes: 0 success, 2 engine error, 3 HardFault, 4 instruction budget used up, 101 panic
//! (an on-target test that fails panics).
#![no_std]

use cortex_m as _;
use defmt_semihosting as _;

pub mod cycle;
pub mod scenario;

/// A `static` holding a `T` (e.g. a `World`, whose `new()` is a `const fn`) in `.bss`
/// instead of on the stack, handed out once as `&'static mut T` by `try_take`: the
/// `static_cell` crate's const-initialised cell.
pub use static_cell::ConstStaticCell;

/// Exit code for an engine error (a `Result::Err` returned by hop-core).
pub const EXIT_ENGINE_ERROR: i32 = 2;
/// Exit code for a HardFault.
pub const EXIT_HARDFAULT: i32 = 3;
/// Exit code for a panic (the same as libtest's).
pub const EXIT_PANIC: i32 = 101;
/// Exit code for a run that used up its instruction budget ([`icount::budget_arg`]).
pub const EXIT_BUDGET: i32 = 4;

/// Ends the QEMU run with `code` as the emulator's exit status.
pub fn exit(code: i32) -> ! {
    semihosting::process::exit(code)
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    defmt::error!("panicked: {}", defmt::Display2Format(info));
    exit(EXIT_PANIC)
}

#[cortex_m_rt::exception]
unsafe fn HardFault(frame: &cortex_m_rt::ExceptionFrame) -> ! {
    defmt::error!(
        "HardFault at pc={=u32:#x} lr={=u32:#x}",
        frame.pc(),
        frame.lr()
    );
    exit(EXIT_HARDFAULT)
}

/// Instruction counting with SysTick on the core clock.
///
/// QEMU 7.2 does not implement DWT CYCCNT (it reads 0). SysTick on the core clock does
/// tick, and under `-icount shift=0` (one instruction = 1 ns of virtual time, SysTick at
/// 25 MHz) one tick is exactly [`INSNS_PER_TICK`] guest instructions. Without `-icount`
/// the counts are meaningless (EMBEDDED.md §4). These are instruction counts, not cycles:
/// QEMU has no pipeline, FPU-latency or wait-state model.
pub mod icount {
    use core::sync::atomic::{AtomicU32, Ordering};
    use cortex_m::peripheral::{SCB, SYST, syst::SystClkSource};

    /// Guest instructions per SysTick tick under `-icount shift=0`.
    pub const INSNS_PER_TICK: u64 = 40;
    const RELOAD: u32 = 0x00FF_FFFF;
    /// Guest instructions per SysTick wrap (the granularity of the budget).
    pub const INSNS_PER_WRAP: u64 = (RELOAD as u64 + 1) * INSNS_PER_TICK;
    static WRAPS: AtomicU32 = AtomicU32::new(0);
    /// The run ends with [`crate::EXIT_BUDGET`] at this many wraps (0: no budget).
    static BUDGET_WRAPS: AtomicU32 = AtomicU32::new(0);

    #[cortex_m_rt::exception]
    fn SysTick() {
        let wraps = WRAPS.fetch_add(1, Ordering::Relaxed) + 1;
        let budget = BUDGET_WRAPS.load(Ordering::Relaxed);
        if budget != 0 && wraps >= budget {
            defmt::error!(
                "instruction budget used up: {=u64} instructions",
                u64::from(wraps) * INSNS_PER_WRAP
            );
            crate::exit(crate::EXIT_BUDGET)
        }
    }

    /// The instruction budget given on the semihosting command line as `insns_max=N`
    /// (the host's tests always give one), if any.
    pub fn budget_arg() -> Option<u64> {
        let args = semihosting::experimental::env::args::<256>().ok()?;
        args.skip(1)
            .flatten()
            .find_map(|a| a.strip_prefix("insns_max=")?.parse().ok())
    }

    /// End the run with [`crate::EXIT_BUDGET`] once about `insns` guest instructions
    /// have run since the counter started (rounded up to whole SysTick wraps,
    /// [`INSNS_PER_WRAP`]): under `-icount` the same count on every machine, however
    /// loaded, so a run that loops or slows down fails the same way everywhere.
    pub fn set_budget(insns: u64) {
        let wraps = insns.div_ceil(INSNS_PER_WRAP).clamp(1, u64::from(u32::MAX));
        BUDGET_WRAPS.store(wraps as u32, Ordering::Relaxed);
    }

    /// A running SysTick tick counter. [`Counter::start`] resets it to zero.
    pub struct Counter {
        _syst: SYST,
    }

    impl Counter {
        /// Configures SysTick (core clock, full 24-bit reload, wrap interrupt) and starts at
        /// 0, with the instruction budget of the command line ([`budget_arg`]) if any.
        pub fn start(mut syst: SYST) -> Self {
            if let Some(insns) = budget_arg() {
                set_budget(insns);
            }
            syst.disable_counter();
            syst.disable_interrupt();
            syst.set_clock_source(SystClkSource::Core);
            syst.set_reload(RELOAD);
            syst.clear_current();
            WRAPS.store(0, Ordering::Relaxed);
            syst.enable_interrupt();
            syst.enable_counter();
            // Wrinkle 1: after clear + enable, CVR reads 0 until the first reload, which
            // would make the first reading one whole period too large. Wait for the reload.
            while SYST::get_current() == 0 {}
            Counter { _syst: syst }
        }

        /// SysTick ticks since [`Counter::start`] (64-bit, wrap-safe).
        pub fn ticks(&self) -> u64 {
            // Wrinkle 2: a wrap may happen between reading WRAPS and CVR. In a critical
            // section (the wrap interrupt cannot run), read CVR, then the SysTick-pending
            // bit, then CVR again: if a wrap is pending, count it and use the second value.
            let (wraps, cvr) = cortex_m::interrupt::free(|_| {
                let wraps = WRAPS.load(Ordering::Relaxed);
                let first = SYST::get_current();
                let pending = SCB::is_pendst_pending();
                let second = SYST::get_current();
                if pending {
                    (wraps + 1, second)
                } else {
                    (wraps, first)
                }
            });
            u64::from(wraps) * (u64::from(RELOAD) + 1) + u64::from(RELOAD - cvr)
        }

        /// Guest instructions since [`Counter::start`] (valid under `-icount shift=0`).
        pub fn insns(&self) -> u64 {
            self.ticks() * INSNS_PER_TICK
        }
    }
}

/// Stack usage, measured from the paint that cortex-m-rt's `paint-stack` feature applies
/// at reset (every word of the stack region is set to `0xCCCC_CCCC`).
pub mod stack {
    const PAINT: u32 = 0xCCCC_CCCC;

    unsafe extern "C" {
        static _stack_start: u32;
        static _stack_end: u32;
    }

    fn bounds() -> (usize, usize) {
        // Only the addresses of the linker-provided symbols are taken (no read: safe).
        let top = core::ptr::addr_of!(_stack_start) as usize;
        let bottom = core::ptr::addr_of!(_stack_end) as usize;
        (bottom, top)
    }

    /// Size of the stack region in bytes (RAM above `.bss`/`.data`/`.uninit`).
    pub fn size() -> usize {
        let (bottom, top) = bounds();
        top - bottom
    }

    /// Deepest stack use so far, in bytes: the distance from the top of the stack to
    /// the lowest word that no longer holds the paint value.
    pub fn high_water() -> usize {
        let (bottom, top) = bounds();
        let mut addr = bottom;
        while addr < top {
            // SAFETY: `addr` is word-aligned and inside the stack region, which is RAM.
            let word = unsafe { core::ptr::read_volatile(addr as *const u32) };
            if word != PAINT {
                break;
            }
            addr += 4;
        }
        top - addr
    }
}
