# UNSHAKE_FUZZ=ON: every object under AddressSanitizer and UndefinedBehaviorSanitizer, with
# libFuzzer's coverage instrumentation (fuzzer-no-link), so the readers' code guides the fuzzer.
# Any UB report aborts (-fno-sanitize-recover), which both libFuzzer and ctest see as a failure.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "UNSHAKE_FUZZ needs clang: configure a separate build folder with "
                      "CC=clang CXX=clang++ (make fuzz does)")
endif()
set(UNSHAKE_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined
                     -fno-omit-frame-pointer)
add_compile_options(${UNSHAKE_SANITIZE} -fsanitize=fuzzer-no-link)
add_link_options(${UNSHAKE_SANITIZE})
