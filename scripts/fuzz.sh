#!/usr/bin/env bash
# Runs every fuzz target of core/fuzz and host_tools/fuzz for SECONDS seconds each
# (default 60):
#   scripts/fuzz.sh 3600
# Needs the nightly toolchain and cargo-fuzz; installs what is missing. Not part of the
# test command (scripts/test.sh only checks that core/fuzz/Cargo.lock is current).
# Corpora are kept in <crate>/fuzz/corpus/<target>/, crashes in <crate>/fuzz/artifacts/<target>/.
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
status=0
for dir in core/fuzz host_tools/fuzz; do
    targets=$(cd "$dir" && cargo +nightly fuzz list)
    if [ -z "$targets" ]; then
        echo "no fuzz targets in $dir" >&2
        exit 1
    fi
    for t in $targets; do
        printf '\n== fuzz %s/%s for %s s\n' "$dir" "$t" "$seconds"
        mkdir -p "$dir/corpus/$t"
        if ! (cd "$dir" && cargo +nightly fuzz run "$t" "corpus/$t" -- -max_total_time="$seconds" -print_final_stats=1); then
            echo "fuzz target $dir/$t FAILED (see $dir/artifacts/$t/)" >&2
            status=1
        fi
    done
done
exit $status
