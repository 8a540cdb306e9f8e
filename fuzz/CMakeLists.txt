# libFuzzer targets for the sfm/ and datasets/ readers (fuzz/README.md). Configured only with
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
# add_compile_options, because this folder is added after the libraries: geomloss_sfm and
# geomloss_datasets get coverage instrumentation (fuzzer-no-link) and ASan + UBSan as PRIVATE
# compile options, and their INTERFACE link options pull the sanitizer runtimes into everything
# that links them (the `geomloss` app of this build tree included, so it still links).
# geomloss_core is header-only (INTERFACE): its code is compiled inside the libraries and the
# fuzzers, with their flags.
set(GEOMLOSS_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
foreach(library geomloss_sfm geomloss_datasets)
  target_compile_options(${library} PRIVATE ${GEOMLOSS_SANITIZE_FLAGS} -fsanitize=fuzzer-no-link)
  target_link_options(${library} INTERFACE -fsanitize=address,undefined)
endforeach()

add_library(geomloss_fuzz_common INTERFACE)
target_include_directories(geomloss_fuzz_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

# The SfM format readers link sfm/ alone (no OpenCV); the dataset readers link datasets/.
set(GEOMLOSS_SFM_FUZZERS colmap_text colmap_binary nvm bundler lowe_keys)
set(GEOMLOSS_DATASETS_FUZZERS cambridge_labels seven_scenes dataset_metadata kapture)
set(GEOMLOSS_FUZZERS ${GEOMLOSS_SFM_FUZZERS} ${GEOMLOSS_DATASETS_FUZZERS})
foreach(name ${GEOMLOSS_FUZZERS})
  set(library geomloss::sfm)
  if(name IN_LIST GEOMLOSS_DATASETS_FUZZERS)
    set(library geomloss::datasets)
  endif()
  geomloss_add_executable(${name}_fuzzer SOURCES ${name}_fuzzer.cpp LIBS ${library} geomloss_fuzz_common)
  target_compile_options(${name}_fuzzer PRIVATE ${GEOMLOSS_SANITIZE_FLAGS} -fsanitize=fuzzer)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

add_custom_target(fuzzers)
foreach(name ${GEOMLOSS_FUZZERS})
  add_dependencies(fuzzers ${name}_fuzzer)
endforeach()
