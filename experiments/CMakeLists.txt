# The experiments: the reference predictors PoseNet is compared with, trained runs turned into
# evaluations, and the orchestration of many steps (experiment plans, the demo, the beta
# sweep) with their statistics, findings and report. Two libraries, so the `geomloss` binary
# stays free of LibTorch:
#   geomloss::experiments       no LibTorch (predictors, steps, plans, statistics, report)
#   geomloss::experiments_runs  evaluating trained runs (LibTorch, through trainers/)

# The shipped plans, compiled in (plan.h shipped_plan).
set(GEOMLOSS_PLAN_NAMES demo demo-quick demo-extended paper-table2 reprojection-study)
set(GEOMLOSS_PLAN_ENTRIES)
set(GEOMLOSS_PLAN_FILES)
foreach(name ${GEOMLOSS_PLAN_NAMES})
  list(APPEND GEOMLOSS_PLAN_ENTRIES "${name}=${CMAKE_CURRENT_SOURCE_DIR}/plans/${name}.json")
  list(APPEND GEOMLOSS_PLAN_FILES ${CMAKE_CURRENT_SOURCE_DIR}/plans/${name}.json)
endforeach()
set(GEOMLOSS_PLANS_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/shipped_plans.h)
string(REPLACE ";" "\\;" GEOMLOSS_PLAN_ARG "${GEOMLOSS_PLAN_ENTRIES}")
add_custom_command(
  OUTPUT ${GEOMLOSS_PLANS_HEADER}
  COMMAND ${CMAKE_COMMAND} "-DPLANS=${GEOMLOSS_PLAN_ARG}" -DOUT=${GEOMLOSS_PLANS_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake_embed_plans.cmake
  DEPENDS ${GEOMLOSS_PLAN_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake_embed_plans.cmake
  COMMENT "Embedding the shipped experiment plans")

geomloss_add_library(experiments STATIC
  SOURCES
    src/reference_predictors.cpp
    src/step_runner.cpp
    src/beta_sweep.cpp
    src/statistics.cpp
    src/aggregate.cpp
    src/plan.cpp
    src/scene_difficulty.cpp
    src/weighting_check.cpp
    src/run_length.cpp
    src/experiment_steps.cpp
    src/experiment.cpp
    ${GEOMLOSS_PLANS_HEADER}
  PUBLIC geomloss::datasets geomloss::evaluation geomloss::localizer geomloss::train_settings nlohmann_json::nlohmann_json
  PRIVATE geomloss::util fmt::fmt
  PRIVATE_INCLUDES ${CMAKE_CURRENT_BINARY_DIR}/generated)

if(GEOMLOSS_WITH_TORCH)
  geomloss_add_library(experiments_runs STATIC
    SOURCES src/run_evaluation.cpp
    PUBLIC geomloss::experiments geomloss::trainers
    PRIVATE fmt::fmt)
endif()
