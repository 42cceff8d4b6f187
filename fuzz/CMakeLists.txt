# libFuzzer harnesses, one executable per input grammar (see fuzz/README.md). Built only with
# QUADFORCE_BUILD_FUZZERS=ON and clang (the `asan` preset, which compiles everything with
# -fsanitize=fuzzer-no-link,address,undefined); run by scripts/run-fuzzers.sh (`make test-fuzz`).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "QUADFORCE_BUILD_FUZZERS needs clang (libFuzzer); use the `asan` preset")
endif()

add_custom_target(quadforce_fuzzers)

function(quadforce_fuzzer name)
  add_executable(fuzz_${name} ${name}_fuzzer.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} quadforce_warnings)
  # libFuzzer's main() and its coverage instrumentation of the harness itself.
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(quadforce_fuzzers fuzz_${name})
endfunction()

quadforce_fuzzer(scenario quadforce_io)
quadforce_fuzzer(set_override quadforce_io)
quadforce_fuzzer(sweep_spec quadforce_sweep)
quadforce_fuzzer(rotor_csv quadforce_io)
quadforce_fuzzer(sweep_file quadforce_sweep)
quadforce_fuzzer(trajectory_csv quadforce_io quadforce_view)
quadforce_fuzzer(trajectory_npy quadforce_io quadforce_view)
quadforce_fuzzer(expression quadforce_tune)
