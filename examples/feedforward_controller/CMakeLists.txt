# A program of its own that links the installed quadforce package: the quadforce command line
# with one more controller, `paper_feedforward` (main.cpp). Build it against an install prefix:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/prefix && cmake --build build
cmake_minimum_required(VERSION 3.25)
project(quadforce_feedforward_example LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(quadforce CONFIG REQUIRED)

add_executable(app main.cpp)
# quadforce::quadforce brings the include path, C++20 and every library the CLI needs.
target_link_libraries(app PRIVATE quadforce::quadforce)
