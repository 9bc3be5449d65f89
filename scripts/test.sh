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
step "cargo test --workspace (QEMU required), in two lanes"
# `cargo test` runs its test binaries one after another, and several of them spend minutes
# in one thread (QEMU runs, a bed rebuilt for a fixture check, one host-tool run). Built
# once, the workspace's tests run as two concurrent `cargo test`s split by package, so that
# one lane's single-threaded stretches use the core the other leaves idle. Together the
# lanes run exactly what `cargo test --workspace` runs.
HOP_REQUIRE_QEMU=1 cargo test --workspace --no-run
logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
lane() {
    local name=$1
    shift
    local t0=$SECONDS
    if HOP_REQUIRE_QEMU=1 "$@" >"$logs/$name.log" 2>&1; then
        echo "ok" >"$logs/$name.status"
    else
        echo "FAILED (exit $?)" >"$logs/$name.status"
    fi
    echo "$((SECONDS - t0))" >"$logs/$name.seconds"
}
echo "lane hop-tests: cargo test -p hop-tests"
echo "lane core+host: cargo test --workspace --exclude hop-tests"
lane hop-tests cargo test -p hop-tests --no-fail-fast &
lane core+host cargo test --workspace --exclude hop-tests --no-fail-fast &
# The lanes' output is shown whole at the end; meanwhile, every 30 s, what each is running.
while [ -n "$(jobs -r)" ]; do
    sleep 30
    for name in hop-tests core+host; do
        [ -e "$logs/$name.status" ] && continue
        now=$(grep -E '^ *(Running|Doc-tests)' "$logs/$name.log" 2>/dev/null | tail -1 | sed 's/^ *//')
        echo "  [$SECONDS s] lane $name: ${now:-starting}"
    done
done
wait
failed=0
for name in core+host hop-tests; do
    printf '\n== lane %s: %s after %s s\n' "$name" "$(cat "$logs/$name.status")" \
        "$(cat "$logs/$name.seconds")"
    cat "$logs/$name.log"
    grep -q '^ok$' "$logs/$name.status" || failed=1
done
for name in core+host hop-tests; do
    printf 'lane %s: %s (%s s)\n' "$name" "$(cat "$logs/$name.status")" "$(cat "$logs/$name.seconds")"
done
exit "$failed"
