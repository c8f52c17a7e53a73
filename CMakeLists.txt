cmake_minimum_required(VERSION 3.20)
# C is enabled because FindHDF5 needs it.
project(wavamr VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WAVAMR_BUILD_TESTS "Build the GoogleTest suites" ON)
option(WAVAMR_BUILD_BENCHMARKS "Build the benchmarks in bench/" OFF)
option(WAVAMR_USE_CGAL "Build the CGAL Delaunay tetrahedralisation backend" ON)
# wavamr-mpi (MPI + parallel HDF5, docs/mpi.md): AUTO builds it when both are
# found, ON requires them, OFF never builds it. The serial build is unchanged.
set(WAVAMR_WITH_MPI AUTO CACHE STRING "Build wavamr-mpi: AUTO, ON or OFF")
option(WAVAMR_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang; ASan+UBSan on every module, tests too)" OFF)
# ThreadSanitizer on every module (scripts/sanitize tsan; clang). Not with WAVAMR_FUZZ.
option(WAVAMR_TSAN "Build with ThreadSanitizer (needs clang)" OFF)

add_compile_options(-Wall -Wextra)
if(WAVAMR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WAVAMR_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  # Coverage instrumentation for libFuzzer in our own code; sanitizer reports abort.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  # The test executables are built in the same folder by scripts/sanitize asan
  # (the sanitized libraries are shared with the fuzz targets).
  set(WAVAMR_BUILD_BENCHMARKS OFF)
elseif(WAVAMR_TSAN)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WAVAMR_TSAN needs clang (configure with -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
  set(WAVAMR_BUILD_BENCHMARKS OFF)
endif()

# TBB through its own config first: OpenVDB's folder holds a FindTBB module
# that would define the same targets again when VTK asks for TBB's config.
find_package(TBB CONFIG REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel IOXML IOLegacy IOImage FiltersCore FiltersGeneral)
# OpenVDB ships only a Find module, in its own cmake folder.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/WavamrModule.cmake)
find_package(OpenVDB REQUIRED)
if(WAVAMR_USE_CGAL)
  find_package(CGAL REQUIRED)
endif()

# Modules in dependency order: wavelet -> amr -> tetra -> io -> render -> pipeline -> converter.
foreach(module wavelet samples amr tetra io render pipeline converter)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

set(WAVAMR_HAVE_MPI OFF)
if(NOT WAVAMR_WITH_MPI STREQUAL "OFF")
  find_package(MPI COMPONENTS CXX)
  find_package(PkgConfig)
  if(PkgConfig_FOUND)
    pkg_check_modules(WAVAMR_HDF5_MPI IMPORTED_TARGET hdf5-openmpi)
  endif()
  if(MPI_FOUND AND WAVAMR_HDF5_MPI_FOUND)
    set(WAVAMR_HAVE_MPI ON)
    add_subdirectory(mpi)
  elseif(WAVAMR_WITH_MPI STREQUAL "ON")
    message(FATAL_ERROR "WAVAMR_WITH_MPI=ON needs MPI (Debian: mpi-default-dev) and the parallel HDF5 (libhdf5-openmpi-dev)")
  else()
    message(STATUS "wavamr-mpi not built: MPI or the parallel HDF5 (hdf5-openmpi) not found")
  endif()
endif()

if(WAVAMR_FUZZ)
  add_subdirectory(fuzz)
endif()
if(WAVAMR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(WAVAMR_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
