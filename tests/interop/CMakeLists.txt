# SPDX-License-Identifier: BSD-3-Clause
# Interop tests (label interop): Slabcast's exports loaded in the other renderer, when it is installed
# (.ci/run installs ParaView); they skip (exit 77) otherwise.
add_executable(compare_images compare_images.cpp)
target_link_libraries(compare_images PRIVATE slabcast_core Qt6::Gui)

# Tolerances, RMSE over r, g, b in 1/255 (measured with ParaView 5.11 from Debian on Mesa llvmpipe, 256x256;
# tests/interop/README.md has the commands and every figure):
# - ParaView's PNG against Slabcast's PNG of the same session, as a user compares them: 1.58 on post.vtk, 1.42
#   on fire_ug.vtu (the slab renderer's own error is in it). 3.0 leaves a little room for other drivers; the
#   sRGB-encoded PNG of before issue 17 was 63.6 (post) and 65.5 (bluntfin) off at 512x512.
# - ParaView's PNG against Slabcast's exact float reference: 0.75 on post.vtk (tetrahedra, Projected tetra) and
#   1.24 on fire_ug.vtu (hexahedra, Bunyk ray cast: the exported script's choices); 2.5.
# Issue 19: a clip box (post.vtk, 1.81 against Slabcast's PNG; the reference renders no clip box, so that
# comparison is left out), PLOT3D with its solution file (bluntfin's Pressure, derived: 0.90 and 0.80), a
# vector component (bluntfin's Momentum_Z, 1.77 and 1.80) and a point list (the Enzo leaf cells as CSV with
# semicolons, decimal commas and a comment: 2.88 and 2.05; Slabcast's own error is largest on that AMR cloud,
# 2.13 from the reference, hence 3.5 there).
set(cases
  "post|post/post.vtk|3.0|2.5"
  "fire_ug|fire_ug/fire_ug.vtu|3.0|2.5"
  "post_clipped|post/post.vtk|3.0|-|--clip|-1,-2,0,2.5,1.5,0.8"
  "bluntfin_pressure|bluntfin/bluntfinxyz.bin|3.0|2.5|--field|Pressure"
  "bluntfin_momentum_z|bluntfin/bluntfinxyz.bin|3.0|2.5|--field|Momentum_Z"
  "enzo_points|csv-variant:enzo_amr/enzo_points.csv|3.5|2.5|--field|temperature")
foreach(case ${cases})
  string(REPLACE "|" ";" fields "${case}")
  list(POP_FRONT fields name data png_tolerance reference_tolerance)
  if(data MATCHES "^csv-variant:(.*)$")
    set(data "csv-variant:${SLABCAST_SHARED_DATA}/${CMAKE_MATCH_1}")
  else()
    set(data "${SLABCAST_SHARED_DATA}/${data}")
  endif()
  add_test(NAME interop.paraview_${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paraview_check.sh $<TARGET_FILE:slabcast-cli> $<TARGET_FILE:compare_images>
            ${data} ${CMAKE_CURRENT_BINARY_DIR}/${name} ${png_tolerance} ${reference_tolerance} ${fields})
  # ParaView writes imported presets into its user settings: one pvpython at a time.
  set_tests_properties(interop.paraview_${name} PROPERTIES LABELS interop TIMEOUT 300 SKIP_RETURN_CODE 77
                       RESOURCE_LOCK paraview)
endforeach()
