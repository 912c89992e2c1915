#!/usr/bin/env bash
# Interop test: a Slabcast session exported for ParaView and rendered by ParaView 5.11 through the exported
# pvpython script, compared two ways: with Slabcast's PNG of the same session, side by side as a user compares
# them (the slab renderer's own error included), and with Slabcast's exact float reference of the session
# (the export's error alone).
# Usage: paraview_check.sh SLABCAST_CLI COMPARE DATA WORK_DIR PNG_TOLERANCE REFERENCE_TOLERANCE [RENDER_OPTION...]
# (RMSE over r, g, b in 1/255; REFERENCE_TOLERANCE "-" skips that comparison, for a clipped session: the
# reference renders no clip box). The render options (--field F, --clip ...) go into the session. DATA
# csv-variant:FILE.csv is FILE.csv rewritten as another point list Slabcast reads (a comment line,
# semicolons, decimal commas, a unit on x), which the exported script must read as Slabcast does.
# Files are named after WORK_DIR. Exit 77 (skip) without pvpython or the data.
set -euo pipefail
cli=$1 compare=$2 data=$3 work=$4 png_tolerance=$5 reference_tolerance=$6
shift 6
command -v pvpython > /dev/null || { echo "pvpython not installed: skipped"; exit 77; }
[[ -f "${data#csv-variant:}" ]] || { echo "data ${data#csv-variant:} not found: skipped"; exit 77; }
rm -rf "$work" && mkdir -p "$work"
name=$(basename "$work")
if [[ "$data" == csv-variant:* ]]; then
    source_csv=${data#csv-variant:}
    data="$work/${name}_points.txt"
    { echo "# $(basename "$source_csv") with semicolons and decimal commas"
      head -n 1 "$source_csv" | sed 's/^x,/X [cm],/' | tr ',' ';'
      tail -n +2 "$source_csv" | tr ',.' ';,'; } > "$data"
fi
# The session as a user makes it (every default but the size, the compositor — the CPU compositor's picture
# equals the GL one's — the background, written out for the float comparison, and the options given), and
# Slabcast's PNG of it.
background=0.1
"$cli" render "$data" --compositor cpu --size 256x256 --background $background,$background,$background "$@" \
    -o "$work/$name.png" --save-session "$work/$name.slabcast"
"$cli" export-presets "$work/$name.slabcast" --to paraview -o "$work"
[[ "$reference_tolerance" == - ]] || "$cli" reference "$work/$name.slabcast" --float -o "$work/${name}_reference.exr"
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
status=0
echo -n "ParaView's PNG against Slabcast's PNG: "
"$compare" "$work/${name}_paraview.png" "$work/$name.png" "$background" "$png_tolerance" || status=1
if [[ "$reference_tolerance" != - ]]; then
    echo -n "ParaView's PNG against Slabcast's exact reference (float, flattened over $background): "
    "$compare" "$work/${name}_paraview.png" "$work/${name}_reference.exr" "$background" "$reference_tolerance" || status=1
fi
exit $status
