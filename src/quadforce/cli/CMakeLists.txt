# The quadforce command line. tools/plot_runs.py is compiled in, so that `quadforce plot` works
# from anywhere.
set(plot_script ${PROJECT_SOURCE_DIR}/tools/plot_runs.py)
set(plot_script_cpp ${CMAKE_CURRENT_BINARY_DIR}/plot_script_data.cpp)
add_custom_command(
  OUTPUT ${plot_script_cpp}
  COMMAND ${CMAKE_COMMAND} "-DINPUT=${plot_script}" "-DNAME=tools/plot_runs.py"
          "-DOUT=${plot_script_cpp}" "-DHEADER=quadforce/cli/plot_script.hpp"
          "-DNAMESPACE=quadforce::cli" "-DFUNCTION=plot_script"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${plot_script} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
          ${PROJECT_SOURCE_DIR}/cmake/embed_text_functions.cmake
  COMMENT "Embedding tools/plot_runs.py"
  VERBATIM)

# quadforce_cli: the command line as a library, quadforce::cli::run (cli.hpp), for programs that
# register their own controllers and then are the quadforce command (examples/).
add_library(quadforce_cli cli.cpp plot_command.cpp sweep_command.cpp ${plot_script_cpp})
add_library(quadforce::cli ALIAS quadforce_cli)
target_compile_definitions(quadforce_cli PRIVATE QUADFORCE_VERSION="${PROJECT_VERSION}")
# CLI11 is header-only and appears in no installed header (plot_command.hpp and
# sweep_command.hpp, which name its types, are private): a consumer does not need it.
target_link_libraries(quadforce_cli
  PUBLIC quadforce_core
  PRIVATE quadforce_io quadforce_sweep yaml-cpp fmt::fmt $<BUILD_INTERFACE:CLI11::CLI11>
          $<BUILD_INTERFACE:quadforce_warnings>)

# The quadforce executable: main() calling quadforce::cli::run.
add_executable(quadforce quadforce_main.cpp)
target_link_libraries(quadforce PRIVATE quadforce_cli quadforce_warnings)
