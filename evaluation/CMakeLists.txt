# Metrics, evaluation directories, the paper's tables and numbers, plots and the report
# (docs/evaluation.md). No LibTorch, no OpenCV.
geomloss_add_library(evaluation STATIC
  SOURCES
    src/csv.cpp
    src/metrics.cpp
    src/summary_json.cpp
    src/eval_dir.cpp
    src/table_format.cpp
    src/paper_results.cpp
    src/tables.cpp
    src/gnuplot.cpp
    src/plots.cpp
    src/training_log.cpp
    src/camera_map.cpp
    src/report.cpp
    src/tables_report.cpp
  PUBLIC geomloss::datasets nlohmann_json::nlohmann_json
  PRIVATE geomloss::util fmt::fmt)
# The paper's published numbers (paper_results.h) are read from the source tree.
target_compile_definitions(geomloss_evaluation PRIVATE
  GEOMLOSS_PAPER_RESULTS_JSON="${CMAKE_CURRENT_SOURCE_DIR}/data/paper_results.json")
