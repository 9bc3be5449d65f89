#!/usr/bin/env bash
# Runs every fuzz target of core/fuzz for SECONDS seconds each (default 60):
#   scripts/fuzz.sh 3600
# Needs the nightly toolchain and cargo-fuzz; installs what is missing. Not part of the
# test command (scripts/test.sh only checks that core/fuzz/Cargo.lock is current).
# Corpora are kept in core/fuzz/corpus/<target>/, crashes in core/fuzz/artifacts/<target>/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
case $seconds in
'' | *[!0-9]* | 0)
    echo "usage: scripts/fuzz.sh SECONDS (a whole number ≥ 1 of seconds per target)" >&2
    exit 2
    ;;
esac
if ! rustup toolchain list | grep -q '^nightly'; then
    rustup toolchain install nightly --profile minimal
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
    cargo install cargo-fuzz --locked
fi
cd core/fuzz
targets=$(cargo +nightly fuzz list)
if [ -z "$targets" ]; then
    echo "no fuzz targets in core/fuzz" >&2
    exit 1
fi
status=0
for t in $targets; do
    printf '\n== fuzz %s for %s s\n' "$t" "$seconds"
    mkdir -p "corpus/$t"
    if ! cargo +nightly fuzz run "$t" "corpus/$t" -- -max_total_time="$seconds" -print_final_stats=1; then
        echo "fuzz target $t FAILED (see core/fuzz/artifacts/$t/)" >&2
        status=1
    fi
done
exit $status
