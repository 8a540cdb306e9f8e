# One gtest executable per unit under test, in folders mirroring the modules; the helpers they
# share are the test-support library in support/ (never installed).
#
# The tests' own code is compiled at GEOMLOSS_TEST_OPTIMIZATION (-O1 unless a Debug build):
# at -O3 a test file's assertions and instantiations took 7-10 s of code generation each
# (quaternion_test.cpp 9.2 s, 5.7 s at -O1), about half the build. The code under test, the
# libraries and programs, stays at the build type's flags; x86-64 without -ffast-math gives the
# same floating-point results at either level.
set(GEOMLOSS_TEST_OPTIMIZATION "-O1" CACHE STRING "Optimisation of the test executables' own files (empty: the build type's)")
if(GEOMLOSS_TEST_OPTIMIZATION)
  add_compile_options("$<$<NOT:$<CONFIG:Debug>>:${GEOMLOSS_TEST_OPTIMIZATION}>")
endif()
add_subdirectory(support)
add_subdirectory(libgeomloss)
add_subdirectory(sfm)
add_subdirectory(datasets)
add_subdirectory(synthetic)
if(GEOMLOSS_WITH_TORCH)
  add_subdirectory(trainers)
endif()
add_subdirectory(localizer)
add_subdirectory(evaluation)
add_subdirectory(experiments)
add_subdirectory(apps)
if(TARGET geomloss_python)
  add_subdirectory(python)
endif()
# The installed toolkit: a prefix with the source and build trees hidden, the examples built
# against it, and the .deb.
add_subdirectory(install)

# The layers of docs/architecture.md, and the checker's own test on planted violations.
add_test(NAME architecture_layers COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_layers.py
                                          ${PROJECT_SOURCE_DIR})
add_test(NAME architecture_layers_self_test
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/architecture/test_check_layers.py ${PROJECT_SOURCE_DIR})
set_tests_properties(architecture_layers architecture_layers_self_test PROPERTIES LABELS architecture TIMEOUT 300)
