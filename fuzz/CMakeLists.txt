# libFuzzer targets for the sfm_io readers (fuzz/README.md). Configured only with
# -DGEOMLOSS_BUILD_FUZZERS=ON and clang:
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#     -DGEOMLOSS_BUILD_FUZZERS=ON -DGEOMLOSS_WITH_TORCH=OFF -DGEOMLOSS_BUILD_TESTS=OFF \
#     -DGEOMLOSS_BUILD_BENCH=OFF
# scripts/run-fuzzers.sh builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR
    "GEOMLOSS_BUILD_FUZZERS needs clang (libFuzzer, -fsanitize=fuzzer); this build uses "
    "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER}. Configure a separate build folder with "
    "CC=clang-14 CXX=clang++-14, or turn GEOMLOSS_BUILD_FUZZERS off.")
endif()

# Sanitizers for the code under test. They are attached to the targets rather than set with
# add_compile_options, because this folder is added after the libraries: geomloss_sfm gets
# coverage instrumentation (fuzzer-no-link) and ASan + UBSan as PRIVATE compile options, and
# its INTERFACE link options pull the sanitizer runtimes into everything that links it (the
# `geomloss` app of this build tree included, so it still links). geomloss_core is
# header-only (INTERFACE): its code is compiled inside geomloss_sfm and the fuzzers, with
# their flags.
set(GEOMLOSS_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
target_compile_options(geomloss_sfm PRIVATE ${GEOMLOSS_SANITIZE_FLAGS} -fsanitize=fuzzer-no-link)
target_link_options(geomloss_sfm INTERFACE -fsanitize=address,undefined)

add_library(geomloss_fuzz_common INTERFACE)
target_include_directories(geomloss_fuzz_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

set(GEOMLOSS_FUZZERS
  colmap_text colmap_binary nvm bundler cambridge_labels seven_scenes dataset_metadata)
foreach(name ${GEOMLOSS_FUZZERS})
  add_executable(${name}_fuzzer ${name}_fuzzer.cpp)
  target_link_libraries(${name}_fuzzer PRIVATE geomloss_sfm geomloss_fuzz_common)
  target_compile_options(${name}_fuzzer PRIVATE ${GEOMLOSS_SANITIZE_FLAGS} -fsanitize=fuzzer
                         -Wall -Wextra)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

add_custom_target(fuzzers)
foreach(name ${GEOMLOSS_FUZZERS})
  add_dependencies(fuzzers ${name}_fuzzer)
endforeach()
