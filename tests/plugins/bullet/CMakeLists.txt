add_executable(test_bullet_broadphase test_bullet_broadphase.cpp)
target_link_libraries(test_bullet_broadphase PRIVATE clumpdem::bullet GTest::gtest_main)
target_include_directories(test_bullet_broadphase PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_options(test_bullet_broadphase PRIVATE -Wall -Wextra)
# The prefix puts "bullet" in every test name, so `ctest -R bullet` selects them.
gtest_discover_tests(test_bullet_broadphase TEST_PREFIX "bullet_broadphase." DISCOVERY_TIMEOUT 60)

add_executable(test_bullet_mesh_midphase test_bullet_mesh_midphase.cpp)
target_link_libraries(test_bullet_mesh_midphase PRIVATE clumpdem::bullet GTest::gtest_main)
target_compile_options(test_bullet_mesh_midphase PRIVATE -Wall -Wextra)
gtest_discover_tests(test_bullet_mesh_midphase TEST_PREFIX "bullet_mesh_midphase." DISCOVERY_TIMEOUT 60)

add_executable(test_bullet_coupling test_bullet_coupling.cpp)
target_link_libraries(test_bullet_coupling PRIVATE clumpdem::bullet_coupling GTest::gtest_main)
target_compile_options(test_bullet_coupling PRIVATE -Wall -Wextra)
gtest_discover_tests(test_bullet_coupling TEST_PREFIX "bullet_coupling." DISCOVERY_TIMEOUT 60)
