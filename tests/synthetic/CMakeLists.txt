# Tests of the synthetic scene generator (sfm_io/synthetic).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs features2d)

geomloss_add_test(synthetic_raycast_test SOURCES synthetic_raycast_test.cpp LIBS geomloss_synthetic)
geomloss_add_test(synthetic_render_test SOURCES synthetic_render_test.cpp LIBS geomloss_synthetic)
geomloss_add_test(synthetic_visibility_test SOURCES synthetic_visibility_test.cpp LIBS geomloss_synthetic)
geomloss_add_test(synthetic_presets_test SOURCES synthetic_presets_test.cpp LIBS geomloss_synthetic)
geomloss_add_test(synthetic_contact_sheet_test SOURCES synthetic_contact_sheet_test.cpp
                  LIBS geomloss_synthetic opencv_core opencv_imgcodecs)
geomloss_add_test(synthetic_sift_test SOURCES synthetic_sift_test.cpp
                  LIBS geomloss_synthetic opencv_core opencv_features2d)
foreach(t synthetic_contact_sheet_test synthetic_sift_test)
  target_include_directories(${t} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endforeach()
