#!/usr/bin/env bash
# Cargo runner for thumbv7em-none-eabihf ELFs: boots one under QEMU mps2-an386 (Cortex-M4F)
# with semihosting and exact instruction counting, and passes the firmware's exit code back.
#
#   usage: qemu-runner.sh ELF [ARGS...]      (ARGS reach the firmware as semihosting argv)
#   env:   QEMU_TIMEOUT (s, default 7200: a safety net only; the tests bound each run by an
#          instruction budget, insns_max=N, which the firmware enforces under -icount), QEMU_MACHINE / QEMU_CPU (default mps2-an386 / cortex-m4),
#          QEMU_EXTRA (more qemu flags)
#
# The firmware logs with defmt. If `defmt-print` is installed the stream is decoded here;
# otherwise the raw frames are saved next to the ELF (ELF.defmt) and the exit code still
# decides pass or fail. The host test `cargo test -p hop-tests --test qemu` decodes in-process
# and needs no installed tool.
set -uo pipefail
elf="$1"; shift
qemu=(timeout "${QEMU_TIMEOUT:-7200}" qemu-system-arm
      -machine "${QEMU_MACHINE:-mps2-an386}" -cpu "${QEMU_CPU:-cortex-m4}"
      -display none -semihosting-config enable=on,target=native -icount shift=0
      ${QEMU_EXTRA:-} -kernel "$elf")
[ "$#" -gt 0 ] && qemu+=(-append "$*")
if ! grep -qa '_defmt_version_' "$elf"; then
  "${qemu[@]}"; rc=$?
elif command -v defmt-print >/dev/null 2>&1; then
  "${qemu[@]}" | defmt-print -e "$elf"; rc=${PIPESTATUS[0]}
else
  "${qemu[@]}" > "$elf.defmt"; rc=$?
  echo "qemu-runner: exit $rc (defmt frames saved to $elf.defmt; install defmt-print to decode them here)" >&2
fi
[ "$rc" = 124 ] && echo "qemu-runner: timed out after ${QEMU_TIMEOUT:-7200} s" >&2
exit "$rc"
