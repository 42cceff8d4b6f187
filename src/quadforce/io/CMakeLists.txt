# quadforce_io: scenario YAML, trajectory CSV and NPY, summary JSON, rotor-input CSV, built-ins,
# the MCAP log of a run.
file(GLOB builtin_scenario_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
list(SORT builtin_scenario_files)
set(builtin_cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios_data.cpp)
add_custom_command(
  OUTPUT ${builtin_cpp}
  COMMAND ${CMAKE_COMMAND} "-DOUT=${builtin_cpp}" "-DFILES=${builtin_scenario_files}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake
  DEPENDS ${builtin_scenario_files} ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake
          ${PROJECT_SOURCE_DIR}/cmake/embed_text_functions.cmake
  COMMENT "Embedding built-in scenarios"
  VERBATIM)

add_library(quadforce_io
  builtin_scenarios.cpp
  files.cpp
  input_limits.cpp
  mcap_writer.cpp
  rotor_inputs_csv.cpp
  run_directory.cpp
  run_files.cpp
  run_mcap.cpp
  run_scene.cpp
  scenario_schema.cpp
  scenario_yaml.cpp
  summary_json.cpp
  system_memory.cpp
  trajectory_columns.cpp
  trajectory_csv.cpp
  trajectory_npy.cpp
  yaml_bounded.cpp
  ${builtin_cpp})
add_library(quadforce::io ALIAS quadforce_io)
# zlib: the CRC-32 of MCAP's data and summary sections (mcap_writer.cpp).
find_package(ZLIB REQUIRED)
target_link_libraries(quadforce_io
  PUBLIC quadforce_core nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp fmt::fmt ZLIB::ZLIB $<BUILD_INTERFACE:quadforce_warnings>)
