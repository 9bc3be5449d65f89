#!/usr/bin/env python3
"""Poor man's profiler for a firmware ELF under QEMU: samples the guest PC through the QEMU
monitor ("info registers", every ~10 ms of wall time) and attributes the samples to symbols.

    python3 tools/profile.py target/thumbv7em-none-eabihf/release/settle [SAMPLES]

Needs `rustup component add llvm-tools` (for llvm-nm). Samples land on translation-block
boundaries, so treat the shares as approximate (a few %). Not part of any test.
"""
import bisect, collections, os, re, socket, subprocess, sys, time

elf = sys.argv[1]
want = int(sys.argv[2]) if len(sys.argv) > 2 else 2000
sock = f"/tmp/hop-qemu-monitor-{os.getpid()}.sock"
qemu = subprocess.Popen(
    ["qemu-system-arm", "-machine", "mps2-an386", "-cpu", "cortex-m4", "-display", "none",
     "-semihosting-config", "enable=on,target=native", "-icount", "shift=0",
     "-monitor", f"unix:{sock},server,nowait", "-kernel", elf],
    stdout=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
for _ in range(100):
    if os.path.exists(sock):
        break
    time.sleep(0.05)
mon = socket.socket(socket.AF_UNIX)
mon.connect(sock)
mon.settimeout(2)

def command(c):
    mon.sendall((c + "\n").encode())
    buf = b""
    while True:
        try:
            chunk = mon.recv(65536)
        except socket.timeout:
            break
        if not chunk:
            break
        buf += chunk
        if b"(qemu)" in chunk[-10:]:
            break
    return buf.decode(errors="replace")

command("")
pcs = []
try:
    while qemu.poll() is None and len(pcs) < want:
        m = re.search(r"R15=([0-9a-f]{8})", command("info registers"))
        if m:
            pcs.append(int(m.group(1), 16))
        time.sleep(0.01)
except OSError:
    pass
finally:
    qemu.kill()
    qemu.wait()
    if os.path.exists(sock):
        os.remove(sock)

sysroot = subprocess.run(["rustc", "--print", "sysroot"], capture_output=True, text=True).stdout.strip()
host = re.search(r"host: (\S+)", subprocess.run(["rustc", "-vV"], capture_output=True, text=True).stdout).group(1)
nm = os.path.join(sysroot, "lib", "rustlib", host, "bin", "llvm-nm")
syms = []
for line in subprocess.run([nm, "-n", "-C", "--defined-only", elf], capture_output=True, text=True).stdout.splitlines():
    parts = line.split(" ", 2)
    if len(parts) == 3 and parts[1] in "tTW":
        syms.append((int(parts[0], 16), parts[2]))
addrs = [a for a, _ in syms]
counts = collections.Counter()
for pc in pcs:
    i = bisect.bisect_right(addrs, pc & ~1) - 1
    counts[syms[i][1][:100] if i >= 0 else "?"] += 1
print(f"{len(pcs)} samples of {elf}")
for name, n in counts.most_common(25):
    print(f"{100 * n / max(len(pcs), 1):5.1f}%  {name}")
