# SPDX-License-Identifier: BSD-3-Clause
find_package(GTest REQUIRED)
include(GoogleTest)

# Real data sets live beside the repository; tests that need them skip cleanly when they are absent.
set(SLABCAST_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of the real data sets")

add_library(slabcast_test_support INTERFACE)
target_include_directories(slabcast_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/core)
target_compile_definitions(slabcast_test_support INTERFACE
  SLABCAST_SHARED_DATA="${SLABCAST_SHARED_DATA}"
  SLABCAST_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)

# One GoogleTest executable per unit, so that each stays small and quick to rebuild.
function(slabcast_core_test name)
  add_executable(${name} core/${name}.cpp)
  target_link_libraries(${name} PRIVATE slabcast_core slabcast_test_support GTest::gtest_main)
  gtest_discover_tests(${name} PROPERTIES LABELS core TIMEOUT 300 DISCOVERY_TIMEOUT 60)
endfunction()

slabcast_core_test(volume_test)
slabcast_core_test(text_scanner_test)
slabcast_core_test(volume_reader_test)
slabcast_core_test(vtk_xml_reader_test)
slabcast_core_test(legacy_vtk_reader_test)
slabcast_core_test(plot3d_reader_test)
slabcast_core_test(point_list_reader_test)
slabcast_core_test(gmsh_reader_test)
slabcast_core_test(enzo_reader_test)
slabcast_core_test(demo_scenes_test)
slabcast_core_test(real_data_test)
slabcast_core_test(camera_test)
slabcast_core_test(slab_slicer_test)
slabcast_core_test(slab_mesher_test)
slabcast_core_test(exr_writer_test)
slabcast_core_test(cpu_compositor_test)
slabcast_core_test(transfer_function_test)
slabcast_core_test(transfer_function_io_test)
slabcast_core_test(frame_pipeline_test)
slabcast_core_test(frame_export_test)
slabcast_core_test(reference_renderer_test)
slabcast_core_test(image_metrics_test)
slabcast_core_test(hierarchy_test)
slabcast_core_test(stress_test)
slabcast_core_test(session_test)

add_subdirectory(widgets)
add_subdirectory(render)
add_subdirectory(cli)
add_subdirectory(net)
if(SLABCAST_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
