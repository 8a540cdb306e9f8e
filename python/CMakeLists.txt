# The Python package geomloss: the pure-Python files of geomloss/ and the pybind11 module
# geomloss/_geomloss (src/module.cpp) over the libraries. The build tree holds a complete
# package in BUILD/python (PYTHONPATH=BUILD/python); the install puts the same files in
# PREFIX/${GEOMLOSS_INSTALL_PYTHONDIR}/geomloss.
set(GEOMLOSS_PYTHON_FILES __init__.py ops.py nn.py data.py runs.py)
set(package_dir ${CMAKE_BINARY_DIR}/python/geomloss)

# NO_EXTRAS: no link-time optimisation (it would only slow the link of the static libraries)
# and no stripping.
pybind11_add_module(geomloss_python MODULE NO_EXTRAS src/module.cpp)
target_link_libraries(geomloss_python PRIVATE geomloss::trainers geomloss::datasets geomloss::sfm geomloss::torch)
target_compile_options(geomloss_python PRIVATE ${GEOMLOSS_WARNING_FLAGS})
geomloss_rpath_to_libdir(python_rpath ${GEOMLOSS_INSTALL_PYTHONDIR}/geomloss)
set_target_properties(geomloss_python PROPERTIES
  OUTPUT_NAME _geomloss
  LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  INSTALL_RPATH "${python_rpath}")
install(TARGETS geomloss_python LIBRARY DESTINATION ${GEOMLOSS_INSTALL_PYTHONDIR}/geomloss)

foreach(file ${GEOMLOSS_PYTHON_FILES})
  # Copied again whenever the source changes (configure_file re-runs CMake).
  configure_file(geomloss/${file} ${package_dir}/${file} COPYONLY)
  install(FILES geomloss/${file} DESTINATION ${GEOMLOSS_INSTALL_PYTHONDIR}/geomloss)
endforeach()
