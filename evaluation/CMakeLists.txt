# Metrics, evaluation directories, the paper's tables and numbers, plots and the report
# (docs/evaluation.md). No LibTorch, no OpenCV.
geomloss_add_library(evaluation STATIC
  SOURCES
    src/csv.cpp
    src/metrics.cpp
    src/reprojection_error.cpp
    src/error_directions.cpp
    src/summary_json.cpp
    src/eval_dir.cpp
    src/predictions.cpp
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
# The paper's published numbers (paper_results.h), read at run time from share/geomloss/ of the
# build or the install (libgeomloss/util/include/geomloss/util/data_files.h).
geomloss_add_data(data/paper_results.json)
