# What `cmake --install` adds beside the targets (cmake/GeomlossTargets.cmake installs those):
# the CMake package find_package(geomloss CONFIG) reads, the documentation, and the .deb that
# `make package` builds with CPack.

include(CMakePackageConfigHelpers)

install(EXPORT geomlossTargets NAMESPACE geomloss:: DESTINATION ${GEOMLOSS_INSTALL_CMAKEDIR}
        FILE geomlossTargets.cmake)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/geomlossConfig.cmake.in
  ${CMAKE_BINARY_DIR}/geomlossConfig.cmake
  INSTALL_DESTINATION ${GEOMLOSS_INSTALL_CMAKEDIR}
  PATH_VARS GEOMLOSS_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/geomlossConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/geomlossConfig.cmake ${CMAKE_BINARY_DIR}/geomlossConfigVersion.cmake
        DESTINATION ${GEOMLOSS_INSTALL_CMAKEDIR})

install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples DESTINATION ${CMAKE_INSTALL_DOCDIR})

# The .deb (make package). Depends: the shared libraries the installed files link, as
# dpkg-shlibdeps reads them off the ELF files, plus what no ELF file names: the programs the
# toolkit starts (gnuplot for every plot of `geomloss tables`) and the Python side of the package
# (python3-torch, numpy, and the interpreter the module was built for).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME geomloss)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Camera pose regression with geometric loss functions (Kendall & Cipolla, CVPR 2017)")
set(CPACK_PACKAGE_CONTACT "geomloss maintainers <geomloss@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(geomloss_deb_depends "gnuplot-nox")
if(TARGET geomloss_python)
  math(EXPR python_next_minor "${Python3_VERSION_MINOR} + 1")
  string(APPEND geomloss_deb_depends
         ", python3 (>= ${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}), "
         "python3 (<< ${Python3_VERSION_MAJOR}.${python_next_minor}), python3-torch, python3-numpy")
endif()
set(CPACK_DEBIAN_PACKAGE_DEPENDS "${geomloss_deb_depends}")
include(CPack)
