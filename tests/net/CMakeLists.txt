# SPDX-License-Identifier: BSD-3-Clause
add_executable(hierarchy_loader_test hierarchy_loader_test.cpp)
target_link_libraries(hierarchy_loader_test PRIVATE slabcast_net slabcast_test_support Qt6::Network Qt6::Test GTest::gtest)
gtest_discover_tests(hierarchy_loader_test PROPERTIES LABELS core TIMEOUT 300 DISCOVERY_TIMEOUT 60)
