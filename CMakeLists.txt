cmake_minimum_required(VERSION 3.25)
project(unshake VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static stage libraries also go into the Python module (a shared object).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Off: the x86-64 baseline, so the binaries, the installed package and the Python module run on
# any x86-64 machine; on: this machine's CPU only (what it buys: docs/benchmarks.md).
option(UNSHAKE_NATIVE "Tune for this machine's CPU (-march=native)" OFF)
option(UNSHAKE_BUILD_TESTS "Build the tests" ON)
option(UNSHAKE_BUILD_BENCH "Build the benchmarks" ON)
option(UNSHAKE_BUILD_PYTHON "Build the Python module when pybind11 is found" ON)
# On: libFuzzer targets for every file reader (fuzz/, docs/reliability.md), with the reader
# stages and their unit tests under ASan + UBSan. Needs clang; builds nothing else.
option(UNSHAKE_FUZZ "Build the fuzz targets and the reader stages under ASan/UBSan (clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-deprecated-enum-enum-conversion)
if(UNSHAKE_FUZZ)
  include(cmake/unshakeFuzz.cmake)
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  # Complex products without C99's Inf/NaN recovery: the spectra's loops vectorize (finite
  # values give the same bits; 0.25 MP photo 3-4% faster, docs/benchmarks.md).
  add_compile_options(-O3 -fcx-limited-range)
  if(UNSHAKE_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()

find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs videoio video features2d
             calib3d objdetect optflow ml photo)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3F REQUIRED IMPORTED_TARGET fftw3f)
find_library(FFTW3F_OMP_LIBRARY NAMES fftw3f_omp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(TIFF REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)

if(UNSHAKE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Where tests find ../shared/data; UNSHAKE_DATA in the environment overrides it.
set(UNSHAKE_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data")

# unshake_add_stage(NAME DEPS ...): one static library per stage from the folder's *.cc,
# and one test binary from its *_test.cc.
function(unshake_add_stage name)
  cmake_parse_arguments(ARG "" "" "DEPS;TEST_DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
  list(FILTER srcs EXCLUDE REGEX "_test\\.cc$")
  if(srcs)
    add_library(unshake_${name} STATIC ${srcs})
    target_include_directories(unshake_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                                      $<INSTALL_INTERFACE:include>)
    target_link_libraries(unshake_${name} PUBLIC ${ARG_DEPS})
  else()  # a stage with no code yet
    add_library(unshake_${name} INTERFACE)
    target_include_directories(unshake_${name} INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                                         $<INSTALL_INTERFACE:include>)
    target_link_libraries(unshake_${name} INTERFACE ${ARG_DEPS})
  endif()
  if(UNSHAKE_BUILD_TESTS)
    file(GLOB tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc")
    if(tests)
      add_executable(unshake_${name}_test ${tests})
      target_link_libraries(unshake_${name}_test PRIVATE unshake_${name} unshake_testing ${ARG_TEST_DEPS}
                            GTest::gtest_main)
      gtest_discover_tests(unshake_${name}_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                           PROPERTIES ENVIRONMENT "UNSHAKE_DATA_DEFAULT=${UNSHAKE_DATA_DIR}")
    endif()
  endif()
endfunction()

add_subdirectory(src/unshake)
if(UNSHAKE_FUZZ)
  add_subdirectory(fuzz)
  return()  # the reader stages only: no install, Python module, end-to-end tests or benchmarks
endif()
include(cmake/unshakeInstall.cmake)  # cmake --install: find_package(unshake), unshake.pc
if(UNSHAKE_BUILD_PYTHON)
  add_subdirectory(python)  # import unshake
endif()
if(UNSHAKE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(UNSHAKE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
