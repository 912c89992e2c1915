# SPDX-License-Identifier: BSD-3-Clause
# libFuzzer targets (clang; configure with -DSLABCAST_FUZZ=ON -DSLABCAST_SANITIZE=fuzzer-no-link,address,undefined).
# tests/fuzz/run builds and runs them; see the README.
set(readers vtk_xml:readVtkXml legacy_vtk:readLegacyVtk plot3d:readPlot3d point_list:readPointList gmsh:readGmsh
            enzo:readEnzo)
foreach(entry ${readers})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 function)
  add_executable(fuzz_${name} fuzz_reader.cpp)
  target_compile_definitions(fuzz_${name} PRIVATE SLABCAST_FUZZ_READER=${function})
  target_link_libraries(fuzz_${name} PRIVATE slabcast_core)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
foreach(name hierarchy session)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE slabcast_core)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
