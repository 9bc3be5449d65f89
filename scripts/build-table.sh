#!/usr/bin/env bash
# hopdem's main job (README "Build a table"): installs what is missing, builds host-tools
# in release mode and runs `host-tools build-table` (quick default unless arguments are
# given), then plots the table. Re-running resumes an interrupted sweep.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo build --release -p host-tools
out=out/table
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do [ "${args[$i]}" = "--out" ] && out="${args[$((i + 1))]}"; done
./target/release/host-tools build-table "$@"
./target/release/host-tools inspect "$out/table.bin"
./target/release/host-tools plot "$out/table.bin" --out "$out/plots"
