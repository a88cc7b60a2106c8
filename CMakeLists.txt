cmake_minimum_required(VERSION 3.20)
project(clumpdem VERSION 0.1.0 LANGUAGES C CXX)

# Options (CLUMPDEM_*). Tests and scenarios only when clumpdem is the top-level project.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(CLUMPDEM_TOP_LEVEL ON)
else()
  set(CLUMPDEM_TOP_LEVEL OFF)
endif()
option(CLUMPDEM_BUILD_TESTS "Build the GoogleTest suite" ${CLUMPDEM_TOP_LEVEL})
option(CLUMPDEM_BUILD_PYTHON "Build the pybind11 module clumpdem._core" ON)
option(CLUMPDEM_WITH_BULLET "Build the Bullet broadphase plugin" ON)
option(CLUMPDEM_WITH_ODE "Build the ODE broadphase plugin" ON)
option(CLUMPDEM_WITH_HDF5 "Build the HDF5 writer plugin" ON)
option(CLUMPDEM_BUILD_BENCHMARKS "Build the C++ benchmark drivers (benchmarks/)" ${CLUMPDEM_TOP_LEVEL})

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# No -ffast-math anywhere: results must be bit-for-bit reproducible.
include(cmake/sanitizers.cmake)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

add_subdirectory(core)
if(CLUMPDEM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(CLUMPDEM_WITH_BULLET)
  add_subdirectory(plugins/bullet)
endif()
if(CLUMPDEM_WITH_ODE)
  add_subdirectory(plugins/ode)
endif()
if(CLUMPDEM_WITH_HDF5)
  add_subdirectory(plugins/hdf5)
endif()
if(CLUMPDEM_BUILD_PYTHON)
  add_subdirectory(bindings/python)
endif()
if(CLUMPDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(CLUMPDEM_FUZZ)
  add_subdirectory(tests/fuzz)
  # The C++ sources are formatted with the root .clang-format (tools/format.sh); checked where
  # clang-format is installed (Debian's clang-format; not needed to build or test otherwise).
  find_program(CLUMPDEM_CLANG_FORMAT NAMES clang-format clang-format-14)
  if(CLUMPDEM_CLANG_FORMAT)
    add_test(NAME Format.ClangFormat COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/format.sh --check)
    set_tests_properties(Format.ClangFormat PROPERTIES ENVIRONMENT "CLANG_FORMAT=${CLUMPDEM_CLANG_FORMAT}"
                         SKIP_RETURN_CODE 77)
  endif()
endif()

# Installation: headers, libraries and a CMake package (find_package(clumpdem)).
install(EXPORT clumpdemTargets NAMESPACE clumpdem:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clumpdem)
configure_package_config_file(cmake/clumpdemConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/clumpdemConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clumpdem)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/clumpdemConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/clumpdemConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/clumpdemConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/clumpdem)
