# The experiments: the reference predictors PoseNet is compared with, trained runs turned into
# evaluations, and the orchestration of many steps (the demo, the beta sweep) with their plans
# and findings. Two libraries, so the `geomloss` binary stays free of LibTorch:
#   geomloss::experiments       no LibTorch (reference predictors, steps, plans, findings)
#   geomloss::experiments_runs  evaluating trained runs (LibTorch, through trainers/)
geomloss_add_library(experiments STATIC
  SOURCES
    src/reference_predictors.cpp
    src/step_runner.cpp
    src/demo.cpp
    src/beta_sweep.cpp
  PUBLIC geomloss::datasets geomloss::evaluation geomloss::localizer nlohmann_json::nlohmann_json
  PRIVATE geomloss::util fmt::fmt)

if(GEOMLOSS_WITH_TORCH)
  geomloss_add_library(experiments_runs STATIC
    SOURCES src/run_evaluation.cpp
    PUBLIC geomloss::experiments geomloss::trainers
    PRIVATE fmt::fmt)
endif()
