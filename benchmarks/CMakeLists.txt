# Benchmark drivers through the C++ API (no Python): scenarios/benchmarks/compare.py runs
# clumpdem_settle beside the Python scripts when it is built.
add_executable(clumpdem_settle settle.cpp)
target_link_libraries(clumpdem_settle PRIVATE clumpdem::core)
target_compile_options(clumpdem_settle PRIVATE -Wall -Wextra)
