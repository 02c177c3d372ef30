cmake_minimum_required(VERSION 3.25)
project(granimpact VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Granular impact toolkit: DEM reference impacts, Poncelet drag laws, calibration, prediction")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GI_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(GI_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GI_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(GI_BUILD_PYTHON "Build the Python module granimpact (pybind11; docs/python.md)" ON)

# The libraries are linked into the Python module too, a shared object: position-independent
# code (Debian's GCC makes every executable PIE anyway), without semantic interposition, so that
# calls inside a library still inline as they do in an executable.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options($<$<COMPILE_LANG_AND_ID:CXX,GNU>:-fno-semantic-interposition>)

# Warnings for our own targets only (never for the system headers we include).
add_library(gi_warnings INTERFACE)
# -Wno-restrict: GCC 12 reports false positives on std::string concatenation at -O2
# (GCC bug 105329, fixed in GCC 13); Debian 12 ships GCC 12.
target_compile_options(gi_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict> $<$<BOOL:${GI_WERROR}>:-Werror>)

# Every dependency is a Debian package found through its CMake config; nothing is downloaded.
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense sunnonlinsolfixedpoint)
find_package(Eigen3 3.3 REQUIRED CONFIG)
find_package(NLopt REQUIRED CONFIG)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(CLI11 2.1 REQUIRED CONFIG)
find_package(tomlplusplus 3 REQUIRED CONFIG)
find_package(fmt 9 REQUIRED CONFIG)
if(GI_BUILD_PYTHON)
  # Debian's interpreter, whose numpy the module's tests use (not a python3 earlier on the PATH).
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 REQUIRED CONFIG)
endif()

# Each library exposes its own headers only: its folder is linked into build/include/TARGET/
# under its path, and that is the include root the library's users get, so that an include
# across an edge the layering forbids (docs/architecture.md) fails to compile.
function(gi_expose_headers target folder)
  set(root ${PROJECT_BINARY_DIR}/include/${target})
  get_filename_component(parent ${root}/${folder} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${root}/${folder} SYMBOLIC)
  target_include_directories(${target} PUBLIC ${root})
endfunction()
configure_file(src/version.hpp.in ${PROJECT_BINARY_DIR}/include/version/generated/version.hpp @ONLY)

add_subdirectory(models)
add_subdirectory(fitting)
add_subdirectory(dem)
add_subdirectory(src)

if(GI_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED CONFIG)
  add_subdirectory(tests)
endif()
if(GI_BUILD_BENCH)
  add_subdirectory(bench)
endif()
