# SPDX-License-Identifier: BSD-3-Clause
# slabcast_widgets: one class per file and per dock.
add_library(slabcast_widgets STATIC
  volume_info_widget.cpp volume_info_widget.h
  viewport.cpp viewport.h
  locale_numbers.h
  color_legend.cpp color_legend.h
  value_axis.cpp value_axis.h
  level_dock.cpp level_dock.h
  transfer_function_dock.cpp
  scientific_spin_box.h transfer_function_dock.h
  tf_curve_scene.cpp tf_curve_scene.h
  clip_box_dock.cpp clip_box_dock.h
  stats_dock.cpp stats_dock.h
  undo_commands.cpp undo_commands.h
  export_frame_dialog.cpp export_frame_dialog.h frame_export_job.cpp frame_export_job.h
)
target_include_directories(slabcast_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slabcast_widgets PUBLIC slabcast_core slabcast_gl slabcast_net Qt6::Widgets Qt6::OpenGLWidgets slabcast_warnings)
