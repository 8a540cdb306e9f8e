# Tests of sfm/. Suites are named sfm_* so `ctest -R sfm` selects them.
# Labels: colmap (runs the real `colmap` binary; skips when it is not on PATH),
# realdata (reads $GEOMLOSS_REALDATA; skips when unset).
set(SFM_TEST_LIBS geomloss::sfm geomloss::test_support)
geomloss_add_test(sfm_camera_models_test SOURCES sfm_camera_models_test.cpp LIBS ${SFM_TEST_LIBS})
geomloss_add_test(sfm_colmap_io_test SOURCES sfm_colmap_io_test.cpp LIBS ${SFM_TEST_LIBS})
geomloss_add_test(sfm_colmap_errors_test SOURCES sfm_colmap_errors_test.cpp LIBS ${SFM_TEST_LIBS})
geomloss_add_test(sfm_colmap_peer_test SOURCES sfm_colmap_peer_test.cpp LIBS ${SFM_TEST_LIBS} LABELS colmap)
geomloss_add_test(sfm_colmap_realdata_test SOURCES sfm_colmap_realdata_test.cpp LIBS ${SFM_TEST_LIBS}
                  LABELS realdata)

# VisualSFM NVM and Bundler readers; their real-file tests skip unless GEOMLOSS_REALDATA is set.
geomloss_add_test(sfm_nvm_io_test SOURCES nvm_io_test.cpp LIBS ${SFM_TEST_LIBS})
geomloss_add_test(sfm_bundler_io_test SOURCES bundler_io_test.cpp LIBS ${SFM_TEST_LIBS})
# Lowe's SIFT key files, plain and gzip-compressed.
geomloss_add_test(sfm_lowe_keys_test SOURCES lowe_keys_test.cpp LIBS ${SFM_TEST_LIBS})


# The streaming statistics of `geomloss inspect` against the Scene path.
geomloss_add_test(sfm_scene_statistics_test SOURCES scene_statistics_test.cpp LIBS ${SFM_TEST_LIBS})
geomloss_add_test(sfm_nvm_statistics_test SOURCES nvm_statistics_test.cpp LIBS ${SFM_TEST_LIBS})
geomloss_add_test(sfm_text_numbers_test SOURCES text_numbers_test.cpp LIBS ${SFM_TEST_LIBS})
