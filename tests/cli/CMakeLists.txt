# SPDX-License-Identifier: BSD-3-Clause
add_executable(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE slabcast_cli_lib slabcast_test_support GTest::gtest_main)
gtest_discover_tests(cli_test PROPERTIES LABELS core TIMEOUT 300 DISCOVERY_TIMEOUT 60)

# The installed binary, as a user calls it: exit codes and output.
add_test(NAME cli.help COMMAND slabcast-cli help)
add_test(NAME cli.no_args COMMAND slabcast-cli)
set_tests_properties(cli.no_args PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.bad_file COMMAND slabcast-cli info ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(cli.help cli.no_args cli.bad_file PROPERTIES LABELS core TIMEOUT 60)
set_tests_properties(cli.bad_file PROPERTIES WILL_FAIL TRUE)

add_executable(accuracy_test accuracy_test.cpp)
target_link_libraries(accuracy_test PRIVATE slabcast_cli_lib slabcast_test_support GTest::gtest_main)
gtest_discover_tests(accuracy_test PROPERTIES LABELS core TIMEOUT 300 DISCOVERY_TIMEOUT 60)
