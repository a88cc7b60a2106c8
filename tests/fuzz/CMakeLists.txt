# Fuzz harnesses, one per reader, and voxel_template for the path behind the voxel reader
# (docs/robustness.md). Each is a LLVMFuzzerTestOneInput:
#   CLUMPDEM_FUZZ=ON (clang): linked with libFuzzer (-fsanitize=fuzzer; the whole build is
#     instrumented with ASan+UBSan, cmake/sanitizers.cmake), run by `make fuzz` (tools/fuzz.sh);
#   otherwise: linked with replay_main.cpp and registered with CTest, replaying the seed corpus
#     corpus/<reader>/ and every crash input ever found, regressions/<reader>/, so `make test`
#     (and `make sanitize`, instrumented) replays them.
# known_failures.txt lists regression inputs that still fail on the current readers: they are
# replayed by the test fuzz.<reader>.known_failures, which is DISABLED (CTest shows it as
# "Not Run (Disabled)") until the reader is fixed and the line removed.
set(CLUMPDEM_FUZZ_READERS stl obj voxels voxel_template)
if(CLUMPDEM_WITH_HDF5)
  list(APPEND CLUMPDEM_FUZZ_READERS template)
endif()
set(_known ${CMAKE_CURRENT_SOURCE_DIR}/known_failures.txt)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_known})
file(STRINGS ${_known} _known_lines REGEX "^[a-z_0-9]+/[^ #]+")

# The numeric kernels behind build_template (sphere placement, union integration, the quality
# report) keep libFuzzer's edge coverage but not its comparison tracing, which took 57 % of the
# time of a voxel-harness execution (perf); the readers and checks keep both.
if(CLUMPDEM_FUZZ)
  set(_numeric "")
  foreach(f template_builder union_mass placement_common placement_medial placement_surface)
    list(APPEND _numeric ${PROJECT_SOURCE_DIR}/core/src/templates/${f}.cpp)
  endforeach()
  set_source_files_properties(${_numeric} DIRECTORY ${PROJECT_SOURCE_DIR}/core
    PROPERTIES COMPILE_OPTIONS -fno-sanitize-coverage=trace-cmp)
endif()

# The known-failure inputs (paths under regressions/) whose lines in known_failures.txt start
# with the regular expression `prefix` (a reader's directory).
function(clumpdem_known_failures prefix out)
  set(files "")
  foreach(line ${_known_lines})
    string(REGEX MATCH "^${prefix}[^ #]+" entry "${line}")
    if(entry)
      list(APPEND files ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${entry})
    endif()
  endforeach()
  set(${out} "${files}" PARENT_SCOPE)
endfunction()

foreach(reader ${CLUMPDEM_FUZZ_READERS})
  set(target fuzz_${reader})
  if(CLUMPDEM_FUZZ)
    add_executable(${target} fuzz_${reader}.cpp)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} fuzz_${reader}.cpp replay_main.cpp)
  endif()
  target_link_libraries(${target} PRIVATE clumpdem::core)
  if(reader STREQUAL "template")
    target_link_libraries(${target} PRIVATE clumpdem::hdf5)
  endif()
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(NOT CLUMPDEM_FUZZ)
    set(dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${reader} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${reader})
    add_test(NAME fuzz.${reader}.replay COMMAND ${target} --reader=${reader} --skip=${_known} ${dirs})
    set_tests_properties(fuzz.${reader}.replay PROPERTIES TIMEOUT 300)
    clumpdem_known_failures("${reader}/" known_files)
    if(known_files)
      add_test(NAME fuzz.${reader}.known_failures COMMAND ${target} ${known_files})
      set_tests_properties(fuzz.${reader}.known_failures PROPERTIES DISABLED ON TIMEOUT 300)
    endif()
  endif()
endforeach()

# The Python readers' regression inputs (regressions/py_<reader>/), replayed by the fuzzer
# script itself (it loads clumpdem/io.py by path: no compiled module needed).
if(NOT CLUMPDEM_FUZZ AND Python_EXECUTABLE)
  file(GLOB _py_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/py_*)
  if(_py_dirs)
    add_test(NAME fuzz.python.replay
      COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_python_readers.py --skip ${_known} --replay ${_py_dirs})
    set_tests_properties(fuzz.python.replay PROPERTIES TIMEOUT 300)
    clumpdem_known_failures("py_[a-z0-9]+/" known_files)
    if(known_files)
      add_test(NAME fuzz.python.known_failures
        COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_python_readers.py --replay ${known_files})
      set_tests_properties(fuzz.python.known_failures PROPERTIES DISABLED ON TIMEOUT 300)
    endif()
  endif()
endif()
