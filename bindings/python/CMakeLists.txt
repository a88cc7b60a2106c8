# The compiled module clumpdem._core. pybind11 comes from PyPI (the venv's python -m pybind11).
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

pybind11_add_module(_core src/module.cpp)
target_link_libraries(_core PRIVATE clumpdem::core clumpdem::bullet clumpdem::hdf5)
# ODE's spaces as broadphases "ode" and "ode_sap" when the plugin is built.
if(CLUMPDEM_WITH_ODE)
  target_link_libraries(_core PRIVATE clumpdem::ode)
  target_compile_definitions(_core PRIVATE CLUMPDEM_HAVE_ODE)
endif()

if(SKBUILD)
  # Wheel build (scikit-build-core): the module goes into the package.
  install(TARGETS _core LIBRARY DESTINATION clumpdem COMPONENT python)
else()
  # Development build: the module lands beside the package sources, which .venv sees via a .pth file.
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/clumpdem")
endif()
