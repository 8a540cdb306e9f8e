# Tests of experiments/: the statistics of the findings, plans, aggregation over seeds.
set(EXPERIMENTS_TEST_LIBS geomloss::experiments geomloss::test_support)
geomloss_add_test(experiments_statistics_test SOURCES statistics_test.cpp LIBS ${EXPERIMENTS_TEST_LIBS} LABELS unit)
geomloss_add_test(experiments_plan_test SOURCES plan_test.cpp LIBS ${EXPERIMENTS_TEST_LIBS} LABELS unit)
geomloss_add_test(experiments_aggregate_test SOURCES aggregate_test.cpp LIBS ${EXPERIMENTS_TEST_LIBS} LABELS unit)
geomloss_add_test(experiments_run_length_test SOURCES run_length_test.cpp LIBS ${EXPERIMENTS_TEST_LIBS} LABELS unit)
