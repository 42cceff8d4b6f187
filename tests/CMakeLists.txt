# One GoogleTest executable per layer; every TEST is registered with CTest.
include(GoogleTest)

# quadforce_test_suite(NAME "DIR[;DIR...]" LIBRARIES...): the tests of the source folders
# DIR (tests/ mirrors src/quadforce/), one executable.
function(quadforce_test_suite name dirs)
  set(sources)
  foreach(dir IN LISTS dirs)
    file(GLOB found CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
    if(NOT found)
      message(WARNING "tests/${dir} has no test sources")
    endif()
    list(APPEND sources ${found})
  endforeach()
  if(NOT sources)
    return()
  endif()
  list(SORT sources)
  add_executable(${name} ${sources})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main quadforce_warnings)
  target_compile_definitions(${name} PRIVATE
    QUADFORCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    QUADFORCE_CLI="$<TARGET_FILE:quadforce>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# The core's folders below the engine: the model, the lanes, the controllers, the scenario.
quadforce_test_suite(quadforce_core_tests "model;lanes;control;sim" quadforce_core)
# They run the lanes' kernels compiled here, for the baseline instruction set; Lanes4 passes
# only between their inline functions (see src/quadforce/CMakeLists.txt).
set_source_files_properties(lanes/lanes_rk4_test.cpp lanes/lanes_laws_test.cpp
                            sim/tick_metrics_test.cpp sim/surface_metrics_test.cpp
                            model/contact_test.cpp PROPERTIES
                            COMPILE_OPTIONS "-Wno-psabi;-ffp-contract=off")
# ZLIB: mcap_writer_test recomputes MCAP's CRCs with zlib itself.
find_package(ZLIB REQUIRED)
quadforce_test_suite(quadforce_io_tests io quadforce_io yaml-cpp fmt::fmt ZLIB::ZLIB)
quadforce_test_suite(quadforce_cli_tests cli quadforce_io fmt::fmt ZLIB::ZLIB)
quadforce_test_suite(quadforce_view_tests view quadforce_view nlohmann_json::nlohmann_json)
quadforce_test_suite(quadforce_scenario_tests scenarios quadforce_io)
quadforce_test_suite(quadforce_engine_tests engine quadforce_io)
quadforce_test_suite(quadforce_sweep_tests sweep quadforce_sweep)
quadforce_test_suite(quadforce_tune_tests tune quadforce_tune)
quadforce_test_suite(quadforce_alloc_tests alloc quadforce_core)
# A registered kind's parameters through reader, schema, sweep and tune. Its kinds go into the
# process-global registry: a suite of its own, so that the io suite's docs tables see only the
# built-in kinds.
quadforce_test_suite(quadforce_kind_tests kinds quadforce_tune)
# The committed fuzz inputs (fuzz/corpus, fuzz/regressions) through the fuzzed entry points.
quadforce_test_suite(quadforce_fuzz_input_tests fuzz quadforce_sweep quadforce_view quadforce_tune)
# The harnesses' shared bodies (fuzz/*_fuzz.hpp) run here too.
target_include_directories(quadforce_fuzz_input_tests PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)

# Suites that run the binary must rebuild it first.
foreach(suite quadforce_cli_tests quadforce_sweep_tests quadforce_tune_tests)
  if(TARGET ${suite})
    add_dependencies(${suite} quadforce)
  endif()
endforeach()

# The MCAP export read back by an independent reader (tests/mcap/readback_test.sh): npm's
# @mcap/core under node, `npm ci` from tests/mcap/package-lock.json into the build tree. Fails,
# never skips, without node, npm or the npm registry. (QUADFORCE_NODE and QUADFORCE_NPM: found by
# src/quadforce/view, which bundles the viewer page with them.)
add_test(NAME mcap_readback
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mcap/readback_test.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/mcap-readback $<TARGET_FILE:quadforce>
                 ${QUADFORCE_NODE} ${QUADFORCE_NPM})
set_tests_properties(mcap_readback PROPERTIES LABELS mcap TIMEOUT 300)

# `quadforce view`'s page in a real browser (tests/viewer/view_test.sh): Debian's Chromium,
# headless, driven by npm's playwright-core (`npm ci` from tests/viewer/package-lock.json into
# the build tree). Skipped (exit 77), with a message, only where /usr/bin/chromium is missing;
# scripts/install-deps.sh installs it.
add_test(NAME viewer_browser
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/viewer/view_test.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/viewer-browser $<TARGET_FILE:quadforce>
                 ${QUADFORCE_NODE} ${QUADFORCE_NPM} /usr/bin/chromium)
set_tests_properties(viewer_browser PROPERTIES LABELS viewer TIMEOUT 300 SKIP_RETURN_CODE 77)

# The installed package built into a user's project (tests/install/install_test.sh): an install
# into a temporary prefix, examples/feedforward_controller built against it with and without
# -mavx2, the same trajectory from both. Off in the asan preset: the example would be built
# without the sanitizers against sanitized libraries.
if(QUADFORCE_TEST_INSTALL)
  add_test(NAME install_package
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR} ${CMAKE_CXX_COMPILER} "${CMAKE_CXX_COMPILER_LAUNCHER}")
  set_tests_properties(install_package PROPERTIES LABELS install TIMEOUT 300)
endif()

# The Python module's pytest suite (tests/python): its runs against the CLI's files, bit for bit.
# Debian's interpreter, the one the module is built for (see the top CMakeLists.txt); no
# .pytest_cache or __pycache__ written into the source tree.
if(QUADFORCE_BUILD_PYTHON)
  add_test(NAME python_tests
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_tests PROPERTIES
    LABELS python
    TIMEOUT 120
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;QUADFORCE_CLI=$<TARGET_FILE:quadforce>;PYTHONDONTWRITEBYTECODE=1")
endif()
