# SPDX-License-Identifier: BSD-3-Clause
# libFuzzer targets (clang; configure with -DSLABCAST_FUZZ=ON -DSLABCAST_SANITIZE=fuzzer-no-link,address,undefined).
# tests/fuzz/run builds and runs them; see the README.
set(fuzz_targets vtk_xml legacy_vtk plot3d point_list gmsh enzo hierarchy session)
foreach(target ${fuzz_targets})
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE slabcast_core)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
