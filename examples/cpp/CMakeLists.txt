# An outside application embedding clumpdem: find_package + link, nothing else.
cmake_minimum_required(VERSION 3.20)
project(clumpdem_example LANGUAGES CXX)
find_package(clumpdem REQUIRED)
add_executable(bounce main.cpp)
target_link_libraries(bounce PRIVATE clumpdem::core clumpdem::bullet clumpdem::hdf5)
# Two-way coupling with Bullet rigid bodies: a motor-driven wheel on a bed of grains.
add_executable(bullet_coupling bullet_coupling.cpp)
target_link_libraries(bullet_coupling PRIVATE clumpdem::bullet_coupling)
