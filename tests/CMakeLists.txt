find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(core)
if(CLUMPDEM_WITH_BULLET)
  add_subdirectory(plugins/bullet)
endif()
if(CLUMPDEM_WITH_ODE)
  add_subdirectory(plugins/ode)
endif()
if(CLUMPDEM_WITH_HDF5)
  add_subdirectory(plugins/hdf5)
endif()
# The fuzz harnesses' replays of their corpus and regression inputs (tests/fuzz/CMakeLists.txt).
add_subdirectory(fuzz)

# The README's C++ example, built against the installed package as an outside consumer.
if(CLUMPDEM_WITH_BULLET AND CLUMPDEM_WITH_HDF5)
  list(JOIN CLUMPDEM_SANITIZER_FLAGS " " _consumer_flags)
  add_test(NAME install_consumer_example
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
            "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}" "-DSANITIZER_FLAGS=${_consumer_flags}" -P ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer.cmake)
  set_tests_properties(install_consumer_example PROPERTIES TIMEOUT 600)
endif()
