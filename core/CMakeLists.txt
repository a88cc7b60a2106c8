find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Two systems in one library. The World and what it runs on: materials, the contact law,
# templates as the World holds them, broadphases, the step and its kernels.
set(CLUMPDEM_WORLD_SOURCES
  src/material.cpp
  src/contact_law.cpp
  src/contact_models.cpp
  src/mass_properties.cpp
  src/template.cpp
  src/broadphase.cpp
  src/grid_broadphase.cpp
  src/world/world.cpp
  src/world/scene.cpp
  src/world/time_step.cpp
  src/world/integrate.cpp
  src/world/neighbor_lists.cpp
  src/world/contact_partition.cpp
  src/world/contact_pass.cpp
  src/world/mesh_walls.cpp
  src/world/wall_motion.cpp
  src/world/output.cpp
  src/world/queries.cpp
  src/world/guards.cpp
  src/sphere_kernels.cpp
  src/sphere_kernels_avx2.cpp
  src/sphere_kernels_avx512.cpp
  src/sphere_tree.cpp)
# The template factory (src/templates/): voxel grids, shapes, meshes, sphere placement, union
# mass, the builder. It makes Templates and needs no World; the dependency goes one way only,
# which cmake/templates_independent.cmake checks here and as the test
# Templates.IndependentOfWorld (tests/core/CMakeLists.txt).
set(CLUMPDEM_TEMPLATE_SOURCES
  src/templates/voxel_grid.cpp
  src/templates/shapes.cpp
  src/templates/mesh.cpp
  src/templates/mesh_predicates.cpp
  src/templates/mesh_read.cpp
  src/templates/mesh_check.cpp
  src/templates/mesh_voxelize.cpp
  src/templates/union_mass.cpp
  src/templates/placement_common.cpp
  src/templates/placement_medial.cpp
  src/templates/placement_surface.cpp
  src/templates/template_builder.cpp
  src/templates/progress.cpp)
include(cmake/templates_independent.cmake)
clumpdem_check_templates_independent(${CMAKE_CURRENT_SOURCE_DIR}/src/templates)

add_library(clumpdem_core ${CLUMPDEM_WORLD_SOURCES} ${CLUMPDEM_TEMPLATE_SOURCES})
add_library(clumpdem::core ALIAS clumpdem_core)
set_target_properties(clumpdem_core PROPERTIES EXPORT_NAME core OUTPUT_NAME clumpdem_core)
target_include_directories(clumpdem_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(clumpdem_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(clumpdem_core PUBLIC Eigen3::Eigen)
target_compile_options(clumpdem_core PRIVATE -Wall -Wextra)
# The vector kernels (src/sphere_kernels*.cpp): each instruction set's file is compiled for
# it and chosen at run time; FMA contraction stays off, so that they match the scalar path
# bit for bit. Elsewhere (another processor or compiler) the two files compile to nothing
# used and the engine keeps to the scalar path.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_definitions(clumpdem_core PRIVATE CLUMPDEM_VECTOR_KERNELS)
  set_source_files_properties(src/sphere_kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma;-ffp-contract=off")
  # No -mno-fma for clang: in LLVM, AVX-512F implies FMA, and -mno-fma after -mavx512f turns
  # AVX-512F off again. There -ffp-contract=off keeps the compiler from fusing, and -U__FMA__
  # keeps headers (Eigen's packet math) from choosing FMA intrinsics, as -mno-fma does for gcc.
  set_source_files_properties(src/sphere_kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mavx512vl;-mavx512dq;$<IF:$<CXX_COMPILER_ID:GNU>,-mno-fma,-U__FMA__>;-ffp-contract=off")
else()
  set_source_files_properties(src/sphere_kernels_avx2.cpp src/sphere_kernels_avx512.cpp PROPERTIES HEADER_FILE_ONLY ON)
endif()
# Calls between the engine's own functions may be inlined even in a shared object (-fPIC).
target_compile_options(clumpdem_core PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)
# OpenMP for World::threads (optional: without it the engine runs one thread).
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(clumpdem_core PUBLIC OpenMP::OpenMP_CXX)
  target_compile_definitions(clumpdem_core PRIVATE CLUMPDEM_OPENMP)
endif()
set(CLUMPDEM_WITH_OPENMP ${OpenMP_CXX_FOUND} CACHE INTERNAL "OpenMP found for the core")

install(TARGETS clumpdem_core EXPORT clumpdemTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
