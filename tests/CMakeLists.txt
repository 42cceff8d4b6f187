# One GoogleTest executable per layer; every TEST is registered with CTest.
include(GoogleTest)

function(quadforce_test_suite name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT sources)
    message(WARNING "tests/${dir} has no test sources")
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

quadforce_test_suite(quadforce_core_tests core quadforce_core)
# They run the lanes' kernels compiled here, for the baseline instruction set; Lanes4 passes
# only between their inline functions (see src/quadforce/CMakeLists.txt).
set_source_files_properties(core/lanes_rk4_test.cpp core/lanes_laws_test.cpp PROPERTIES
                            COMPILE_OPTIONS "-Wno-psabi;-ffp-contract=off")
quadforce_test_suite(quadforce_io_tests io quadforce_io yaml-cpp fmt::fmt)
quadforce_test_suite(quadforce_cli_tests cli quadforce_io fmt::fmt)
quadforce_test_suite(quadforce_scenario_tests scenarios quadforce_io)
quadforce_test_suite(quadforce_sweep_tests sweep quadforce_sweep)
quadforce_test_suite(quadforce_alloc_tests alloc quadforce_core)
# The committed fuzz inputs (fuzz/corpus, fuzz/regressions) through the fuzzed entry points.
quadforce_test_suite(quadforce_fuzz_input_tests fuzz quadforce_sweep)

# Suites that run the binary must rebuild it first.
foreach(suite quadforce_cli_tests quadforce_sweep_tests)
  if(TARGET ${suite})
    add_dependencies(${suite} quadforce)
  endif()
endforeach()
