# SPDX-License-Identifier: BSD-3-Clause
add_library(slabcast_cli_lib STATIC
  cli/cli.cpp cli/cli.h cli/options.h cli/render_command.cpp cli/render_command.h
  cli/render_setup.cpp cli/render_setup.h cli/reference_command.cpp cli/reference_command.h
  cli/accuracy_command.cpp cli/accuracy_command.h
)
target_include_directories(slabcast_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(slabcast_cli_lib PRIVATE SLABCAST_VERSION="${PROJECT_VERSION}")
target_link_libraries(slabcast_cli_lib PUBLIC slabcast_core slabcast_gl Qt6::Gui slabcast_warnings)

add_executable(slabcast-cli cli/main.cpp)
target_link_libraries(slabcast-cli PRIVATE slabcast_cli_lib)

add_executable(slabcast main.cpp main_window.cpp main_window.h ${PROJECT_SOURCE_DIR}/resources/slabcast.qrc)
target_link_libraries(slabcast PRIVATE slabcast_widgets Qt6::Concurrent)

# Translations are compiled and embedded under :/i18n; main() loads the one of the user's locale.
qt_add_translations(slabcast TS_FILES ${PROJECT_SOURCE_DIR}/translations/slabcast_de.ts)
