//! A libtest-style on-target test runner (custom harness: `[[test]] harness = false`).
//!
//! Prints `test NAME ... ok` / `test NAME ... FAILED: why` and a closing
//! `test result: ok. N passed; M failed; …` line, then exits 0 if all passed and 1
//! otherwise. There is no unwinding on stable no_std, so a panic ends the run: the panic
//! handler logs it and exits 101.
//!
//! Filters: arguments given to the runner (`cargo test -- name`) reach QEMU as `-append`
//! and the firmware as semihosting command-line arguments; a test runs if its name contains
//! any of them.

use core::sync::atomic::{AtomicPtr, AtomicUsize, Ordering};

static CURRENT_PTR: AtomicPtr<u8> = AtomicPtr::new(core::ptr::null_mut());
static CURRENT_LEN: AtomicUsize = AtomicUsize::new(0);
static PASSED: AtomicUsize = AtomicUsize::new(0);
static FAILED: AtomicUsize = AtomicUsize::new(0);

fn set_current(name: &'static str) {
    CURRENT_LEN.store(0, Ordering::Relaxed);
    CURRENT_PTR.store(name.as_ptr().cast_mut(), Ordering::Relaxed);
    CURRENT_LEN.store(name.len(), Ordering::Relaxed);
}

/// Called by the panic handler: reports the running test as failed, with the summary line.
pub(crate) fn report_panic() {
    let (ptr, len) = (
        CURRENT_PTR.load(Ordering::Relaxed),
        CURRENT_LEN.load(Ordering::Relaxed),
    );
    if ptr.is_null() || len == 0 {
        return;
    }
    // SAFETY: ptr/len were taken from a `&'static str` by `set_current`.
    let name = unsafe { core::str::from_utf8_unchecked(core::slice::from_raw_parts(ptr, len)) };
    defmt::println!("test {=str} ... FAILED (panic)", name);
    defmt::println!(
        "test result: FAILED. {=usize} passed; {=usize} failed; 0 ignored; 0 measured; 0 filtered out (run aborted by the panic)",
        PASSED.load(Ordering::Relaxed),
        FAILED.load(Ordering::Relaxed) + 1
    );
}

/// One on-target test: a name and a function that returns `Err(reason)` on failure.
pub struct Test {
    /// Test name, as printed.
    pub name: &'static str,
    /// The test body.
    pub run: fn() -> Result<(), &'static str>,
}

/// Runs `tests` (filtered by the semihosting command line) and exits.
pub fn run(tests: &[Test]) -> ! {
    let args = semihosting::experimental::env::args::<256>();
    let mut filters: [&str; 8] = [""; 8];
    let mut n_filters = 0;
    if let Ok(args) = &args {
        // argv[0] is the ELF path.
        for arg in args.skip(1).flatten() {
            let budget = arg.starts_with("insns_max=");
            if n_filters < filters.len() && !arg.is_empty() && !arg.starts_with('-') && !budget {
                filters[n_filters] = arg;
                n_filters += 1;
            }
        }
    }
    let filters = &filters[..n_filters];
    let selected = |t: &Test| filters.is_empty() || filters.iter().any(|f| t.name.contains(f));
    let total = tests.iter().filter(|t| selected(t)).count();
    defmt::println!("running {=usize} tests", total);
    let (mut passed, mut failed) = (0usize, 0usize);
    for test in tests.iter().filter(|t| selected(t)) {
        set_current(test.name);
        PASSED.store(passed, Ordering::Relaxed);
        FAILED.store(failed, Ordering::Relaxed);
        match (test.run)() {
            Ok(()) => {
                passed += 1;
                defmt::println!("test {=str} ... ok", test.name);
            }
            Err(why) => {
                failed += 1;
                defmt::println!("test {=str} ... FAILED: {=str}", test.name, why);
            }
        }
    }
    let filtered = tests.len() - total;
    defmt::println!(
        "test result: {=str}. {=usize} passed; {=usize} failed; 0 ignored; 0 measured; {=usize} filtered out",
        if failed == 0 { "ok" } else { "FAILED" },
        passed,
        failed,
        filtered
    );
    crate::exit(if failed == 0 { 0 } else { 1 })
}

/// `Err(msg)` unless `cond`: a test body's `assert!`.
pub fn check(cond: bool, msg: &'static str) -> Result<(), &'static str> {
    if cond { Ok(()) } else { Err(msg) }
}
