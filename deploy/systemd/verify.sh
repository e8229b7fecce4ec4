#!/usr/bin/env bash
# Checks the units with systemd-analyze verify against the binaries they start.
# Units name /usr/local/bin/...; verify runs against a scratch root where those
# paths point at this build, so it checks the real units, unmodified.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin_dir=${1:?usage: verify.sh <dir with cell, cell-camera, cell-inference, cell-planner, cell-torque-loop>}
command -v systemd-analyze >/dev/null || { echo "systemd-analyze not found (Debian package systemd)"; exit 1; }
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
mkdir -p "$root/usr/local/bin" "$root/etc/systemd/system" "$root/etc/cell" "$root/usr/lib/systemd"
for b in cell cell-camera cell-inference cell-planner cell-torque-loop; do cp "$bin_dir/$b" "$root/usr/local/bin/$b"; done
# The system's own units (sysinit.target, ...) that every unit depends on.
cp -r /usr/lib/systemd/system "$root/usr/lib/systemd/"
cp "$here"/*.service "$here"/cell.target "$root/etc/systemd/system/"
getent passwd cell >/dev/null || echo "note: user 'cell' does not exist here; systemd-analyze only warns"
status=0
for unit in "$here"/*.service "$here"/cell.target; do
  name=$(basename "$unit")
  if ! out=$(systemd-analyze verify --root="$root" "$root/etc/systemd/system/$name" 2>&1); then status=1; fi
  # Unknown users are resolved at start time, not a unit error.
  filtered=$(printf '%s\n' "$out" | grep -v -e "^$" -e "Failed to resolve user" -e "Cannot add dependency job" || true)
  if [ -n "$filtered" ]; then printf '%s: %s\n' "$name" "$filtered"; status=1; else echo "$name: ok"; fi
done
# Shared memory must survive: none of the units may use these.
if grep -nE '^(PrivateTmp|RemoveIPC|DynamicUser)=' "$here"/*.service; then echo "forbidden setting found"; status=1; fi
exit $status
