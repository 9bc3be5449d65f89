#!/usr/bin/env bash
# hopdem's whole test command (README "Run the tests"; .ci/run calls it).
# Installs what a clean machine lacks, then: formatting, clippy, the no_std thumb builds,
# docs, and every test of the workspace — the QEMU on-target tests included.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh test
export CARGO_TERM_COLOR=never
step() { printf "\n== [%s s] %s\n" "$SECONDS" "$*"; }

thumb_build() {
    (cd "$1" && shift && env -u RUSTFLAGS -u CARGO_ENCODED_RUSTFLAGS -u CARGO_BUILD_RUSTFLAGS \
        -u CARGO_TARGET_DIR -u CARGO_BUILD_TARGET -u RUSTC_WRAPPER -u CARGO_MAKEFLAGS \
        -u RUSTC_WORKSPACE_WRAPPER cargo build --release --quiet "$@")
}
# A firmware lane: the crate's clippy (thumbv7em-none-eabihf), then the release ELFs the QEMU
# tests boot, logged to target/test-logs/NAME.log. The nested builds that the QEMU tests start
# (tests/src/on_target.rs, `nested_thumb_build`) then find them fresh: the same directory,
# profile and targets, with the same variables removed from the environment.
lane() {
    local name=$1 dir=$2 clippy_args=$3 build_args=$4
    {
        echo "[$SECONDS s] clippy of $dir"
        (cd "$dir" && env -u RUSTFLAGS cargo clippy $clippy_args -- -D warnings)
        echo "[$SECONDS s] release build of $dir ($build_args)"
        thumb_build "$dir" $build_args
        echo "[$SECONDS s] $dir done"
    } > "target/test-logs/$name.log" 2>&1
}
# Wait for lane NAME (process PID), show its log, and stop here if it failed.
wait_lane() {
    local name=$1 pid=$2 rc=0
    wait "$pid" || rc=$?
    sed "s/^/    [$name] /" "target/test-logs/$name.log"
    if [ "$rc" != 0 ]; then
        echo "the $name lane failed (exit $rc)" >&2
        exit "$rc"
    fi
}
trap 'kill $(jobs -p) 2>/dev/null || true' EXIT

step "cargo fmt --check (workspace, flight firmware crate)"
cargo fmt --all -- --check
(cd tests/firmware-flight && cargo fmt -- --check)

# The two firmware crates' clippy and release builds spend most of their time in one thread
# (one crate at a time, then a fat-LTO link), so they run beside the host's checks and test
# build, one lane each: clippy of tests/firmware checks hop-core with `defmt`, clippy of
# tests/firmware-flight (the panic-never proof) without it. These are the no_std builds of
# hop-core for thumbv7em-none-eabihf.
step "firmware lanes started: tests/firmware (hop-core with defmt), tests/firmware-flight (the panic-never proof, hop-core without defmt)"
mkdir -p target/test-logs
lane firmware tests/firmware "--all-targets" "--bins --tests" &
firmware=$!
lane flight tests/firmware-flight "--bins" "--bins" &
flight=$!

step "cargo clippy (host workspace, all targets)"
cargo clippy --workspace --all-targets -- -D warnings
step "cargo doc (hop-core, warnings denied)"
RUSTDOCFLAGS="-D warnings" cargo doc -p hop-core --no-deps -q
step "the fuzz workspaces' Cargo.lock files are current (core/fuzz, host_tools/fuzz; no nightly needed)"
cargo metadata --locked --format-version 1 --manifest-path core/fuzz/Cargo.toml >/dev/null
cargo metadata --locked --format-version 1 --manifest-path host_tools/fuzz/Cargo.toml >/dev/null
step "build the test binaries"
HOP_REQUIRE_QEMU=1 cargo nextest run --workspace --no-run
step "the firmware lanes' clippy and builds"
wait_lane firmware "$firmware"
wait_lane flight "$flight"
step "cargo nextest run --workspace (QEMU required)"
# One scheduler for every test of the workspace, the QEMU ones included, two processes
# at a time on two cores; the longest tests start first (.config/nextest.toml).
HOP_REQUIRE_QEMU=1 cargo nextest run --workspace
step "cargo test --workspace --doc (nextest does not run doctests)"
cargo test --workspace --doc
