# How every geomloss target is declared, so warnings, position-independent code and the
# geomloss:: names are set in one place (docs/architecture.md).

set(GEOMLOSS_WARNING_FLAGS -Wall -Wextra)

# geomloss_add_library(NAME [STATIC|SHARED|INTERFACE] SOURCES src...
#                      [PUBLIC dep...] [PRIVATE dep...] [PRIVATE_INCLUDES dir...])
# Declares geomloss_NAME with the alias geomloss::NAME (the name the rest of the tree links and
# the installed CMake package exports). Its public headers are NAME's include/ folder; its
# code is position-independent, so a shared library or a Python module can link it.
function(geomloss_add_library name)
  cmake_parse_arguments(ARG "STATIC;SHARED;INTERFACE" "" "SOURCES;PUBLIC;PRIVATE;PRIVATE_INCLUDES" ${ARGN})
  set(target geomloss_${name})
  set(include_dir ${CMAKE_CURRENT_SOURCE_DIR}/include)
  if(ARG_INTERFACE)
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${include_dir}>)
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC})
    target_compile_features(${target} INTERFACE cxx_std_17)
  else()
    set(kind STATIC)
    if(ARG_SHARED)
      set(kind SHARED)
    endif()
    add_library(${target} ${kind} ${ARG_SOURCES})
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${include_dir}>
                                         PRIVATE ${ARG_PRIVATE_INCLUDES})
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
    target_compile_features(${target} PUBLIC cxx_std_17)
    target_compile_options(${target} PRIVATE ${GEOMLOSS_WARNING_FLAGS})
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  add_library(geomloss::${name} ALIAS ${target})
endfunction()

# geomloss_add_executable(NAME SOURCES src... [LIBS dep...])
function(geomloss_add_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_compile_options(${name} PRIVATE ${GEOMLOSS_WARNING_FLAGS})
endfunction()

# geomloss_add_test(NAME SOURCES src... [LIBS dep...] [LABELS label] [SERIAL])
# One gtest executable, its cases registered one by one. One label only: gtest_discover_tests
# passes PROPERTIES on unescaped, so a second label would be read as a property name (tests
# needing two labels use add_test). SERIAL: the test trains networks on every core; beside
# another test, LibTorch's OpenMP threads oversubscribe the cores and slow both down many
# times over.
function(geomloss_add_test name)
  cmake_parse_arguments(ARG "SERIAL" "" "SOURCES;LIBS;LABELS" ${ARGN})
  geomloss_add_executable(${name} SOURCES ${ARG_SOURCES}
                          LIBS ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "${ARG_LABELS}" RUN_SERIAL ${serial})
endfunction()
