# quadforce_tune: `quadforce tune`'s optimisation core (docs/tuning.md), above sweep: each
# evaluation a sweep of the robust set. NLopt (the optimiser) and muParser (the objective and
# constraint expressions) are private: no installed header names their types.
find_package(NLopt 2.7 REQUIRED CONFIG)
# Debian's libnlopt-dev and libnlopt-cxx-dev each install a config of the package NLopt (the C
# library, and the same built with its C++ algorithms); whichever is found serves: nlopt.hpp
# (from libnlopt-cxx-dev) is a header-only wrapper of the C API, and no C++-only algorithm is used.
if(TARGET NLopt::nlopt)
  set(quadforce_nlopt NLopt::nlopt)
else()
  set(quadforce_nlopt NLopt::nlopt_cxx)
endif()
find_package(muparser 2.3 REQUIRED CONFIG)

add_library(quadforce_tune
  expression.cpp
  metric_value.cpp
  tune.cpp)
add_library(quadforce::tune ALIAS quadforce_tune)
target_link_libraries(quadforce_tune
  PUBLIC quadforce_sweep quadforce_io
  PRIVATE ${quadforce_nlopt} muparser::muparser yaml-cpp fmt::fmt
          $<BUILD_INTERFACE:quadforce_warnings>)
