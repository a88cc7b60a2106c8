# Instrumented builds (docs/robustness.md), for the whole build tree, tests and Python
# modules included:
#   CLUMPDEM_SANITIZE=address,undefined  ASan + UBSan, every UBSan finding fatal (make sanitize)
#   CLUMPDEM_SANITIZE=thread             ThreadSanitizer (clang, with libomp + Archer)
#   CLUMPDEM_FUZZ=ON                     clang only: libFuzzer coverage + ASan + UBSan, the
#                                        harnesses in tests/fuzz linked with -fsanitize=fuzzer
# CLUMPDEM_SANITIZER_FLAGS holds the flags, for the install-consumer test's outside build.
set(CLUMPDEM_SANITIZE "" CACHE STRING "Sanitizers for the whole build (-fsanitize=...): empty, address,undefined or thread")
option(CLUMPDEM_FUZZ "Build the fuzz harnesses of tests/fuzz for libFuzzer (clang)" OFF)
set(CLUMPDEM_SANITIZER_FLAGS "")
if(CLUMPDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CLUMPDEM_FUZZ needs clang (libFuzzer): CXX=clang++-14 CC=clang-14")
  endif()
  if(CLUMPDEM_SANITIZE)
    message(FATAL_ERROR "CLUMPDEM_FUZZ brings its own sanitizers; leave CLUMPDEM_SANITIZE empty")
  endif()
  set(CLUMPDEM_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g1)
  add_compile_options(-fsanitize=fuzzer-no-link ${CLUMPDEM_SANITIZER_FLAGS})
  add_link_options(${CLUMPDEM_SANITIZER_FLAGS})
elseif(CLUMPDEM_SANITIZE)
  set(CLUMPDEM_SANITIZER_FLAGS -fsanitize=${CLUMPDEM_SANITIZE} -fno-omit-frame-pointer -g1)
  if(CLUMPDEM_SANITIZE MATCHES "undefined")
    list(APPEND CLUMPDEM_SANITIZER_FLAGS -fno-sanitize-recover=undefined)
  endif()
  add_compile_options(${CLUMPDEM_SANITIZER_FLAGS})
  add_link_options(${CLUMPDEM_SANITIZER_FLAGS})
endif()
