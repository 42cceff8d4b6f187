# The command line. The Python scripts of tools/ are compiled in, so that the commands that
# draw figures work from anywhere.

# quadforce_embed_script(VAR tools/FILE.py FUNCTION [PREFIX tools/OTHER.py]): a source defining
# `std::string_view quadforce::cli::FUNCTION()` (declared in cli/plot_script.hpp) that returns
# the file's text, after PREFIX's when given; its path is appended to VAR.
function(quadforce_embed_script var file function)
  cmake_parse_arguments(PARSE_ARGV 3 arg "" "PREFIX" "")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "quadforce_embed_script(${file}): unexpected ${arg_UNPARSED_ARGUMENTS}")
  endif()
  set(input ${PROJECT_SOURCE_DIR}/${file})
  set(output ${CMAKE_CURRENT_BINARY_DIR}/${function}_data.cpp)
  set(prefix_args)
  set(prefix_input)
  if(arg_PREFIX)
    set(prefix_input ${PROJECT_SOURCE_DIR}/${arg_PREFIX})
    set(prefix_args "-DPREFIX=${prefix_input}" "-DPREFIX_NAME=${arg_PREFIX}")
  endif()
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} "-DINPUT=${input}" "-DNAME=${file}" ${prefix_args}
            "-DOUT=${output}" "-DHEADER=quadforce/cli/plot_script.hpp"
            "-DNAMESPACE=quadforce::cli" "-DFUNCTION=${function}"
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${input} ${prefix_input} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
            ${PROJECT_SOURCE_DIR}/cmake/embed_text_functions.cmake
    COMMENT "Embedding ${file}"
    VERBATIM)
  set(${var} ${${var}} ${output} PARENT_SCOPE)
endfunction()

# Each plot script after tools/plot_common.py, what they share: one program for `python -c`.
set(embedded_scripts)
quadforce_embed_script(embedded_scripts tools/plot_runs.py plot_script PREFIX tools/plot_common.py)
quadforce_embed_script(embedded_scripts tools/plot_sweep.py sweep_plot_script
                       PREFIX tools/plot_common.py)
quadforce_embed_script(embedded_scripts tools/plot_tune.py tune_plot_script
                       PREFIX tools/plot_common.py)

# quadforce_cli: the command line as a library, quadforce::cli::run (cli.hpp), for programs that
# register their own controllers and then are the quadforce command (examples/).
add_library(quadforce_cli analyze_command.cpp cli.cpp export_command.cpp plot_command.cpp sweep_command.cpp
            tune_command.cpp view_command.cpp ${embedded_scripts})
add_library(quadforce::cli ALIAS quadforce_cli)
target_compile_definitions(quadforce_cli PRIVATE QUADFORCE_VERSION="${PROJECT_VERSION}")
# CLI11 is header-only and appears in no installed header (plot_command.hpp and
# sweep_command.hpp and tune_command.hpp, which name its types, are private): a consumer does not need it.
target_link_libraries(quadforce_cli
  PUBLIC quadforce_core
  PRIVATE quadforce_io quadforce_sweep quadforce_tune quadforce_view yaml-cpp fmt::fmt $<BUILD_INTERFACE:CLI11::CLI11>
          $<BUILD_INTERFACE:quadforce_warnings>)

# The quadforce executable: main() calling quadforce::cli::run.
add_executable(quadforce quadforce_main.cpp)
target_link_libraries(quadforce PRIVATE quadforce_cli quadforce_warnings)
