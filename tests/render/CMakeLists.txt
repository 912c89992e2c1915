# SPDX-License-Identifier: BSD-3-Clause
# GL tests: run under xvfb-run with QT_QPA_PLATFORM=xcb (make test does); they skip when no context can be made.
add_executable(gl_context_test gl_context_test.cpp)
target_link_libraries(gl_context_test PRIVATE slabcast_gl Qt6::Gui)
add_test(NAME render.gl_context COMMAND gl_context_test)
set_tests_properties(render.gl_context PROPERTIES LABELS render TIMEOUT 120 SKIP_RETURN_CODE 77)

add_executable(gl_compositor_test gl_compositor_test.cpp)
target_link_libraries(gl_compositor_test PRIVATE slabcast_gl slabcast_test_support Qt6::Gui GTest::gtest)
add_test(NAME render.gl_compositor COMMAND gl_compositor_test)
set_tests_properties(render.gl_compositor PROPERTIES LABELS render TIMEOUT 300 SKIP_RETURN_CODE 77)

# Image regression against committed baselines: CPU always, GL too when a display is there.
add_executable(image_regression_test image_regression_test.cpp)
target_link_libraries(image_regression_test PRIVATE slabcast_gl slabcast_test_support Qt6::Gui GTest::gtest)
target_compile_definitions(image_regression_test PRIVATE
  SLABCAST_BASELINES="${CMAKE_CURRENT_SOURCE_DIR}/baselines"
  SLABCAST_OUTPUT="${PROJECT_BINARY_DIR}/Testing/Temporary/render")
add_test(NAME render.image_regression COMMAND image_regression_test)
set_tests_properties(render.image_regression PROPERTIES LABELS render TIMEOUT 300)
