#!/usr/bin/env bash
# hopdem's whole test command (README "Run the tests"; .ci/run calls it).
# Installs what a clean machine lacks, then: formatting, clippy, the no_std thumb builds,
# docs, and every test of the workspace — the QEMU on-target tests included.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh test
export CARGO_TERM_COLOR=never
step() { printf "\n== [%s s] %s\n" "$SECONDS" "$*"; }

thumb_env=(env -u RUSTFLAGS -u CARGO_ENCODED_RUSTFLAGS -u CARGO_BUILD_RUSTFLAGS -u CARGO_TARGET_DIR
    -u CARGO_BUILD_TARGET -u RUSTC_WRAPPER -u CARGO_MAKEFLAGS -u RUSTC_WORKSPACE_WRAPPER)

step "cargo fmt --check (the workspace and the flight firmware crate)"
cargo fmt --all -- --check
(cd tests/firmware-flight && cargo fmt -- --check)

# Until the tests run, three streams share the two cores, since each spends long stretches
# in one thread (a crate that the others wait for, the firmware's fat-LTO links):
# * the host workspace: clippy, docs, the fuzz lock files, the test binaries;
# * tests/firmware: clippy (hop-core with `defmt`, thumbv7em-none-eabihf), then the release
#   ELFs the QEMU tests boot;
# * tests/firmware-flight: clippy (hop-core without `defmt`: the panic-never proof's
#   crate), then its release ELFs.
# The no_std builds of hop-core for the thumb target are these firmware builds. The nested
# builds that the QEMU tests start (tests/src/on_target.rs, `nested_thumb_build`) then find
# the ELFs fresh: the same directory, profile and targets, with the same variables removed
# from the environment (`thumb_env`). A firmware stream's output is shown when it ends.
logs=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$logs"' EXIT
stream() {
    local name=$1
    shift
    local t0=$SECONDS
    if "$@" >"$logs/$name.log" 2>&1; then
        echo "ok" >"$logs/$name.status"
    else
        echo "FAILED (exit $?)" >"$logs/$name.status"
    fi
    echo "$((SECONDS - t0))" >"$logs/$name.seconds"
}
firmware_stream() {
    (cd tests/firmware && "${thumb_env[@]}" cargo clippy --all-targets -- -D warnings \
        && "${thumb_env[@]}" cargo build --release --bins --tests)
}
flight_stream() {
    (cd tests/firmware-flight && "${thumb_env[@]}" cargo clippy --bins -- -D warnings \
        && "${thumb_env[@]}" cargo build --release --bins)
}
stream firmware firmware_stream &
stream flight flight_stream &

step "host: cargo clippy (workspace, all targets)"
cargo clippy --workspace --all-targets -- -D warnings
step "host: cargo doc (hop-core, warnings denied)"
RUSTDOCFLAGS="-D warnings" cargo doc -p hop-core --no-deps -q
step "host: the fuzz workspaces' Cargo.lock files are current (core/fuzz, host_tools/fuzz; no nightly needed)"
cargo metadata --locked --format-version 1 --manifest-path core/fuzz/Cargo.toml >/dev/null
cargo metadata --locked --format-version 1 --manifest-path host_tools/fuzz/Cargo.toml >/dev/null
step "host: build the test binaries"
HOP_REQUIRE_QEMU=1 cargo nextest run --workspace --no-run
wait
failed=0
for name in firmware flight; do
    step "stream $name (clippy -D warnings, release build): $(cat "$logs/$name.status") after $(cat "$logs/$name.seconds") s"
    cat "$logs/$name.log"
    grep -q '^ok$' "$logs/$name.status" || failed=1
done
[ "$failed" = 0 ] || exit 1

step "cargo nextest run --workspace (QEMU required)"
# One scheduler for every test of the workspace, the QEMU ones included, two processes
# at a time on two cores; the longest tests start first (.config/nextest.toml).
HOP_REQUIRE_QEMU=1 cargo nextest run --workspace
step "cargo test --workspace --doc (nextest does not run doctests)"
cargo test --workspace --doc
