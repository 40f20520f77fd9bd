#!/bin/bash
# Runs inside the VM, in the chroot of the host's root, started by the initramfs init with an
# empty environment; run.sh copies it into the control directory (/run/rig-vm in the guest).
# It restores the host's environment and working directory, runs the command and writes its
# exit status to /run/rig-vm/status for run.sh to read after qemu exits.
# No `set -e`: the command's failure is a result to report, not an error of ours.
set -uo pipefail
ctl=/run/rig-vm

harness_error() {  # run.sh prints the message
  echo "$*" > "$ctl/guest-error"
  exit 1
}

# The host's environment, saved by run.sh as NUL-separated NAME=VALUE pairs. Entries bash
# cannot export (exported functions, odd names) are skipped.
while IFS= read -r -d '' kv; do
  # shellcheck disable=SC2163  # exporting the NAME=VALUE held in kv is the point
  export "$kv" 2>/dev/null || true
done < "$ctl/env"

mapfile -d '' -t cmd < "$ctl/args"
IFS= read -r -d '' cwd < "$ctl/cwd" || true
((${#cmd[@]})) || harness_error "no command given"

cd -- "$cwd" 2>/dev/null ||
  harness_error "working directory $cwd does not exist inside the VM. Outside the shares the VM sees the host's root read-only, with empty /tmp /var/tmp /run: pass --share for a directory there."
export PWD=$cwd

"${cmd[@]}"
rc=$?

echo "$rc" > "$ctl/status.tmp" && mv "$ctl/status.tmp" "$ctl/status"
sync
exit 0
