#!/usr/bin/env bash
# Interop test: a Slabcast session exported for ParaView, rendered by ParaView 5.11's Projected tetra through
# the exported pvpython script, against Slabcast's exact reference of the same session.
# Usage: paraview_check.sh SLABCAST_CLI COMPARE DATA_FILE WORK_DIR TOLERANCE. Exit 77 (skip) without pvpython
# or the data.
set -euo pipefail
cli=$1 compare=$2 data=$3 work=$4 tolerance=$5
command -v pvpython > /dev/null || { echo "pvpython not installed: skipped"; exit 77; }
[[ -f "$data" ]] || { echo "data $data not found: skipped"; exit 77; }
rm -rf "$work" && mkdir -p "$work"
name=$(basename "${data%.*}")
"$cli" render "$data" --compositor cpu --size 256x256 --boundary transparent --background 0.1,0.1,0.1 \
    -o "$work/$name.exr" --save-session "$work/$name.slabcast"
"$cli" export-presets "$work/$name.slabcast" --to paraview -o "$work"
"$cli" reference "$work/$name.slabcast" --float -o "$work/${name}_reference.exr"
run=(pvpython --dr --force-offscreen-rendering "$work/$name.py")
if [[ -z "${DISPLAY:-}" ]]; then run=(xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" "${run[@]}"); fi
# pvpython aborts at start-up ("bad X server connection") when it connects while Xvfb resets itself (Xvfb
# does so whenever its last client leaves, pvpython's own first connection included, unless started with
# -noreset as make test and this script do), or when another Xvfb races it for the display number: one retry.
# A real failure fails twice.
if ! "${run[@]}"; then
    echo "pvpython failed; retrying once" >&2
    sleep 2
    "${run[@]}"
fi
"$compare" "$work/${name}_paraview.png" "$work/${name}_reference.exr" 0.1 "$tolerance"
