#!/usr/bin/env bash
# Benchmark against ParaView (issue 9): the same data, camera and transfer function rendered by ParaView 5.11's
# `Projected tetra` and `Bunyk ray cast` volume mappers and by Slabcast's finest level and its Auto level, with
# the time of a new view and the error against Slabcast's exact reference, in one markdown table.
#
# Usage: tests/bench/paraview_bench.sh BUILD_DIR [WORK_DIR]   (default WORK_DIR: BUILD_DIR/paraview_bench)
#   BUILD_DIR holds app/slabcast-cli, tests/bench/paraview_bench and tests/interop/compare_images (configure with
#   -DSLABCAST_BUILD_BENCHMARKS=ON; cmake --build BUILD_DIR --target slabcast-cli paraview_bench compare_images).
# Environment: SIZE (512x512), FRAMES (5 new views per renderer), POINTS (150000: the marschner-lobb scene,
#   about 1M Delaunay tetrahedra), BUDGET_MS (33, the workbench's default Auto budget), DATASETS ("bluntfin ml
#   twist98k twist976k": the last two are ParaView's kind of test grid, a wavelet on a jittered, twisted box of
#   tetrahedra, 98K and 976K tets, that paraview_bench_twisted_grid.py writes with pvpython into WORK_DIR).
# Skips (exit 0, with a message) without pvpython or the data. Runs Xvfb (xvfb-run) when DISPLAY is unset.
#
# Per data set: `render --save-session` fixes the session (isometric perspective camera, the default transfer
# function and unit distance, 25 slabs, hull, per-fragment), `export-presets --to paraview` hands it to
# ParaView (preset JSON and .pvcc camera, as the interop test), `reference` renders the exact reference (kept
# between runs while the session is unchanged: 1M tets take minutes), `build` the hierarchy; then
# paraview_bench.py times each ParaView mapper (the session's log-scale flag set, as the exported script does:
# ApplyPreset drops it) and paraview_bench (C++) times Slabcast and compares every picture with the reference;
# last the exported script itself runs, with the mapper it chose, and its picture is compared too. Everything runs one after the other on the same machine in the same run.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build=$(cd "${1:?usage: paraview_bench.sh BUILD_DIR [WORK_DIR]}" && pwd)
work=${2:-$build/paraview_bench}
size=${SIZE:-512x512} frames=${FRAMES:-5} points=${POINTS:-150000} budget=${BUDGET_MS:-33}
datasets=${DATASETS:-bluntfin ml twist98k twist976k}
cli=$build/app/slabcast-cli bench=$build/tests/bench/paraview_bench compare=$build/tests/interop/compare_images
shared=$here/../../../shared/data

command -v pvpython > /dev/null || { echo "paraview_bench: pvpython not installed: skipped"; exit 0; }
for f in "$cli" "$bench" "$compare"; do
    [[ -x $f ]] || { echo "paraview_bench: $f not built (see the usage at the top of $0)" >&2; exit 2; }
done
# Both sides draw with GL on the same Mesa llvmpipe; without a display each GL command gets its own Xvfb (as the
# interop test does: a server held for the whole run is exposed to everything else on a shared machine).
x=()
if [[ -z ${DISPLAY:-} ]]; then x=(xvfb-run -a -s "-screen 0 1280x1024x24 -noreset"); fi
mkdir -p "$work/images"
rows=$work/rows.md summary=$work/summary.md log=$work/log.txt exported=$work/exported.md
: > "$rows"; : > "$summary"; : > "$log"; : > "$exported"

for name in $datasets; do
    case $name in
        bluntfin) data=$shared/bluntfin/bluntfin_tets.vtu ;;
        ml) data=$work/marschner_lobb_$points.vtu
            [[ -f $data ]] || "$cli" generate --scene marschner-lobb --points "$points" --tets -o "$data" >> "$log" ;;
        twist98k|twist976k) data=$work/$name.vtu # 28^3 or 59^3 points, 5 tets per voxel
            [[ -f $data ]] || pvpython "$here/paraview_bench_twisted_grid.py" "$([[ $name == twist98k ]] && echo 28 || echo 59)" \
                "$data" >> "$log" ;;
        *) echo "paraview_bench: unknown data set $name (bluntfin, ml, twist98k, twist976k)" >&2; exit 2 ;;
    esac
    [[ -f $data ]] || { echo "paraview_bench: $data not found: $name skipped"; continue; }
    dir=$work/$name && mkdir -p "$dir"
    "$cli" render "$data" --compositor cpu --size "$size" -o "$dir/slabcast.exr" --save-session "$dir/$name.slabcast.new" >> "$log"
    # The reference and the hierarchy are kept while the session (and so the data and view) is unchanged.
    if ! cmp -s "$dir/$name.slabcast.new" "$dir/$name.slabcast" || [[ ! -f $dir/reference.exr || ! -f $dir/$name.slabh ]]; then
        mv "$dir/$name.slabcast.new" "$dir/$name.slabcast"
        "$cli" build "$data" -o "$dir/$name.slabh" >> "$log"
        "$cli" reference "$dir/$name.slabcast" --float -o "$dir/reference.exr" >> "$log"
    else
        rm "$dir/$name.slabcast.new"
    fi
    "$cli" export-presets "$dir/$name.slabcast" --to paraview -o "$dir" >> "$log"
    results=()
    for mapper in 'Projected tetra' 'Bunyk ray cast'; do
        stem=$dir/paraview_${mapper// /_}
        "${x[@]}" pvpython --dr --force-offscreen-rendering "$here/paraview_bench.py" "$dir/$name.slabcast" "$dir/$name.json" \
            "$dir/$name.pvcc" "$mapper" "$frames" "$stem.png" "$stem.json" >> "$log" 2>&1
        cp "$stem.png" "$work/images/${name}_paraview_${mapper// /_}.png"
        results+=(--paraview "$stem.json")
    done
    # The exported script as a user runs it: the mapper it chose (and the hull slivers it dropped), error only.
    said=$("${x[@]}" pvpython --dr --force-offscreen-rendering "$dir/$name.py" 2>&1)
    echo "$said" >> "$log"
    chosen=$(echo "$said" | sed -n 's/^slabcast: //p' | tail -1) # the script prints its choice
    bg=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["render"]["background"][0])' "$dir/$name.slabcast")
    cp "$dir/${name}_paraview.png" "$work/images/${name}_paraview_exported_script.png"
    echo "- $name, the exported script ($chosen): $("$compare" "$dir/${name}_paraview.png" "$dir/reference.exr" "$bg" 1000 | sed 's/ (tolerance.*//') from the reference" >> "$exported"
    "${x[@]}" env QT_QPA_PLATFORM=xcb "$bench" "$dir/$name.slabcast" "$dir/$name.slabh" "$dir/reference.exr" --name "$name" --frames "$frames" \
        --budget-ms "$budget" "${results[@]}" --images "$work/images" --summary "$summary" >> "$rows" 2>> "$log"
done

gl=$(python3 -c 'import json, sys; print(" ".join(json.load(open(sys.argv[1]))["gl"]))' \
     "$(ls "$work"/*/paraview_Projected_tetra.json | head -1)")
{
    echo "$(nproc) cores, $size, $frames new views per renderer; $(pvpython --version 2>&1 | head -1); ${gl}"
    echo
    echo "| data | renderer | drawn | first frame ms | new view ms, median (min-max) | time / Slabcast finest (GL) | RMSE /255 | PSNR dB |"
    echo "|---|---|---|---:|---:|---:|---:|---:|"
    cat "$rows"
    echo
    cat "$summary"
    echo
    cat "$exported"
    echo
    echo "Targets (issue 9): Slabcast's finest level >= 5x faster than Projected tetra and >= 20x faster than Bunyk."
    echo "ParaView's timing: wall clock (time.perf_counter) of paraview.simple.Render(view) plus the render window's"
    echo "WaitForCompletion() (glFinish), after camera.Azimuth(360/$frames); the first Render() (representation, mapper"
    echo "set-up and upload; the file is read before it) apart. Slabcast's: wall clock of FramePipeline::render"
    echo "(transform, slice, mesh, composite) plus readImage (GL: waits for llvmpipe), same azimuth steps, a fresh"
    echo "pipeline per row. Auto: chooseAutoLevel (the workbench's function) at ${budget} ms over per-level frame"
    echo "times measured as the workbench measures them (pipeline only, no compositing). Error: RMSE over r, g, b of"
    echo "the 8-bit picture flattened over the background against the exact reference (\`slabcast-cli reference\`),"
    echo "as the interop test; images in $work/images."
    echo
    grep -E "levels|GL compositor" "$log" | sed 's/^/    /'
    for f in "$work"/*/paraview_*.json; do # ParaView's own timer beside our wall clock of the same frames
        python3 -c 'import json, statistics, sys; d = json.load(open(sys.argv[1]))
print("    %s %s: VTK renderer timer (GetLastRenderTimeInSeconds) median %.0f ms, wall clock %.0f ms, first %.0f ms"
      % (sys.argv[1].split("/")[-2], d["mapper"], 1e3 * statistics.median(d["frames_vtk_s"]),
         1e3 * statistics.median(d["frames_s"]), 1e3 * d["first_vtk_s"]))' "$f"
    done
} | tee "$work/paraview_bench.md"
