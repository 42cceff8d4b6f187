cmake_minimum_required(VERSION 3.25)
project(quadforce VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Simulation and control of a quadrotor in contact with its environment")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QUADFORCE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QUADFORCE_BUILD_BENCHMARKS "Build the Google Benchmark suite (bench/)" ON)
option(QUADFORCE_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" ON)
option(QUADFORCE_BUILD_FUZZERS "Build the libFuzzer harnesses (fuzz/; clang, the `asan` preset)" OFF)
option(QUADFORCE_TEST_INSTALL
       "Test the installed package: build examples/ against a temporary install (tests/install)" ON)
option(QUADFORCE_BUILD_PYTHON
       "Build the Python module quadforce (python/; pybind11, numpy) and its tests (tests/python)" ON)
# (OFF in the asan preset: a sanitized extension would need the ASan runtime preloaded into
# python3, which is not how anyone imports it.)

# One warning set for every target of the project.
add_library(quadforce_warnings INTERFACE)
target_compile_options(quadforce_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion
  $<$<BOOL:${QUADFORCE_WARNINGS_AS_ERRORS}>:-Werror>)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

# Before the libraries: their install interface names CMAKE_INSTALL_INCLUDEDIR.
include(GNUInstallDirs)
add_subdirectory(src/quadforce)
include(cmake/install.cmake)

if(QUADFORCE_BUILD_PYTHON)
  # Debian's interpreter: the module is built for /usr/bin/python3, whose numpy and pytest come
  # from Debian's packages (python3-numpy, python3-pytest). Another python3 first on PATH (a
  # pyenv or conda build) has another ABI and no numpy; an extension built for it would not
  # import into /usr/bin/python3.
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
      "The Python interpreter the module is built for (Debian's)")
  find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  add_subdirectory(python)
endif()

if(QUADFORCE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(QUADFORCE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(QUADFORCE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
