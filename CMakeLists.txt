# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.25)
project(Slabcast VERSION 0.1.0 LANGUAGES CXX C)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SLABCAST_BUILD_TESTS "Build the tests" ON)
option(SLABCAST_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(SLABCAST_FUZZ "Build the libFuzzer targets (clang)" OFF)
set(SLABCAST_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Concurrent Network Test LinguistTools)
qt_standard_project_setup()
find_package(CGAL REQUIRED)
find_package(TBB REQUIRED COMPONENTS tbb tbbmalloc)
find_package(glm REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(ZLIB REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)

# Warnings and common flags for every target of ours.
add_library(slabcast_warnings INTERFACE)
target_compile_options(slabcast_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)  # GCC 12 false positives in std::string concatenation
target_compile_definitions(slabcast_warnings INTERFACE QT_NO_KEYWORDS CGAL_NDEBUG GLM_FORCE_XYZW_ONLY)
if(SLABCAST_SANITIZE)
  target_compile_options(slabcast_warnings INTERFACE -fsanitize=${SLABCAST_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(slabcast_warnings INTERFACE -fsanitize=${SLABCAST_SANITIZE})
endif()

add_subdirectory(core)
add_subdirectory(widgets)
add_subdirectory(app)
if(SLABCAST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
