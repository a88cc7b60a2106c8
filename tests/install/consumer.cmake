# Installs the build tree into a scratch prefix and builds examples/cpp against it as an
# outside project (find_package(clumpdem)), then runs its two examples. Variables: BUILD_DIR, SOURCE_DIR, WORK_DIR;
# CXX_COMPILER and SANITIZER_FLAGS (space-separated, may be empty): the consumer is built as the tree was,
# so that an instrumented (make sanitize) installation links.
file(REMOVE_RECURSE "${WORK_DIR}")
function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGV}\n${out}\n${err}")
  endif()
  message("${out}")
endfunction()
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/cpp" -B "${WORK_DIR}/build"
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
    "-DCMAKE_CXX_FLAGS=${SANITIZER_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${SANITIZER_FLAGS}")
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run("${WORK_DIR}/build/bounce" "${WORK_DIR}/bounce.h5")
if(NOT EXISTS "${WORK_DIR}/bounce.h5")
  message(FATAL_ERROR "the example wrote no HDF5 file")
endif()
# The Bullet coupling example (clumpdem::bullet_coupling), its short run: the wheel must have
# rolled forward.
execute_process(COMMAND "${WORK_DIR}/build/bullet_coupling" --short RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "bullet_coupling --short failed (${rc}):\n${err}")
endif()
if(NOT out MATCHES "t = 0\\.200 s  x = \\+0\\.0(0[1-9]|[1-9][0-9])[0-9]* m")
  message(FATAL_ERROR "bullet_coupling --short: the wheel did not roll forward")
endif()
