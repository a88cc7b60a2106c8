# The compiled modules of the package clumpdem. pybind11 comes from PyPI (the venv's python -m pybind11).
#
#   _core    the engine (clumpdem::core, OpenMP) and its own broadphases ("grid", "brute_force")
#   _bullet  the Bullet broadphases          } imported by _core on first use, so that
#   _ode     the ODE broadphases             } `import clumpdem` maps none of Bullet, ODE,
#   _hdf5    HDF5 writer and template files  } HDF5 (and HDF5's libcurl, libcrypto, ...)
#   libclumpdem_core.so  the core, once for all of them (see below)
find_package(Python 3.8 COMPONENTS Interpreter Development.Module REQUIRED)
if(NOT pybind11_DIR)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
    OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _pb_rc)
  if(NOT _pb_rc EQUAL 0)
    message(FATAL_ERROR "pybind11 not found for ${Python_EXECUTABLE}: pip install pybind11 (make does this in .venv)")
  endif()
endif()
find_package(pybind11 CONFIG REQUIRED)

if(NOT CLUMPDEM_WITH_BULLET OR NOT CLUMPDEM_WITH_HDF5)
  message(FATAL_ERROR "the Python module needs CLUMPDEM_WITH_BULLET and CLUMPDEM_WITH_HDF5")
endif()

# One copy of the core, shared by the four modules. The core has process-wide state that
# must exist once: the counters behind Material ids and Template ids (Template.load in _hdf5
# makes a material and a template; with a static core linked into each module, their ids
# would come from _hdf5's own counters and collide with those made in _core). So the core's
# objects (PIC already: CMAKE_POSITION_INDEPENDENT_CODE) are linked once more, as the shared
# library libclumpdem_core.so beside the modules, which find it through RPATH $ORIGIN. The
# C++ side (tests, benchmark drivers, the installed CMake package) keeps the static
# clumpdem::core.
add_library(clumpdem_core_shared SHARED $<TARGET_OBJECTS:clumpdem_core>)
set_target_properties(clumpdem_core_shared PROPERTIES OUTPUT_NAME clumpdem_core)
# clumpdem::core's usage requirements, which the objects alone do not carry.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
target_include_directories(clumpdem_core_shared PUBLIC $<TARGET_PROPERTY:clumpdem_core,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(clumpdem_core_shared PUBLIC Eigen3::Eigen)
if(CLUMPDEM_WITH_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  target_link_libraries(clumpdem_core_shared PUBLIC OpenMP::OpenMP_CXX)
endif()

pybind11_add_module(_core src/module.cpp src/walls.cpp)
target_link_libraries(_core PRIVATE clumpdem_core_shared)
set(_modules _core)

# A plugin module: its binding source plus the plugin library's objects (not the static
# plugin library itself, whose link interface would bring the static core in again), linked
# to the shared core and to the plugin's own libraries (as plugins/<name>/CMakeLists.txt links them).
function(clumpdem_plugin_module module source plugin)
  pybind11_add_module(${module} ${source} $<TARGET_OBJECTS:${plugin}>)
  target_include_directories(${module} PRIVATE $<TARGET_PROPERTY:${plugin},INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(${module} PRIVATE clumpdem_core_shared ${ARGN})
endfunction()

clumpdem_plugin_module(_bullet src/bullet_module.cpp clumpdem_bullet
  ${CLUMPDEM_BULLET_COLLISION_LIBRARY} ${CLUMPDEM_BULLET_LINEARMATH_LIBRARY})
list(APPEND _modules _bullet)
find_package(HDF5 REQUIRED COMPONENTS C)
clumpdem_plugin_module(_hdf5 src/hdf5_module.cpp clumpdem_hdf5 hdf5::hdf5)
list(APPEND _modules _hdf5)
# ODE's spaces as broadphases "ode" and "ode_sap" when the plugin is built.
if(CLUMPDEM_WITH_ODE)
  clumpdem_plugin_module(_ode src/ode_module.cpp clumpdem_ode ${CLUMPDEM_ODE_LIBRARY})
  list(APPEND _modules _ode)
  target_compile_definitions(_core PRIVATE CLUMPDEM_HAVE_ODE)
endif()

# Every module finds libclumpdem_core.so in its own directory.
set_target_properties(${_modules} PROPERTIES INSTALL_RPATH "$ORIGIN" BUILD_RPATH "$ORIGIN")

if(SKBUILD)
  # Wheel build (scikit-build-core): the modules and the shared core go into the package.
  install(TARGETS ${_modules} clumpdem_core_shared LIBRARY DESTINATION clumpdem COMPONENT python)
else()
  # Development build: the modules land beside the package sources, which .venv sees via a .pth file.
  # An instrumented build (make sanitize) puts them elsewhere, beside a copy of the sources.
  set(CLUMPDEM_PYTHON_OUTPUT_DIR "${CMAKE_CURRENT_SOURCE_DIR}/clumpdem" CACHE PATH
      "Where the development build puts the compiled modules (a directory named clumpdem)")
  set_target_properties(${_modules} clumpdem_core_shared PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY "${CLUMPDEM_PYTHON_OUTPUT_DIR}")
endif()
