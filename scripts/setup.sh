#!/usr/bin/env bash
# Installs what a clean machine lacks for hopdem: the Cortex-M target, rustfmt/clippy,
# qemu-system-arm, and for `setup.sh test` cargo-nextest. Idempotent; called by
# scripts/test.sh and scripts/build-table.sh.
set -euo pipefail
if ! rustup target list --installed | grep -q '^thumbv7em-none-eabihf$'; then
  rustup target add thumbv7em-none-eabihf
fi
rustup component list --installed | grep -q '^rustfmt' || rustup component add rustfmt
rustup component list --installed | grep -q '^clippy' || rustup component add clippy
if ! command -v qemu-system-arm >/dev/null 2>&1; then
  SUDO=""
  if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq qemu-system-arm >/dev/null
fi
# The test command's runner (`setup.sh test`, from scripts/test.sh); the machine image
# may carry it already.
if [ "${1:-}" = test ] && ! cargo nextest --version >/dev/null 2>&1; then
  cargo install --locked cargo-nextest
fi
