find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(clumpdem_core
  src/material.cpp
  src/contact_law.cpp
  src/mass_properties.cpp
  src/template.cpp
  src/broadphase.cpp
  src/grid_broadphase.cpp
  src/world.cpp
  src/sphere_tree.cpp
  src/voxel_grid.cpp
  src/shapes.cpp
  src/mesh.cpp
  src/union_mass.cpp
  src/sphere_placement.cpp
  src/template_builder.cpp)
add_library(clumpdem::core ALIAS clumpdem_core)
set_target_properties(clumpdem_core PROPERTIES EXPORT_NAME core OUTPUT_NAME clumpdem_core)
target_include_directories(clumpdem_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(clumpdem_core PUBLIC Eigen3::Eigen)
target_compile_options(clumpdem_core PRIVATE -Wall -Wextra)

install(TARGETS clumpdem_core EXPORT clumpdemTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
