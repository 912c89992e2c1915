# SPDX-License-Identifier: BSD-3-Clause
# slabcast_widgets: one class per file and per dock.
add_library(slabcast_widgets STATIC
  volume_info_widget.cpp volume_info_widget.h
)
target_include_directories(slabcast_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slabcast_widgets PUBLIC slabcast_core slabcast_gl Qt6::Widgets Qt6::OpenGLWidgets slabcast_warnings)
