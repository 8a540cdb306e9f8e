# The toolkit as a user gets it (test_install.py): `cmake --install` into a temporary prefix,
# then the installed programs, the C++ example built against the prefix with find_package and
# the Python example with only PYTHONPATH set, all with the source and build trees hidden; and
# the .deb of `make package`. Both install everything, so both are slow (a minute or so); both
# run one process at a time, their training on one thread, so they run beside other tests.
set(install_test_options --build ${CMAKE_BINARY_DIR} --source ${PROJECT_SOURCE_DIR} --python ${GEOMLOSS_TORCH_PYTHON})
if(TARGET geomloss-torch)
  list(APPEND install_test_options --with-torch)
endif()
if(TARGET geomloss_python)
  list(APPEND install_test_options --with-python)
endif()
add_test(NAME install_prefix COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_install.py prefix ${install_test_options})
add_test(NAME install_deb_package COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_install.py deb ${install_test_options})
set_tests_properties(install_prefix install_deb_package PROPERTIES LABELS slow TIMEOUT 900 ENVIRONMENT OMP_NUM_THREADS=1)
