# The test-support library: TempDir, the command runner, the real-data lookup and (with
# LibTorch) the plain-tensor reference implementation of the ops. Linked by tests/ and bench/,
# never installed.
add_library(geomloss_test_support INTERFACE)
target_include_directories(geomloss_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(geomloss_test_support INTERFACE cxx_std_17)
# geomloss/testing/gzip.h compresses key files as the datasets ship them.
target_link_libraries(geomloss_test_support INTERFACE ZLIB::ZLIB)
add_library(geomloss::test_support ALIAS geomloss_test_support)

if(GEOMLOSS_WITH_TORCH)
  add_library(geomloss_test_support_torch STATIC src/tensor_reference.cpp)
  target_include_directories(geomloss_test_support_torch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(geomloss_test_support_torch PUBLIC geomloss::core ${TORCH_LIBRARIES})
  target_compile_options(geomloss_test_support_torch PRIVATE ${GEOMLOSS_WARNING_FLAGS})
  add_library(geomloss::test_support_torch ALIAS geomloss_test_support_torch)
endif()
