#!/usr/bin/env bash
# hopdem's whole test command (README "Run the tests"; .ci/run calls it).
# Installs what a clean machine lacks, then: formatting, clippy, the no_std thumb builds,
# docs, and every test of the workspace — the QEMU on-target tests included.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export CARGO_TERM_COLOR=never
step() { printf '\n== %s\n' "$*"; }

step "cargo fmt --check"
cargo fmt --all -- --check
step "cargo clippy (host workspace, all targets)"
cargo clippy --workspace --all-targets -- -D warnings
step "no_std build of hop-core for thumbv7em-none-eabihf (features: none, defmt)"
cargo build -p hop-core --target thumbv7em-none-eabihf
cargo build -p hop-core --target thumbv7em-none-eabihf --features defmt
step "clippy of the firmware crate (thumbv7em-none-eabihf)"
(cd tests/firmware && env -u RUSTFLAGS cargo clippy --all-targets -- -D warnings)
step "cargo doc (hop-core, warnings denied)"
RUSTDOCFLAGS="-D warnings" cargo doc -p hop-core --no-deps -q
step "cargo test --workspace (QEMU required)"
HOP_REQUIRE_QEMU=1 cargo test --workspace
