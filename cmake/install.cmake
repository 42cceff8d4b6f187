# `cmake --install`: the public headers, the static libraries, the quadforce executable and the
# CMake package quadforce (lib/cmake/quadforce), so that another project can
#   find_package(quadforce CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE quadforce::quadforce)
# Targets: quadforce::core (model, control, sim; Eigen only), quadforce::io, quadforce::sweep,
# quadforce::tune (`quadforce tune`'s optimiser; NLopt and muParser, linked only), quadforce::view
# (a run as an HTML page, `quadforce view`),
# quadforce::cli (quadforce::cli::run) and quadforce::quadforce (all of them).
# examples/feedforward_controller/ is such a project; tests/install/ builds it against an install.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(quadforce_libraries quadforce_core quadforce_io quadforce_sweep quadforce_tune quadforce_view
                        quadforce_cli)

# Position-independent code, so that a shared object (a Python module) can link the static
# libraries. -fno-semantic-interposition keeps what -fPIC alone would cost: without it the
# compiler must assume that any function with external linkage may be replaced at load time,
# and stops inlining and specialising calls between the libraries' own functions.
set_target_properties(${quadforce_libraries} PROPERTIES POSITION_INDEPENDENT_CODE ON)
foreach(lib IN LISTS quadforce_libraries)
  target_compile_options(${lib} PRIVATE -fno-semantic-interposition)
endforeach()
set_target_properties(quadforce_core PROPERTIES EXPORT_NAME core)
set_target_properties(quadforce_io PROPERTIES EXPORT_NAME io)
set_target_properties(quadforce_sweep PROPERTIES EXPORT_NAME sweep)
set_target_properties(quadforce_tune PROPERTIES EXPORT_NAME tune)
set_target_properties(quadforce_view PROPERTIES EXPORT_NAME view)
set_target_properties(quadforce_cli PROPERTIES EXPORT_NAME cli)

# quadforce::quadforce: everything. (The target is named quadforce_all here because
# `quadforce` is the executable.)
add_library(quadforce_all INTERFACE)
add_library(quadforce::quadforce ALIAS quadforce_all)
target_link_libraries(quadforce_all INTERFACE ${quadforce_libraries})
set_target_properties(quadforce_all PROPERTIES EXPORT_NAME quadforce)

# Public headers: every .hpp of these folders but the private ones below. lanes/ is private as
# a whole: Lanes4 is a GCC vector type whose layout and calling convention depend on the -m
# flags of the build that includes it (issue 15: public headers hold no compiler-specific
# vector types and no Eigen fixed-size vectorisable members).
set(quadforce_public_dirs model control sim engine kinds io sweep tune view cli)
set(quadforce_private_headers
  # The engine's tick and its observers, templated on the lane type and calling the lanes' RK4
  # kernel: compiled only into the engine's drivers, once per instruction set.
  engine/advance.hpp
  engine/observers.hpp
  engine/run_episodes.hpp
  engine/batch_engine.hpp
  engine/compiled_law_of.hpp
  # Names yaml-cpp types (YAML::Node), a private dependency of io and sweep: installing it
  # would make yaml-cpp's headers part of the package's interface.
  io/yaml_bounded.hpp
  # Name CLI11 types: the subcommands inside quadforce::cli::run, not an interface.
  cli/analyze_command.hpp
  cli/export_command.hpp
  cli/plot_command.hpp
  cli/sweep_command.hpp
  cli/tune_command.hpp
  cli/view_command.hpp
  # The accessor of the viewer page's bundled script, generated into quadforce_view's build.
  view/viewer_bundle.hpp
  # The accessor of the plot script embedded in quadforce_cli; used by plot_command.cpp only.
  cli/plot_script.hpp)

set(src ${PROJECT_SOURCE_DIR}/src/quadforce)
foreach(dir IN LISTS quadforce_public_dirs)
  file(GLOB headers CONFIGURE_DEPENDS RELATIVE ${src} ${src}/${dir}/*.hpp)
  list(REMOVE_ITEM headers ${quadforce_private_headers})
  list(SORT headers)
  # A public header that includes a private one would install a header that cannot compile.
  foreach(header IN LISTS headers)
    file(STRINGS ${src}/${header} includes REGEX "^[ \t]*#[ \t]*include[ \t]*\"quadforce/")
    foreach(line IN LISTS includes)
      string(REGEX REPLACE ".*\"quadforce/([^\"]+)\".*" "\\1" included "${line}")
      if(included MATCHES "^lanes/" OR included IN_LIST quadforce_private_headers)
        message(FATAL_ERROR "src/quadforce/${header} includes the private header "
                "quadforce/${included} (see quadforce_private_headers in cmake/install.cmake): "
                "make ${header} private too, or move what it needs into a public header")
      endif()
    endforeach()
  endforeach()
  list(TRANSFORM headers PREPEND ${src}/)
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/quadforce/${dir}
          COMPONENT development)
endforeach()

install(TARGETS ${quadforce_libraries} quadforce_all EXPORT quadforce-targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
install(TARGETS quadforce RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)

set(quadforce_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/quadforce)
install(EXPORT quadforce-targets NAMESPACE quadforce:: FILE quadforce-targets.cmake
        DESTINATION ${quadforce_cmake_dir} COMPONENT development)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/quadforce-config.cmake.in
                              ${PROJECT_BINARY_DIR}/quadforce-config.cmake
                              INSTALL_DESTINATION ${quadforce_cmake_dir})
# 0.x: a new minor version may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/quadforce-config-version.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/quadforce-config.cmake
              ${PROJECT_BINARY_DIR}/quadforce-config-version.cmake
        DESTINATION ${quadforce_cmake_dir} COMPONENT development)
