# How every geomloss target is declared, so warnings, position-independent code, the
# geomloss:: names and the install rules are set in one place (docs/architecture.md).

include(GNUInstallDirs)

set(GEOMLOSS_WARNING_FLAGS -Wall -Wextra)

# Install layout below the prefix (cmake --install BUILD --prefix P, or the .deb's /usr).
set(GEOMLOSS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/geomloss)
set(GEOMLOSS_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/geomloss)
set(GEOMLOSS_INSTALL_PYTHONDIR lib/python3/dist-packages CACHE STRING
    "Where the Python package geomloss is installed, relative to the prefix (Debian's layout)")
# Installed programs and the Python module find libgeomloss_torch.so through a relative RPATH,
# so the prefix can be anywhere.
function(geomloss_rpath_to_libdir out_var from_dir)
  file(RELATIVE_PATH rel "/${from_dir}" "/${CMAKE_INSTALL_LIBDIR}")
  string(REGEX REPLACE "/$" "" rel "${rel}")  # "../../../" for a parent folder
  set(${out_var} "$ORIGIN/${rel}" PARENT_SCOPE)
endfunction()

# geomloss_add_library(NAME [STATIC|SHARED|INTERFACE] SOURCES src...
#                      [PUBLIC dep...] [PRIVATE dep...] [PRIVATE_INCLUDES dir...])
# Declares geomloss_NAME with the alias geomloss::NAME (the name the rest of the tree links and
# the installed CMake package exports). Its public headers are NAME's include/ folder; its
# code is position-independent, so a shared library or a Python module can link it. The
# library and its headers are installed and exported (export set geomlossTargets).
# geomloss_unity_build(target...)
# Compiles a target's files in batches of 8 per translation unit (CMake's UNITY_BUILD): the headers
# they share (LibTorch's above all, CLI11's, OpenCV's) are then parsed once per batch instead of
# once per file, which is most of a library's compile time on two cores. The files must not
# define the same name at namespace scope (anonymous namespaces included); a file that cannot
# share sets SKIP_UNITY_BUILD_INCLUSION. GEOMLOSS_UNITY_BUILD=OFF compiles file by file.
function(geomloss_unity_build)
  if(GEOMLOSS_UNITY_BUILD)
    set_target_properties(${ARGN} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
endfunction()

function(geomloss_add_library name)
  cmake_parse_arguments(ARG "STATIC;SHARED;INTERFACE" "" "SOURCES;PUBLIC;PRIVATE;PRIVATE_INCLUDES" ${ARGN})
  set(target geomloss_${name})
  set(include_dir ${CMAKE_CURRENT_SOURCE_DIR}/include)
  if(ARG_INTERFACE)
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${include_dir}>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC})
    target_compile_features(${target} INTERFACE cxx_std_17)
  else()
    set(kind STATIC)
    if(ARG_SHARED)
      set(kind SHARED)
    endif()
    add_library(${target} ${kind} ${ARG_SOURCES})
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${include_dir}>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                         PRIVATE ${ARG_PRIVATE_INCLUDES})
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
    target_compile_features(${target} PUBLIC cxx_std_17)
    target_compile_options(${target} PRIVATE ${GEOMLOSS_WARNING_FLAGS})
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    geomloss_unity_build(${target})
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  add_library(geomloss::${name} ALIAS ${target})
  install(TARGETS ${target} EXPORT geomlossTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(EXISTS ${include_dir})
    install(DIRECTORY ${include_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endfunction()

# geomloss_add_executable(NAME SOURCES src... [LIBS dep...] [INSTALL])
# INSTALL: a program of the installed toolkit (PREFIX/bin, RPATH to PREFIX/lib).
function(geomloss_add_executable name)
  cmake_parse_arguments(ARG "INSTALL" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_compile_options(${name} PRIVATE ${GEOMLOSS_WARNING_FLAGS})
  if(ARG_INSTALL)
    geomloss_rpath_to_libdir(rpath ${CMAKE_INSTALL_BINDIR})
    set_target_properties(${name} PROPERTIES INSTALL_RPATH "${rpath}")
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endfunction()

# geomloss_add_data(file...)
# Data the programs read at run time (libgeomloss/util/include/geomloss/util/data_files.h):
# copied to BUILD/share/geomloss/ (again whenever the source changes, which re-runs CMake) and
# installed to PREFIX/share/geomloss/.
function(geomloss_add_data)
  foreach(file ${ARGN})
    get_filename_component(name ${file} NAME)
    configure_file(${file} ${CMAKE_BINARY_DIR}/${GEOMLOSS_INSTALL_DATADIR}/${name} COPYONLY)
    install(FILES ${file} DESTINATION ${GEOMLOSS_INSTALL_DATADIR})
  endforeach()
endfunction()

# geomloss_add_test(NAME SOURCES src... [LIBS dep...] [LABELS label] [ONE_THREAD])
# One gtest executable, its cases registered one by one. One label only: gtest_discover_tests
# passes PROPERTIES on unescaped, so a second label would be read as a property name (tests
# needing two labels use add_test). ONE_THREAD: the test trains networks; LibTorch's OpenMP
# threads on every core beside another test would oversubscribe the cores and slow both down
# many times over, so its networks get one thread (OMP_NUM_THREADS=1, which --threads 0 and
# LibTorch's default follow) and it runs beside another test. (They were RUN_SERIAL, which left
# the second core idle: at the sizes tests train, two threads were hardly faster than one.)
function(geomloss_add_test name)
  cmake_parse_arguments(ARG "ONE_THREAD" "" "SOURCES;LIBS;LABELS" ${ARGN})
  geomloss_add_executable(${name} SOURCES ${ARG_SOURCES}
                          LIBS ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  set(properties)
  if(ARG_ONE_THREAD)
    set(properties ENVIRONMENT OMP_NUM_THREADS=1)
  endif()
  if(ARG_LABELS)
    list(APPEND properties LABELS ${ARG_LABELS})
  endif()
  # An empty PROPERTIES must not be passed either (gtest_discover_tests expects values after it).
  # A second ENVIRONMENT variable would break as a second label does.
  if(properties)
    gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
  else()
    gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60)
  endif()
endfunction()
