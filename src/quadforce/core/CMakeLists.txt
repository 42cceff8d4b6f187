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
  vehicle.cpp)
add_library(quadforce::core ALIAS quadforce_core)
target_include_directories(quadforce_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(quadforce_core PUBLIC Eigen3::Eigen PRIVATE quadforce_warnings)
# sqrt and friends need not set errno: lets the compiler inline them. Results are unchanged
# (IEEE sqrt is correctly rounded either way); no fast-math.
target_compile_options(quadforce_core PRIVATE -fno-math-errno)
# Lanes4 values pass between inline functions of this file only; GCC's note that their ABI
# differs with and without AVX does not concern them. No FMA contraction, whatever clone the
# CPU gets: each lane must keep the bits of a single run.
set_source_files_properties(batch_plant.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi;-ffp-contract=off")
