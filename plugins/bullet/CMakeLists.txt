# Bullet plugin: the static library clumpdem::bullet (BulletBroadPhase, BulletMeshMidphase).
# Bullet is a private dependency: the public header names no Bullet type (pimpl), so users
# need neither Bullet's headers nor BT_USE_DOUBLE_PRECISION, only its libraries at link time.
# And clumpdem::bullet_coupling (BulletCoupling, two-way coupling with Bullet rigid bodies):
# its header names btDiscreteDynamicsWorld and btRigidBody, so Bullet is a public dependency
# there (BT_USE_DOUBLE_PRECISION, Bullet's include directories, BulletDynamics and the rest).

# Double-precision Bullet only: mixing it with the single-precision build breaks the ABI.
find_package(Bullet CONFIG REQUIRED CONFIGS BulletConfig-float64.cmake)
if(NOT BULLET_DEFINITIONS MATCHES "BT_USE_DOUBLE_PRECISION")
  message(FATAL_ERROR "clumpdem: Bullet's config does not define BT_USE_DOUBLE_PRECISION; "
                      "the double-precision build (BulletConfig-float64.cmake) is required")
endif()
separate_arguments(CLUMPDEM_BULLET_DEFINITIONS UNIX_COMMAND "${BULLET_DEFINITIONS}")

# Bullet's config gives BULLET_INCLUDE_DIRS and BULLET_LIBRARY_DIRS relative to BULLET_ROOT_DIR.
set(CLUMPDEM_BULLET_INCLUDE_DIRS "")
foreach(dir IN LISTS BULLET_INCLUDE_DIRS)
  if(IS_ABSOLUTE "${dir}")
    list(APPEND CLUMPDEM_BULLET_INCLUDE_DIRS "${dir}")
  else()
    list(APPEND CLUMPDEM_BULLET_INCLUDE_DIRS "${BULLET_ROOT_DIR}/${dir}")
  endif()
endforeach()
set(CLUMPDEM_BULLET_LIBRARY_DIRS "")
foreach(dir IN LISTS BULLET_LIBRARY_DIRS)
  if(IS_ABSOLUTE "${dir}")
    list(APPEND CLUMPDEM_BULLET_LIBRARY_DIRS "${dir}")
  else()
    list(APPEND CLUMPDEM_BULLET_LIBRARY_DIRS "${BULLET_ROOT_DIR}/${dir}")
  endif()
endforeach()

# Only the two libraries used, by full path (BULLET_LIBRARIES lists some that are not shipped).
# Full paths also keep the exported link interface free of targets the package would have
# to recreate: the installed clumpdemTargets.cmake names these same files.
find_library(CLUMPDEM_BULLET_COLLISION_LIBRARY NAMES BulletCollision-float64
  HINTS ${CLUMPDEM_BULLET_LIBRARY_DIRS} REQUIRED)
find_library(CLUMPDEM_BULLET_DYNAMICS_LIBRARY NAMES BulletDynamics-float64
  HINTS ${CLUMPDEM_BULLET_LIBRARY_DIRS} REQUIRED)
find_library(CLUMPDEM_BULLET_LINEARMATH_LIBRARY NAMES LinearMath-float64
  HINTS ${CLUMPDEM_BULLET_LIBRARY_DIRS} REQUIRED)

add_library(clumpdem_bullet STATIC src/bullet_broadphase.cpp src/bullet_mesh_midphase.cpp)
add_library(clumpdem::bullet ALIAS clumpdem_bullet)
set_target_properties(clumpdem_bullet PROPERTIES EXPORT_NAME bullet OUTPUT_NAME clumpdem_bullet)
target_include_directories(clumpdem_bullet PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# SYSTEM: Bullet's own headers are not held to this project's warning flags.
target_include_directories(clumpdem_bullet SYSTEM PRIVATE ${CLUMPDEM_BULLET_INCLUDE_DIRS})
target_compile_definitions(clumpdem_bullet PRIVATE ${CLUMPDEM_BULLET_DEFINITIONS})
target_compile_options(clumpdem_bullet PRIVATE -Wall -Wextra)
# BulletCollision before LinearMath, which it depends on.
target_link_libraries(clumpdem_bullet
  PUBLIC clumpdem::core
  PRIVATE ${CLUMPDEM_BULLET_COLLISION_LIBRARY} ${CLUMPDEM_BULLET_LINEARMATH_LIBRARY})

# The coupling: Bullet public (its users create Bullet's bodies and world themselves).
add_library(clumpdem_bullet_coupling STATIC src/bullet_coupling.cpp)
add_library(clumpdem::bullet_coupling ALIAS clumpdem_bullet_coupling)
set_target_properties(clumpdem_bullet_coupling PROPERTIES EXPORT_NAME bullet_coupling
  OUTPUT_NAME clumpdem_bullet_coupling)
target_include_directories(clumpdem_bullet_coupling PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(clumpdem_bullet_coupling SYSTEM PUBLIC ${CLUMPDEM_BULLET_INCLUDE_DIRS})
target_compile_definitions(clumpdem_bullet_coupling PUBLIC ${CLUMPDEM_BULLET_DEFINITIONS})
target_compile_options(clumpdem_bullet_coupling PRIVATE -Wall -Wextra)
# BulletDynamics before BulletCollision before LinearMath.
target_link_libraries(clumpdem_bullet_coupling
  PUBLIC clumpdem::bullet clumpdem::core ${CLUMPDEM_BULLET_DYNAMICS_LIBRARY} ${CLUMPDEM_BULLET_COLLISION_LIBRARY}
         ${CLUMPDEM_BULLET_LINEARMATH_LIBRARY})

install(TARGETS clumpdem_bullet clumpdem_bullet_coupling EXPORT clumpdemTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
