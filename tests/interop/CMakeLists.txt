# SPDX-License-Identifier: BSD-3-Clause
# Interop tests (label interop): Slabcast's exports loaded in the other renderer, when it is installed
# (.ci/run installs ParaView); they skip (exit 77) otherwise.
add_executable(compare_images compare_images.cpp)
target_link_libraries(compare_images PRIVATE slabcast_core Qt6::Gui)

# Tolerances, RMSE over r, g, b in 1/255 (measured with ParaView 5.11 from Debian on Mesa llvmpipe, 256x256;
# tests/interop/README.md has the commands and the figures at 512x512):
# - ParaView's PNG against Slabcast's PNG of the same session, as a user compares them: 1.58 on post.vtk, 1.42
#   on fire_ug.vtu (the slab renderer's own error is in it). 3.0 leaves a little room for other drivers; the
#   sRGB-encoded PNG of before issue 17 was 63.6 (post) and 65.5 (bluntfin) off at 512x512.
# - ParaView's PNG against Slabcast's exact float reference: 0.75 on post.vtk (tetrahedra, Projected tetra) and
#   1.24 on fire_ug.vtu (hexahedra, Bunyk ray cast: the exported script's choices); 2.5.
foreach(case post/post.vtk fire_ug/fire_ug.vtu)
  get_filename_component(stem ${case} NAME_WE)
  add_test(NAME interop.paraview_${stem}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paraview_check.sh $<TARGET_FILE:slabcast-cli> $<TARGET_FILE:compare_images>
            ${SLABCAST_SHARED_DATA}/${case} ${CMAKE_CURRENT_BINARY_DIR}/${stem} 3.0 2.5)
  # ParaView writes imported presets into its user settings: one pvpython at a time.
  set_tests_properties(interop.paraview_${stem} PROPERTIES LABELS interop TIMEOUT 300 SKIP_RETURN_CODE 77
                       RESOURCE_LOCK paraview)
endforeach()
