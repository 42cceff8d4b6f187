# quadforce_view: a run as one self-contained HTML page (`quadforce view`, run_view.hpp). The
# page's script is viewer/src bundled with three.js and uPlot by esbuild; npm installs the three
# packages from viewer/package-lock.json into the build tree (never the source tree), at build
# time: the page fetches nothing when it is opened.
find_program(QUADFORCE_NODE node)
find_program(QUADFORCE_NPM npm)
if(NOT QUADFORCE_NODE OR NOT QUADFORCE_NPM)
  message(FATAL_ERROR "quadforce view's page is bundled with node and npm at build time: "
                      "scripts/install-deps.sh installs them (Debian's nodejs and npm)")
endif()

set(viewer_dir ${PROJECT_SOURCE_DIR}/viewer)
set(npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
set(npm_stamp ${npm_dir}/npm-ci.stamp)
file(MAKE_DIRECTORY ${npm_dir})
add_custom_command(
  OUTPUT ${npm_stamp}
  COMMAND ${CMAKE_COMMAND} -E copy ${viewer_dir}/package.json ${viewer_dir}/package-lock.json ${npm_dir}
  COMMAND ${QUADFORCE_NPM} ci --ignore-scripts --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${npm_stamp}
  WORKING_DIRECTORY ${npm_dir}
  DEPENDS ${viewer_dir}/package.json ${viewer_dir}/package-lock.json
  COMMENT "npm ci: the viewer's three.js, uPlot and esbuild (viewer/package-lock.json)"
  VERBATIM)

file(GLOB viewer_sources CONFIGURE_DEPENDS ${viewer_dir}/src/*)
set(bundle_cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_bundle_data.cpp)
add_custom_command(
  OUTPUT ${bundle_cpp}
  COMMAND ${QUADFORCE_NODE} ${viewer_dir}/build.mjs ${npm_dir}/node_modules ${bundle_cpp}
  DEPENDS ${npm_stamp} ${viewer_dir}/build.mjs ${viewer_sources}
  COMMENT "Bundling the viewer page (viewer/src) with esbuild"
  VERBATIM)

add_library(quadforce_view run_view.cpp ${bundle_cpp})
add_library(quadforce::view ALIAS quadforce_view)
target_link_libraries(quadforce_view
  PUBLIC quadforce_io
  PRIVATE fmt::fmt $<BUILD_INTERFACE:quadforce_warnings>)
