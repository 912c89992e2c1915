# SPDX-License-Identifier: BSD-3-Clause
# Interop tests (label interop): Slabcast's exports loaded in the other renderer, when it is installed
# (.ci/run installs ParaView); they skip (exit 77) otherwise.
add_executable(compare_png_exr compare_png_exr.cpp)
target_link_libraries(compare_png_exr PRIVATE slabcast_core Qt6::Gui)

# Tolerance: measured RMSE 0.75/255 on post.vtk (tetrahedra) and 1.70/255 on fire_ug.vtu (hexahedra, which
# ParaView and our reference split into tetrahedra differently), ParaView 5.11 from Debian on Mesa llvmpipe;
# 2.5/255 leaves a little room for other drivers.
foreach(case post/post.vtk fire_ug/fire_ug.vtu)
  get_filename_component(stem ${case} NAME_WE)
  add_test(NAME interop.paraview_${stem}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paraview_check.sh $<TARGET_FILE:slabcast-cli> $<TARGET_FILE:compare_png_exr>
            ${SLABCAST_SHARED_DATA}/${case} ${CMAKE_CURRENT_BINARY_DIR}/${stem} 2.5)
  # ParaView writes imported presets into its user settings: one pvpython at a time.
  set_tests_properties(interop.paraview_${stem} PROPERTIES LABELS interop TIMEOUT 300 SKIP_RETURN_CODE 77
                       RESOURCE_LOCK paraview)
endforeach()
