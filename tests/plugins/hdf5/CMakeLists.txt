# The test reads files back with the HDF5 C API, so it links HDF5 itself.
find_package(HDF5 REQUIRED COMPONENTS C)
add_executable(test_hdf5_writer test_hdf5_writer.cpp test_template_file.cpp)
target_link_libraries(test_hdf5_writer PRIVATE clumpdem::hdf5 hdf5::hdf5 GTest::gtest_main)
target_compile_options(test_hdf5_writer PRIVATE -Wall -Wextra)
# Crafted template files that crashed earlier readers, replayed by RegressionFilesAreRefused.
target_compile_definitions(test_hdf5_writer PRIVATE
  CLUMPDEM_TEMPLATE_REGRESSIONS="${PROJECT_SOURCE_DIR}/tests/fuzz/regressions/template")
# Prefixed so that `ctest -R hdf5` selects them.
gtest_discover_tests(test_hdf5_writer TEST_PREFIX "hdf5." DISCOVERY_TIMEOUT 30)
