//! Puts the firmware's memory.x (1 MiB flash, 256 KiB RAM) on the linker path and passes
//! cortex-m-rt's linker script (through `cargo:rustc-link-arg`, which a `RUSTFLAGS`
//! environment variable does not replace).
use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR"));
    fs::copy("../firmware/memory.x", out.join("memory.x")).expect("copy memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=../firmware/memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rustc-link-arg=-Tlink.x");
}
