add_subdirectory(ceres)
if(GEOMLOSS_WITH_TORCH)
  add_subdirectory(torch)
endif()
