# Header-only core: the maths, templated on the scalar. Needs only the standard library.
add_library(geomloss_core INTERFACE)
target_include_directories(geomloss_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(geomloss_core INTERFACE cxx_std_17)

add_subdirectory(ceres)
if(GEOMLOSS_WITH_TORCH)
  add_subdirectory(torch)
endif()
