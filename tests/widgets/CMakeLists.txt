# SPDX-License-Identifier: BSD-3-Clause
# QtTest on the model after user actions; non-GL widgets run on the offscreen platform.
add_executable(volume_info_widget_test volume_info_widget_test.cpp)
target_link_libraries(volume_info_widget_test PRIVATE slabcast_widgets Qt6::Test)
add_test(NAME widgets.volume_info_widget COMMAND volume_info_widget_test)
set_tests_properties(widgets.volume_info_widget PROPERTIES LABELS widgets TIMEOUT 120
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen")

# The workbench as a user starts it: opens the demo scene and a real file, shows them, saves a screenshot.
add_test(NAME app.demo_scene_screenshot
  COMMAND slabcast --demo halos --points 20000 --screenshot ${CMAKE_CURRENT_BINARY_DIR}/demo_scene.png)
add_test(NAME app.bad_file_exits_2
  COMMAND slabcast ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt --screenshot ${CMAKE_CURRENT_BINARY_DIR}/bad.png)
set_tests_properties(app.demo_scene_screenshot app.bad_file_exits_2 PROPERTIES LABELS widgets TIMEOUT 120
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
set_tests_properties(app.bad_file_exits_2 PROPERTIES WILL_FAIL TRUE)
