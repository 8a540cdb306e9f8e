# Tests of evaluation/ (metrics, result files, tables, plots, report). Suites are named
# evaluation_* so `ctest -R evaluation_` selects them.
set(EVALUATION_TEST_INCLUDES ${CMAKE_CURRENT_SOURCE_DIR})

geomloss_add_test(evaluation_metrics_test
  SOURCES metrics_test.cpp
  LIBS geomloss::test_support geomloss::evaluation)
geomloss_add_test(evaluation_reprojection_error_test
  SOURCES reprojection_error_test.cpp
  LIBS geomloss::test_support geomloss::evaluation)
geomloss_add_test(evaluation_eval_dir_test
  SOURCES eval_dir_test.cpp
  LIBS geomloss::test_support geomloss::evaluation)
target_include_directories(evaluation_eval_dir_test PRIVATE ${EVALUATION_TEST_INCLUDES})
geomloss_add_test(evaluation_tables_test
  SOURCES tables_test.cpp
  LIBS geomloss::test_support geomloss::evaluation)
target_include_directories(evaluation_tables_test PRIVATE ${EVALUATION_TEST_INCLUDES})
# Runs the real gnuplot (Debian's gnuplot-nox); decodes the PNGs with OpenCV.
geomloss_add_test(evaluation_plots_test
  SOURCES plots_test.cpp
  LIBS geomloss::test_support geomloss::evaluation ${OpenCV_LIBS})
target_include_directories(evaluation_plots_test PRIVATE ${EVALUATION_TEST_INCLUDES})
target_include_directories(evaluation_plots_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# Runs gnuplot and, when installed, headless Chromium (skips with a message otherwise);
# labelled like the colmap tests, by the outside binary it needs.
geomloss_add_test(evaluation_report_test
  SOURCES report_test.cpp
  LIBS geomloss::test_support geomloss::evaluation
  LABELS chromium)
target_include_directories(evaluation_report_test PRIVATE ${EVALUATION_TEST_INCLUDES})
# Runs the built `geomloss tables` (and gnuplot).
geomloss_add_test(evaluation_tables_cli_test
  SOURCES tables_cli_test.cpp
  LIBS geomloss::test_support geomloss::evaluation)
target_include_directories(evaluation_tables_cli_test PRIVATE ${EVALUATION_TEST_INCLUDES})
target_compile_definitions(evaluation_tables_cli_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
add_dependencies(evaluation_tables_cli_test geomloss)
# Predictions files (geomloss predict, eval --predictions) and the data-file lookup.
geomloss_add_test(evaluation_predictions_test
  SOURCES predictions_test.cpp
  LIBS geomloss::test_support geomloss::evaluation geomloss::util)
target_include_directories(evaluation_predictions_test PRIVATE ${EVALUATION_TEST_INCLUDES})

# paper_results.json cell by cell against the paper's LaTeX (../shared/paper beside the source
# tree; skips with a message when it is absent).
geomloss_add_test(evaluation_paper_results_tex_test
  SOURCES paper_results_tex_test.cpp
  LIBS geomloss::test_support geomloss::evaluation)
target_compile_definitions(evaluation_paper_results_tex_test PRIVATE GEOMLOSS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
