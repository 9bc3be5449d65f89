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
            if n_filters < filters.len() && !arg.is_empty() && !arg.starts_with('-') {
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
