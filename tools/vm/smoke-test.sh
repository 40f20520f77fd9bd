#!/usr/bin/env bash
# Smoke check of the vcan harness: through run.sh, record vcan0 with `candump -l`, send frames
# with cansend and with python-can (a round trip between two sockets, and a frame on vcan1),
# then check here, on the host, that the log in the share holds every one of them.
#
#   tools/vm/smoke-test.sh [run.sh options, e.g. --vm --verbose]
#
# The guest script exits 42 on success, so that a pass also proves that run.sh carries the
# command's exit status out of the VM. Prints the elapsed time. Exits non-zero on failure.
# Cold cache: RIG_VM_CACHE=$(mktemp -d) tools/vm/smoke-test.sh
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
share=$(mktemp -d "${TMPDIR:-/tmp}/rig-vm-smoke.XXXXXX")
trap 'rm -rf "$share"' EXIT

cat > "$share/guest.sh" <<'EOF'
#!/bin/bash
# Runs where vcan0/vcan1 exist (in the VM, or on a host with vcan), in the share.
set -euo pipefail

rx_all_vcan0() { grep -c ' vcan0 ' /proc/net/can/rcvlist_all 2>/dev/null || true; }
before=$(rx_all_vcan0)
candump -l vcan0 &        # logs to candump-<date>.log in the working directory (the share)
dump=$!
# Wait until candump's socket is bound (a new receiver on vcan0), not for a fixed time:
# under TCG every start-up is slow.
for _ in $(seq 600); do
  (( $(rx_all_vcan0) > before )) && break
  kill -0 "$dump" 2>/dev/null || { echo "candump died" >&2; exit 1; }
  sleep 0.1
done
(( $(rx_all_vcan0) > before )) || { echo "candump did not bind to vcan0 within 60 s" >&2; exit 1; }

cansend vcan0 123#DEADBEEF
cansend vcan0 1F334455#1122334455667788   # extended id
cansend vcan0 7FF#                        # no data
cansend vcan0 456#R                       # remote frame

python3 - <<'PY'
import can, canopen
with can.Bus(interface="socketcan", channel="vcan0") as a, \
     can.Bus(interface="socketcan", channel="vcan0") as b:
    a.send(can.Message(arbitration_id=0x321, data=[1, 2, 3, 4], is_extended_id=False))
    m = b.recv(timeout=30)
    assert m is not None and m.arbitration_id == 0x321 and bytes(m.data) == b"\x01\x02\x03\x04", m
    b.send(can.Message(arbitration_id=0x322, data=m.data[::-1], is_extended_id=False))
    r = a.recv(timeout=30)
    assert r is not None and r.arbitration_id == 0x322 and bytes(r.data) == b"\x04\x03\x02\x01", r
with can.Bus(interface="socketcan", channel="vcan1") as a, \
     can.Bus(interface="socketcan", channel="vcan1") as b:
    a.send(can.Message(arbitration_id=0x111, data=b"vcan1", is_extended_id=False))
    m = b.recv(timeout=30)
    assert m is not None and bytes(m.data) == b"vcan1", m
print(f"python-can {can.__version__} round trip on vcan0 and vcan1: ok (canopen {canopen.__version__})")
PY

# candump logs only what it has read: wait for the last frame to be counted, then stop it.
sleep 0.5
kill -INT "$dump"
wait "$dump" || true
exit 42
EOF

start_ms=$(date +%s%3N)
rc=0
(cd "$share" && "$here/run.sh" --share "$share" "$@" -- bash "$share/guest.sh") || rc=$?
elapsed_ms=$(( $(date +%s%3N) - start_ms ))

if ((rc != 42)); then
  echo "smoke-test: FAILED: run.sh exited $rc (the guest script exits 42 on success)" >&2
  exit 1
fi

shopt -s nullglob
logs=("$share"/candump-*.log)
if ((${#logs[@]} != 1)); then
  echo "smoke-test: FAILED: expected one candump-*.log in the share, found ${#logs[@]}" >&2
  exit 1
fi
missing=0
for frame in 123#DEADBEEF 1F334455#1122334455667788 '7FF#' '456#R' 321#01020304 322#04030201; do
  if ! grep -qE "^\([0-9]+\.[0-9]+\) vcan0 ${frame}\$" "${logs[0]}"; then
    echo "smoke-test: FAILED: frame $frame is not in the candump log" >&2
    missing=1
  fi
done
if ((missing)); then
  echo "smoke-test: --- candump log ---" >&2
  cat "${logs[0]}" >&2
  exit 1
fi
printf 'smoke-test: OK (%d frames logged) in %d.%d s\n' "$(wc -l < "${logs[0]}")" $((elapsed_ms / 1000)) $((elapsed_ms % 1000 / 100))
