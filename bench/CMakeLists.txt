# Google Benchmark suite: `cmake --build --preset release --target quadforce_bench`, then
# build/release/bench/quadforce_bench. Not part of the tests.
add_executable(quadforce_bench step_benchmarks.cpp)
target_link_libraries(quadforce_bench PRIVATE quadforce_io benchmark::benchmark quadforce_warnings)
# The lanes kernel is compiled here as in the library: no FMA contraction; Lanes4 stays inside
# this file's functions.
target_compile_options(quadforce_bench PRIVATE -ffp-contract=off -Wno-psabi)
