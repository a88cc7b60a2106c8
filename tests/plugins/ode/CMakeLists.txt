add_executable(test_ode_broadphase test_ode_broadphase.cpp)
target_link_libraries(test_ode_broadphase PRIVATE clumpdem::ode GTest::gtest_main)
target_include_directories(test_ode_broadphase PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_options(test_ode_broadphase PRIVATE -Wall -Wextra)
# The prefix puts "ode" in every test name, so `ctest -R ode` selects them.
gtest_discover_tests(test_ode_broadphase TEST_PREFIX "ode_broadphase." DISCOVERY_TIMEOUT 60)
