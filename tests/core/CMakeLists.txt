add_executable(test_core
  test_contact_law.cpp
  test_hertz.cpp
  test_restitution.cpp
  test_friction.cpp
  test_rotation.cpp
  test_templates.cpp
  test_neighbors.cpp
  test_determinism.cpp
  test_bad_input.cpp
  test_conservation.cpp
  test_midphase.cpp
  test_regression.cpp
  test_grid_broadphase.cpp
  test_lazy_state.cpp
  test_submodels.cpp
  test_guards.cpp
  test_mesh_walls.cpp
  test_wall_motion.cpp
  test_periodic.cpp
  test_remove_bodies.cpp)
target_include_directories(test_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_core PRIVATE clumpdem::core GTest::gtest_main)
# Passive OpenMP waiting: under ctest -j the threads tests share the cores with other tests,
# and spinning threads would slow every test down (results do not depend on it).
gtest_discover_tests(test_core DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
# The vector-kernel test again with the kernels capped at AVX2, so that a machine with AVX-512
# checks both instruction sets against the scalar path.
add_test(NAME VectorKernels.MatchScalarBitForBit.avx2 COMMAND test_core --gtest_filter=VectorKernels.*)
set_tests_properties(VectorKernels.MatchScalarBitForBit.avx2 PROPERTIES
  ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;CLUMPDEM_VECTOR_KERNELS=avx2")

# Geometry suites (issue 3), one executable each; every .cpp in the folder is part of it.
foreach(suite mass mesh placement)
  file(GLOB suite_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/*.cpp)
  if(suite_sources)
    add_executable(test_${suite} ${suite_sources})
    target_link_libraries(test_${suite} PRIVATE clumpdem::core GTest::gtest_main GTest::gmock)
    target_include_directories(test_${suite} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    gtest_discover_tests(test_${suite} TEST_PREFIX "${suite}." DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# The template factory (core/src/templates/) includes nothing of the World
# (core/cmake/templates_independent.cmake).
add_test(NAME Templates.IndependentOfWorld
  COMMAND ${CMAKE_COMMAND} -DTEMPLATES_DIR=${PROJECT_SOURCE_DIR}/core/src/templates
          -P ${PROJECT_SOURCE_DIR}/core/cmake/templates_independent.cmake)
