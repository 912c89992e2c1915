# SPDX-License-Identifier: BSD-3-Clause
# QtTest on the model after user actions; non-GL widgets run on the offscreen platform, GL ones on xcb
# (make test runs everything under xvfb-run -a with QT_QPA_PLATFORM=xcb; they skip without a display).
# TIMEOUT: about 3x what the test takes under ASan+UBSan (up to 10x Release) on a busy 2-core machine (up to
# 4x: ctest --parallel 2 beside two busy loops);
# a wait inside a test (at most 120 s, where a worker computes) that never ends fails there, with its message,
# before the TIMEOUT.
add_executable(volume_info_widget_test volume_info_widget_test.cpp)
target_link_libraries(volume_info_widget_test PRIVATE slabcast_widgets Qt6::Test)
add_test(NAME widgets.volume_info_widget COMMAND volume_info_widget_test)
set_tests_properties(widgets.volume_info_widget PROPERTIES LABELS widgets TIMEOUT 120
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen")

add_executable(dock_test dock_test.cpp)
target_link_libraries(dock_test PRIVATE slabcast_widgets Qt6::Test)
add_test(NAME widgets.docks COMMAND dock_test)
set_tests_properties(widgets.docks PROPERTIES LABELS widgets TIMEOUT 120 ENVIRONMENT "QT_QPA_PLATFORM=offscreen")

# The viewport meshes off the GUI thread (GL: xcb under Xvfb, like the main window).
add_executable(viewport_test viewport_test.cpp)
target_link_libraries(viewport_test PRIVATE slabcast_widgets Qt6::Test)
add_test(NAME widgets.viewport COMMAND viewport_test)
set_tests_properties(widgets.viewport PROPERTIES LABELS widgets TIMEOUT 900)

# File > Export Frame: the job (CPU, and GL on its worker thread: xcb under Xvfb, skipped without a display),
# tiling, cancel, and the dialog.
add_executable(export_frame_test export_frame_test.cpp)
target_link_libraries(export_frame_test PRIVATE slabcast_widgets Qt6::Test)
add_test(NAME widgets.export_frame COMMAND export_frame_test)
set_tests_properties(widgets.export_frame PROPERTIES LABELS widgets TIMEOUT 480)

# The main window in-process (it lives in app/), and the app itself for the screenshot.
add_executable(main_window_test main_window_test.cpp ${PROJECT_SOURCE_DIR}/app/main_window.cpp
  ${PROJECT_SOURCE_DIR}/app/main_window.h)
target_include_directories(main_window_test PRIVATE ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(main_window_test PRIVATE slabcast_widgets Qt6::Concurrent Qt6::Test)
target_compile_definitions(main_window_test PRIVATE SLABCAST_APP="$<TARGET_FILE:slabcast>")
add_dependencies(main_window_test slabcast)
add_test(NAME widgets.main_window COMMAND main_window_test)
set_tests_properties(widgets.main_window PROPERTIES LABELS widgets TIMEOUT 480)

# The workbench as a user starts it: opens the demo scene and a real file, shows them, saves a screenshot.
# The viewport is a QOpenGLWidget: these need xcb (a display), not offscreen.
add_test(NAME app.demo_scene_screenshot
  COMMAND slabcast --demo halos --points 20000 --screenshot ${CMAKE_CURRENT_BINARY_DIR}/demo_scene.png)
add_test(NAME app.bad_file_exits_2
  COMMAND slabcast ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt --screenshot ${CMAKE_CURRENT_BINARY_DIR}/bad.png)
set_tests_properties(app.demo_scene_screenshot app.bad_file_exits_2 PROPERTIES LABELS widgets TIMEOUT 120)
set_tests_properties(app.bad_file_exits_2 PROPERTIES WILL_FAIL TRUE)

# Sessions, undo/redo, the title, recent files and the German translation in the workbench (GL: xcb).
add_executable(workbench_session_test workbench_session_test.cpp ${PROJECT_SOURCE_DIR}/app/main_window.cpp
  ${PROJECT_SOURCE_DIR}/app/main_window.h)
target_include_directories(workbench_session_test PRIVATE ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(workbench_session_test PRIVATE slabcast_widgets Qt6::Concurrent Qt6::Test)
target_compile_definitions(workbench_session_test PRIVATE SLABCAST_QM="$<TARGET_FILE_DIR:slabcast>/slabcast_de.qm")
add_dependencies(workbench_session_test slabcast)
add_test(NAME widgets.workbench_session COMMAND workbench_session_test)
set_tests_properties(widgets.workbench_session PROPERTIES LABELS widgets TIMEOUT 360)
