# Benchmark drivers through the C++ API (no Python): scenarios/benchmarks/compare.py runs
# clumpdem_settle beside the Python scripts when it is built.
add_executable(clumpdem_settle settle.cpp)
target_link_libraries(clumpdem_settle PRIVATE clumpdem::core)
target_compile_options(clumpdem_settle PRIVATE -Wall -Wextra)

# Template-building stages (mesh check, voxelisation, placement, union mass); the mesh
# generators are the tests' own, from a header free of GoogleTest.
add_executable(clumpdem_shapes shapes.cpp)
target_include_directories(clumpdem_shapes PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
target_link_libraries(clumpdem_shapes PRIVATE clumpdem::core)
target_compile_options(clumpdem_shapes PRIVATE -Wall -Wextra)
