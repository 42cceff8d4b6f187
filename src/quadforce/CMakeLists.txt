# quadforce_core: bottom-up, the model (parameters and laws), the SIMD lane machinery, the
# controllers, the scenario and its pieces (sim/), the engine that runs its tick (engine/), and
# the controller kinds (kinds/). Each folder includes only folders before it. Needs only Eigen.
# Layers above it, each its own library: io (YAML, CSV, JSON), sweep, tune, view, cli.
add_library(quadforce_core
  model/math.cpp
  model/plant.cpp
  model/vehicle.cpp
  control/admittance_filter.cpp
  control/flight_controller.cpp
  control/force_controller.cpp
  control/geometric_controller.cpp
  control/paper_controller.cpp
  control/pid.cpp
  control/rotor_replay.cpp
  sim/controller_params.cpp
  sim/metrics.cpp
  sim/references.cpp
  sim/scenario.cpp
  sim/schedule.cpp
  engine/simulator.cpp
  engine/run_loops.cpp
  engine/episode_batch.cpp
  kinds/contact_analysis.cpp
  kinds/controller_registry.cpp
  kinds/geometric_kind.cpp
  kinds/paper_controller_params.cpp
  kinds/paper_kind.cpp
  kinds/scenario_check.cpp)
add_library(quadforce::core ALIAS quadforce_core)
# Headers are included as "quadforce/<folder>/<file>.hpp", from the source tree or an install.
target_include_directories(quadforce_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The public headers need C++20: a consumer of the installed package gets it from here.
target_compile_features(quadforce_core PUBLIC cxx_std_20)
# quadforce_warnings is the project's own flag set: never part of an installed link interface.
target_link_libraries(quadforce_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:quadforce_warnings>)
# sqrt and friends need not set errno: lets the compiler inline them. Results are unchanged
# (IEEE sqrt is correctly rounded either way); no fast-math. No FMA contraction anywhere in the
# core, on any CPU: the lanes (lanes/) and the one-episode path must give the same bits.
target_compile_options(quadforce_core PRIVATE -fno-math-errno -ffp-contract=off)
# Lanes4 values pass between inline functions of this file only; GCC's note that their ABI
# differs with and without AVX does not concern them.
set_source_files_properties(engine/run_loops.cpp engine/episode_batch.cpp kinds/paper_kind.cpp
                            kinds/geometric_kind.cpp
                            PROPERTIES COMPILE_OPTIONS "-Wno-psabi")

add_subdirectory(io)
add_subdirectory(sweep)
add_subdirectory(tune)
add_subdirectory(view)
add_subdirectory(cli)
