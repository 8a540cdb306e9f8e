geomloss_add_test(pose_costs_test SOURCES pose_costs_test.cpp LIBS geomloss::test_support geomloss::ceres LABELS ceres)
