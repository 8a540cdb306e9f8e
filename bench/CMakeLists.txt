# Google Benchmark programs. Speed is measured here, never asserted in tests.
# --- synthetic scene generator (sfm_io/synthetic) -------------------------------------------
# Images rendered per second at 160 x 120 and 640 x 480 (street preset).
if(TARGET geomloss_synthetic)
  add_executable(synthetic_render_bench synthetic_render_bench.cpp)
  target_link_libraries(synthetic_render_bench PRIVATE geomloss_synthetic benchmark::benchmark)
  target_compile_options(synthetic_render_bench PRIVATE -Wall -Wextra)
endif()
