#!/usr/bin/env bash
# Lists the call sites of core's panic functions in the flight binaries (built with the
# `find-panics` feature, whose panic handler links), each with its inlined source chain.
# Usage: tests/firmware-flight/scripts/panic-sites.sh [BIN...]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --features find-panics --bins >&2
dir=target/thumbv7em-none-eabihf/release
bins=("$@")
[ ${#bins[@]} -gt 0 ] || bins=(flight_onboard flight_rover_cycle flight_graded flight_settle)
for b in "${bins[@]}"; do
  echo "== $b"
  llvm-objdump -d --no-show-raw-insn "$dir/$b" |
    grep -E 'bl?(\.w)?\s+0x[0-9a-f]+ <[^>]*(panicking|slice_index_fail|panic_fmt)' |
    awk '{print $1}' | tr -d ':' |
    while read -r a; do
      llvm-symbolizer --obj="$dir/$b" --inlining "0x$a" | grep -E '\.rs:' | grep -v '/rustc/' | sed -E 's#^ *[^ ]*/(core|tests|host_tools)/#\1/#' | head -3 | paste -sd' ' || true
    done | sort | uniq -c || true
done
