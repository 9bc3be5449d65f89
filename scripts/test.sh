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
step "cargo test --workspace (QEMU required), in two lanes"
# `cargo test` runs its test binaries one after another, and the on-target ones spend
# minutes in one thread (QEMU runs, beds rebuilt for fixture checks). Built once, the
# workspace's tests run as two concurrent `cargo test --workspace`s (the same packages, so
# the same features and no second build): lane `on-target` runs the QEMU test binaries
# (tests/tests/qemu.rs, qemu_onboard.rs), lane `host` runs everything with the tests whose
# names contain `qemu_` skipped — every test of those two binaries is named so, and no test
# elsewhere may be (checked below). Together they run what `cargo test --workspace` runs.
if grep -rnE '^\s*(pub )?(fn|mod) qemu_' --include=*.rs core host_tools tests/tests tests/src \
    | grep -vE '^tests/tests/qemu(\.rs|_onboard\.rs|_onboard/)' \
    || find core host_tools tests -path '*/target' -prune -o -name '*qemu_*' -print \
    | grep -vE '^tests/tests/qemu_onboard(\.rs)?$'; then
    echo "names with qemu_ are reserved for the on-target lane's tests (see above)" >&2
    exit 1
fi
HOP_REQUIRE_QEMU=1 cargo test --workspace --no-run
logs=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$logs"' EXIT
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
on_target=(cargo test --workspace --no-fail-fast --test qemu --test qemu_onboard)
host=(cargo test --workspace --no-fail-fast -- --skip qemu_)
echo "lane on-target: ${on_target[*]}"
echo "lane host:      ${host[*]}"
lane on-target "${on_target[@]}" &
lane host "${host[@]}" &
# The lanes' output is shown whole at the end; meanwhile, every 30 s, what each is running.
while [ -n "$(jobs -r)" ]; do
    sleep 30
    for name in on-target host; do
        [ -e "$logs/$name.status" ] && continue
        now=$({ grep -E '^ *(Running|Doc-tests)' "$logs/$name.log" 2>/dev/null || true; } | tail -1)
        echo "  [$SECONDS s] lane $name: ${now:-building}"
    done
done
wait
failed=0
for name in host on-target; do
    printf '\n== lane %s: %s after %s s\n' "$name" "$(cat "$logs/$name.status")" \
        "$(cat "$logs/$name.seconds")"
    cat "$logs/$name.log"
    grep -q '^ok$' "$logs/$name.status" || failed=1
done
echo
for name in host on-target; do
    printf 'lane %s: %s (%s s)\n' "$name" "$(cat "$logs/$name.status")" "$(cat "$logs/$name.seconds")"
done
exit "$failed"
