# quadforce_core: dynamics, environment, controllers, simulation. Needs only Eigen.
add_library(quadforce_core
  admittance_filter.cpp
  batch_plant.cpp
  commander.cpp
  flight_controller.cpp
  force_controller.cpp
  math.cpp
  pid.cpp
  rigid_body.cpp
  scenario.cpp
  schedule.cpp
  simulator.cpp
  simulator_loop.cpp
  vehicle.cpp)
add_library(quadforce::core ALIAS quadforce_core)
target_include_directories(quadforce_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(quadforce_core PUBLIC Eigen3::Eigen PRIVATE quadforce_warnings)
# sqrt and friends need not set errno: lets the compiler inline them. Results are unchanged
# (IEEE sqrt is correctly rounded either way); no fast-math. No FMA contraction anywhere in the
# core, on any CPU: the lanes (batch_plant.cpp, simulator_loop.cpp) and the scalar path must
# give the same bits.
target_compile_options(quadforce_core PRIVATE -fno-math-errno -ffp-contract=off)
# Lanes4 values pass between inline functions of these files only; GCC's note that their ABI
# differs with and without AVX does not concern them.
set_source_files_properties(batch_plant.cpp simulator_loop.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")
