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

add_compile_options(-Wall -Wextra)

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

if(WAVAMR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(WAVAMR_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
