# SPDX-License-Identifier: BSD-3-Clause
# QtTest on the model after user actions; non-GL widgets run on the offscreen platform.
add_executable(volume_info_widget_test volume_info_widget_test.cpp)
target_link_libraries(volume_info_widget_test PRIVATE slabcast_widgets Qt6::Test)
add_test(NAME widgets.volume_info_widget COMMAND volume_info_widget_test)
set_tests_properties(widgets.volume_info_widget PROPERTIES LABELS widgets TIMEOUT 120
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
