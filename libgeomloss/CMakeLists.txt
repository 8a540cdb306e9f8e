# Header-only core: the maths, templated on the scalar. Needs only the standard library.
geomloss_add_library(core INTERFACE)

# Small helpers every module may use: the parallel loop, SplitMix64 hashing, child processes.
add_subdirectory(util)
add_subdirectory(ceres)
if(GEOMLOSS_WITH_TORCH)
  add_subdirectory(torch)
endif()
