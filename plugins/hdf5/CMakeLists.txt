# HDF5 trajectory writer plugin: clumpdem::hdf5 (static library, HDF5 C API).
# FindHDF5 (CMake >= 3.19) defines the imported target hdf5::hdf5 for the C component; the
# installed package config re-runs find_dependency(HDF5 COMPONENTS C), so the exported
# $<LINK_ONLY:hdf5::hdf5> of this static library resolves in an installed consumer too.
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT TARGET hdf5::hdf5)
  message(FATAL_ERROR "FindHDF5 did not define hdf5::hdf5 (CMake >= 3.19 is needed)")
endif()

add_library(clumpdem_hdf5 STATIC src/hdf5_writer.cpp src/template_file.cpp)
add_library(clumpdem::hdf5 ALIAS clumpdem_hdf5)
set_target_properties(clumpdem_hdf5 PROPERTIES EXPORT_NAME hdf5 OUTPUT_NAME clumpdem_hdf5)
target_include_directories(clumpdem_hdf5 PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# No HDF5 type appears in the public header: HDF5 is a private (link-only) dependency.
target_link_libraries(clumpdem_hdf5 PUBLIC clumpdem::core PRIVATE hdf5::hdf5)
target_compile_options(clumpdem_hdf5 PRIVATE -Wall -Wextra)

install(TARGETS clumpdem_hdf5 EXPORT clumpdemTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
