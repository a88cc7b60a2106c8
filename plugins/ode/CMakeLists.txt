# ODE broadphase plugin: the static library clumpdem::ode (OdeBroadPhase).
# ODE is a private dependency: the public header names no ODE type (pimpl), so users need
# neither ODE's headers nor its precision flags, only its library at link time.

# Debian's libode-dev ships a pkg-config file (ode.pc); its build is double precision.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CLUMPDEM_ODE REQUIRED ode)

# The library by full path, so the exported link interface names a file, not a target the
# installed package would have to recreate (as the Bullet plugin does).
find_library(CLUMPDEM_ODE_LIBRARY NAMES ode HINTS ${CLUMPDEM_ODE_LIBRARY_DIRS} REQUIRED)

add_library(clumpdem_ode STATIC src/ode_broadphase.cpp)
add_library(clumpdem::ode ALIAS clumpdem_ode)
set_target_properties(clumpdem_ode PROPERTIES EXPORT_NAME ode OUTPUT_NAME clumpdem_ode)
target_include_directories(clumpdem_ode PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# SYSTEM: ODE's own headers are not held to this project's warning flags.
target_include_directories(clumpdem_ode SYSTEM PRIVATE ${CLUMPDEM_ODE_INCLUDE_DIRS})
# ODE's flags (none on Debian; dSINGLE/dDOUBLE where a build sets one), checked in the source.
target_compile_options(clumpdem_ode PRIVATE ${CLUMPDEM_ODE_CFLAGS_OTHER} -Wall -Wextra)
target_link_libraries(clumpdem_ode
  PUBLIC clumpdem::core
  PRIVATE ${CLUMPDEM_ODE_LIBRARY})

install(TARGETS clumpdem_ode EXPORT clumpdemTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
