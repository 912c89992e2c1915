# SPDX-License-Identifier: BSD-3-Clause
add_library(slabcast_cli_lib STATIC
  cli/cli.cpp cli/cli.h
  cli/volume_summary.cpp cli/volume_summary.h
)
target_include_directories(slabcast_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slabcast_cli_lib PUBLIC slabcast_core slabcast_warnings)

add_executable(slabcast-cli cli/main.cpp)
target_link_libraries(slabcast-cli PRIVATE slabcast_cli_lib)

add_executable(slabcast main.cpp main_window.cpp main_window.h)
target_link_libraries(slabcast PRIVATE slabcast_widgets slabcast_cli_lib)
