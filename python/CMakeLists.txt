# The Python package quadforce: the pybind11 extension _quadforce (bindings/) and the pure-Python
# package (quadforce/*.py), assembled in <build>/python/quadforce so that
#   PYTHONPATH=<build>/python /usr/bin/python3 -c "import quadforce"
# works from the build tree; `cmake --install` copies the folder where Debian's python3 finds
# it under the prefix.
set(quadforce_python_dir ${CMAKE_CURRENT_BINARY_DIR}/quadforce)

file(GLOB quadforce_binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp)
list(SORT quadforce_binding_sources)
# NO_EXTRAS: no link-time optimisation and no stripping; the simulation code is the static
# libraries' (the CLI's objects), so the module computes what the CLI computes.
pybind11_add_module(_quadforce MODULE NO_EXTRAS ${quadforce_binding_sources})
# pybind11's and Python's headers come from imported targets, so they are SYSTEM includes: the
# warning set applies to our binding code only.
target_link_libraries(_quadforce PRIVATE quadforce_io quadforce_sweep quadforce_warnings)
set_target_properties(_quadforce PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${quadforce_python_dir})

# The package's .py files, copied next to the extension at every build that changes them.
file(GLOB quadforce_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/quadforce/*.py)
list(SORT quadforce_python_sources)
set(quadforce_python_copies)
foreach(source IN LISTS quadforce_python_sources)
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${quadforce_python_dir}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${quadforce_python_dir}/${name}
                     DEPENDS ${source}
                     COMMENT "Python package: quadforce/${name}"
                     VERBATIM)
  list(APPEND quadforce_python_copies ${quadforce_python_dir}/${name})
endforeach()
add_custom_target(quadforce_python_files ALL DEPENDS ${quadforce_python_copies})
add_dependencies(_quadforce quadforce_python_files)

# Where Debian's /usr/bin/python3 looks under a prefix: /usr/lib/python3/dist-packages for the
# system prefix /usr (Debian's own packages), PREFIX/lib/python3.<minor>/dist-packages for any
# other (its sys.path has /usr/local/lib/python3.11/dist-packages). Chosen when installing, so
# that `cmake --install --prefix P` is honoured.
install(CODE "
  if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
    set(quadforce_python_site \"lib/python3/dist-packages\")
  else()
    set(quadforce_python_site \"lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages\")
  endif()
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/\${quadforce_python_site}/quadforce\"
       TYPE FILE FILES ${quadforce_python_sources})
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/\${quadforce_python_site}/quadforce\"
       TYPE MODULE FILES \"$<TARGET_FILE:_quadforce>\")
" COMPONENT python)
