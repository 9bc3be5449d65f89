//! Puts memory.x on the linker path and passes the linker scripts.
//!
//! The scripts go through `cargo:rustc-link-arg`, not config `rustflags`: a `RUSTFLAGS`
//! environment variable silently replaces config rustflags, which builds an ELF without a
//! vector table that locks QEMU up (EMBEDDED.md §7, pitfall 2).
use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR"));
    fs::copy("memory.x", out.join("memory.x")).expect("copy memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rustc-link-arg=-Tlink.x");
    println!("cargo:rustc-link-arg=-Tdefmt.x");
}
