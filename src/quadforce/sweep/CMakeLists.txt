# quadforce_sweep: parameter sweeps over scenarios on a pool of threads, sharding and merging,
# and the journal that lets an interrupted sweep resume.
find_package(Threads REQUIRED)
# zlib: the CRC-32 that sweep.yaml records of results.csv (checked by sweep-merge and --resume).
find_package(ZLIB REQUIRED)

add_library(quadforce_sweep
  compare.cpp
  journal.cpp
  merge.cpp
  param_spec.cpp
  sweep.cpp
  sweep_file.cpp)
add_library(quadforce::sweep ALIAS quadforce_sweep)
target_link_libraries(quadforce_sweep
  PUBLIC quadforce_io Threads::Threads
  PRIVATE yaml-cpp fmt::fmt ZLIB::ZLIB $<BUILD_INTERFACE:quadforce_warnings>)
