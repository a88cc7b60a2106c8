# The template factory (core/src/templates/) does not depend on the World: no file there
# includes the World, a broadphase, the contact law (contact*, pair_law, a contact/ folder),
# the sphere tree, writers or the World's kernels. Checked at configure time (core/CMakeLists.txt
# includes this file and calls the function) and by the test Templates.IndependentOfWorld, which
# runs this file as a script,
#   cmake -DTEMPLATES_DIR=<core/src/templates> -P templates_independent.cmake,
# so that an include added later fails ctest even where CMake does not configure again.
# Direct includes only: the factory's public headers are shared with the World's
# (mesh.hpp takes Aabb from broadphase.hpp).
function(clumpdem_check_templates_independent dir)
  file(GLOB_RECURSE files "${dir}/*.cpp" "${dir}/*.hpp")
  if(NOT files)
    message(FATAL_ERROR "template factory: no sources in ${dir}")
  endif()
  set(bad "")
  foreach(f IN LISTS files)
    file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include")
    foreach(line IN LISTS lines)
      if(line MATCHES "[<\"/][A-Za-z0-9_]*(world|broadphase|contact|pair_law|sphere_kernels|sphere_tree|writer)[A-Za-z0-9_]*(\\.h|/)")
        file(RELATIVE_PATH rel "${dir}" "${f}")
        string(APPEND bad "\n  ${rel}: ${line}")
      endif()
    endforeach()
  endforeach()
  if(bad)
    message(FATAL_ERROR "the template factory (${dir}) must not depend on the World; "
                        "remove these includes:${bad}")
  endif()
endfunction()

if(CMAKE_SCRIPT_MODE_FILE)
  if(NOT TEMPLATES_DIR)
    message(FATAL_ERROR "usage: cmake -DTEMPLATES_DIR=<core/src/templates> -P ${CMAKE_CURRENT_LIST_FILE}")
  endif()
  clumpdem_check_templates_independent("${TEMPLATES_DIR}")
  message(STATUS "template factory independent of the World: ${TEMPLATES_DIR}")
endif()
