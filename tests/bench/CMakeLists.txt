# SPDX-License-Identifier: BSD-3-Clause
# Benchmarks are built with the tests but not run by ctest: speed is shown by benchmarks, never by timed asserts.
find_package(benchmark REQUIRED)
add_executable(io_bench io_bench.cpp)
target_link_libraries(io_bench PRIVATE slabcast_core slabcast_test_support benchmark::benchmark)
add_executable(pipeline_bench pipeline_bench.cpp)
target_link_libraries(pipeline_bench PRIVATE slabcast_core slabcast_test_support)
add_executable(compositor_bench compositor_bench.cpp)
target_link_libraries(compositor_bench PRIVATE slabcast_gl slabcast_test_support Qt6::Gui)
add_executable(hierarchy_bench hierarchy_bench.cpp)
target_link_libraries(hierarchy_bench PRIVATE slabcast_net slabcast_test_support Qt6::Network)
add_executable(thickness_clamp_bench thickness_clamp_bench.cpp)
target_link_libraries(thickness_clamp_bench PRIVATE slabcast_core slabcast_test_support)
# Navigation in the workbench's viewport: a scripted 360-degree drag with Auto levels (needs a display).
add_executable(navigation_bench navigation_bench.cpp)
target_link_libraries(navigation_bench PRIVATE slabcast_widgets slabcast_test_support Qt6::Test)
add_executable(soak_bench soak_bench.cpp)
target_link_libraries(soak_bench PRIVATE slabcast_core slabcast_test_support)
# Against ParaView (paraview_bench.sh runs it with pvpython's side, paraview_bench.py).
add_executable(paraview_bench paraview_bench.cpp)
target_link_libraries(paraview_bench PRIVATE slabcast_gl slabcast_test_support Qt6::Gui)
# Temporal coherence of the slab meshes: edge-flip repair and sorted-input insertion during a drag.
add_executable(coherence_bench coherence_bench.cpp)
target_link_libraries(coherence_bench PRIVATE slabcast_core slabcast_test_support)
# Issue 9: slabs sized by the transfer function (weighted stop rule) against the count rule, RMSE and time.
add_executable(tf_slabs_bench tf_slabs_bench.cpp)
target_link_libraries(tf_slabs_bench PRIVATE slabcast_core slabcast_test_support)
# Issue 17: what the occupancy (the boundary surface per pixel) costs a new view, CPU and GL.
add_executable(occupancy_bench occupancy_bench.cpp)
target_link_libraries(occupancy_bench PRIVATE slabcast_gl slabcast_test_support Qt6::Gui)
