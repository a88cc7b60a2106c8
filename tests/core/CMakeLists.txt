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
  test_conservation.cpp)
target_include_directories(test_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_core PRIVATE clumpdem::core GTest::gtest_main)
gtest_discover_tests(test_core DISCOVERY_TIMEOUT 60)
