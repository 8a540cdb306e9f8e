# One gtest executable per unit under test, in folders mirroring the modules; the helpers they
# share are the test-support library in support/ (never installed).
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
add_subdirectory(apps)
