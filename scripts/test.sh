#!/usr/bin/env bash
# hopdem's whole test command (README "Run the tests"; .ci/run calls it).
# Installs what a clean machine lacks, then: formatting, clippy, the no_std thumb builds,
# docs, and every test of the workspace — the QEMU on-target tests included.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh test
export CARGO_TERM_COLOR=never
step() { printf "\n== [%s s] %s\n" "$SECONDS" "$*"; }

step "cargo fmt --check"
cargo fmt --all -- --check
step "cargo clippy (host workspace, all targets)"
cargo clippy --workspace --all-targets -- -D warnings
# The no_std builds of hop-core for thumbv7em-none-eabihf are the firmware crates' own:
# clippy of tests/firmware checks hop-core with `defmt`, clippy of tests/firmware-flight
# without it, and the on-target lane's release builds of both compile and link it.
step "clippy of the firmware crate (thumbv7em-none-eabihf, hop-core with defmt)"
(cd tests/firmware && env -u RUSTFLAGS cargo clippy --all-targets -- -D warnings)
step "fmt and clippy of the flight firmware crate (the panic-never proof, thumbv7em-none-eabihf, hop-core without defmt)"
(cd tests/firmware-flight && cargo fmt -- --check && env -u RUSTFLAGS cargo clippy --bins -- -D warnings)
step "cargo doc (hop-core, warnings denied)"
RUSTDOCFLAGS="-D warnings" cargo doc -p hop-core --no-deps -q
step "the fuzz workspaces' Cargo.lock files are current (core/fuzz, host_tools/fuzz; no nightly needed)"
cargo metadata --locked --format-version 1 --manifest-path core/fuzz/Cargo.toml >/dev/null
cargo metadata --locked --format-version 1 --manifest-path host_tools/fuzz/Cargo.toml >/dev/null
step "build the tests and the firmware the QEMU tests boot"
# Three builds at once, since each spends much of its time in one thread (the firmware's
# fat-LTO links): the workspace's test binaries, and the release ELFs of the two firmware
# workspaces. The nested builds that the QEMU tests start (tests/src/on_target.rs,
# `nested_thumb_build`) then find them fresh: the same directory, profile and targets, with
# the same variables removed from the environment.
thumb_build() {
    (cd "$1" && shift && env -u RUSTFLAGS -u CARGO_ENCODED_RUSTFLAGS -u CARGO_BUILD_RUSTFLAGS \
        -u CARGO_TARGET_DIR -u CARGO_BUILD_TARGET -u RUSTC_WRAPPER -u CARGO_MAKEFLAGS \
        -u RUSTC_WORKSPACE_WRAPPER cargo build --release --quiet "$@")
}
thumb_build tests/firmware --bins --tests &
firmware=$!
thumb_build tests/firmware-flight --bins &
flight=$!
HOP_REQUIRE_QEMU=1 cargo nextest run --workspace --no-run
wait "$firmware"
wait "$flight"
step "cargo nextest run --workspace (QEMU required)"
# One scheduler for every test of the workspace, the QEMU ones included, two processes
# at a time on two cores; the longest tests start first (.config/nextest.toml).
HOP_REQUIRE_QEMU=1 cargo nextest run --workspace
step "cargo test --workspace --doc (nextest does not run doctests)"
cargo test --workspace --doc
