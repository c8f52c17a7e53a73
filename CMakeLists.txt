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
# Shared libraries are what every figure in docs/results.md was measured with
# (FindOpenVDB used to force it; now the option decides, default ON).
option(BUILD_SHARED_LIBS "Build the wavamr libraries as shared libraries" ON)
include(GNUInstallDirs)
# Installed binaries and libraries find the libraries beside them, wherever the prefix is moved.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
option(WAVAMR_BUILD_BENCHMARKS "Build the benchmarks in bench/" OFF)
option(WAVAMR_USE_CGAL "Build the CGAL Delaunay tetrahedralisation backend" ON)
# The parts that need VTK or OpenVDB (docs/library.md, "Build options"). OFF
# leaves out wavamr::io_vtk (.vtu/.vtk output, the field's .htg, the mesh
# reader of `check`) or wavamr::io_vdb (.vdb); the command line then refuses
# those formats with a message that names the option. The test suite uses
# both as oracles, so it is built only when both are ON.
option(WAVAMR_WITH_VTK "Build the VTK parts (wavamr::io_vtk)" ON)
option(WAVAMR_WITH_OPENVDB "Build the OpenVDB parts (wavamr::io_vdb)" ON)
if(WAVAMR_BUILD_TESTS AND NOT (WAVAMR_WITH_VTK AND WAVAMR_WITH_OPENVDB))
  message(STATUS "Tests not built: they check the files with VTK and OpenVDB (WAVAMR_WITH_VTK and WAVAMR_WITH_OPENVDB are not both ON)")
  set(WAVAMR_BUILD_TESTS OFF)
endif()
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
  # Alignment reports are recoverable only so that scripts/ubsan.supp can name
  # the one in oneTBB's header (UBSan cannot suppress an unrecoverable check);
  # UBSAN_OPTIONS=halt_on_error=1 (scripts/sanitize, scripts/fuzz) still ends
  # the process at any other.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all -fsanitize-recover=alignment
    -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
  # The test executables are built in the same folder by scripts/sanitize asan
  # (the sanitized libraries are shared with the fuzz targets).
  set(WAVAMR_BUILD_BENCHMARKS OFF)
elseif(WAVAMR_TSAN)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WAVAMR_TSAN needs clang (configure with -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -gline-tables-only)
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
set(WAVAMR_VTK_COMPONENTS CommonCore CommonDataModel IOXML IOLegacy IOImage FiltersCore FiltersGeneral)
if(WAVAMR_WITH_VTK)
  find_package(VTK 9.1 REQUIRED COMPONENTS ${WAVAMR_VTK_COMPONENTS})
endif()
string(REPLACE ";" " " WAVAMR_VTK_COMPONENTS "${WAVAMR_VTK_COMPONENTS}")
# OpenVDB ships only a Find module, in its own cmake folder under the library
# directory (Debian: lib/<multiarch>/cmake/OpenVDB); searched on the usual
# prefixes (CMAKE_PREFIX_PATH, /usr, /usr/local), or given as WAVAMR_OPENVDB_MODULE_DIR.
if(WAVAMR_WITH_OPENVDB)
  find_path(WAVAMR_OPENVDB_MODULE_DIR FindOpenVDB.cmake
    PATH_SUFFIXES ${CMAKE_INSTALL_LIBDIR}/cmake/OpenVDB lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB lib/cmake/OpenVDB lib64/cmake/OpenVDB
    DOC "Folder of OpenVDB's FindOpenVDB.cmake")
  if(NOT WAVAMR_OPENVDB_MODULE_DIR)
    message(FATAL_ERROR "OpenVDB's FindOpenVDB.cmake not found (Debian: libopenvdb-dev); set WAVAMR_OPENVDB_MODULE_DIR")
  endif()
  list(APPEND CMAKE_MODULE_PATH ${WAVAMR_OPENVDB_MODULE_DIR})
  # FindOpenVDB sets BUILD_SHARED_LIBS ON in the caller's scope: keep ours.
  set(_wavamr_shared_libs ${BUILD_SHARED_LIBS})
  find_package(OpenVDB REQUIRED)
  set(BUILD_SHARED_LIBS ${_wavamr_shared_libs})
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/WavamrModule.cmake)
if(WAVAMR_USE_CGAL)
  find_package(CGAL REQUIRED)
endif()

# Modules in dependency order: core -> wavelet -> amr -> tetra -> io -> render -> pipeline -> converter.
foreach(module core wavelet samples amr tetra io render pipeline converter)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
# The Python module (python/, docs/python.md): AUTO builds it when pybind11 and the Python 3 headers are found.
set(WAVAMR_WITH_PYTHON AUTO CACHE STRING "Build the Python module: AUTO, ON or OFF")
if(NOT WAVAMR_WITH_PYTHON STREQUAL "OFF")
  add_subdirectory(python)
endif()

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
  if(NOT WAVAMR_WITH_VTK)
    message(FATAL_ERROR "WAVAMR_FUZZ needs WAVAMR_WITH_VTK (the mesh reader's target)")
  endif()
  add_subdirectory(fuzz)
endif()

# The installed package (docs/library.md): headers, the static (or, with
# BUILD_SHARED_LIBS, shared) libraries, the wavamr executable, the report's
# scripts under share/wavamr, and wavamrConfig.cmake with the targets
# wavamr::core, wavelet, samples, amr, tetra, io, render, pipeline.
include(CMakePackageConfigHelpers)
# The components this build has (io_vtk and io_vdb only with their library).
set(WAVAMR_PIPELINE_PARTS "")
if(WAVAMR_WITH_VTK)
  list(APPEND WAVAMR_PIPELINE_PARTS io_vtk)
endif()
if(WAVAMR_WITH_OPENVDB)
  list(APPEND WAVAMR_PIPELINE_PARTS io_vdb)
endif()
set(WAVAMR_BUILT_COMPONENTS core wavelet samples amr tetra io ${WAVAMR_PIPELINE_PARTS} render pipeline huge_pages)
string(REPLACE ";" " " WAVAMR_BUILT_COMPONENTS "${WAVAMR_BUILT_COMPONENTS}")
string(REPLACE ";" " " WAVAMR_PIPELINE_PARTS "${WAVAMR_PIPELINE_PARTS}")
set(WAVAMR_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/wavamr)
install(EXPORT wavamrTargets NAMESPACE wavamr:: DESTINATION ${WAVAMR_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/wavamrConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/wavamrConfig.cmake INSTALL_DESTINATION ${WAVAMR_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/wavamrConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/wavamrConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/wavamrConfigVersion.cmake
  DESTINATION ${WAVAMR_CMAKE_DIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/scripts/report DESTINATION ${CMAKE_INSTALL_DATADIR}/wavamr/scripts
  PATTERN __pycache__ EXCLUDE PATTERN "*.pyc" EXCLUDE)
# API reference from the public headers (Doxygen, Debian's doxygen): target
# `doc` writes build/doc/html; the ctest api_reference builds it and fails on
# any warning (WARN_AS_ERROR).
find_program(WAVAMR_DOXYGEN doxygen)
if(WAVAMR_DOXYGEN)
  set(WAVAMR_DOC_DIR ${CMAKE_CURRENT_BINARY_DIR}/doc)
  set(WAVAMR_DOC_INPUT "")
  set(WAVAMR_DOC_INCLUDE_STRIP "")
  foreach(m core wavelet samples amr tetra io render pipeline)
    string(APPEND WAVAMR_DOC_INPUT " ${CMAKE_CURRENT_SOURCE_DIR}/${m}/include")
    string(APPEND WAVAMR_DOC_INCLUDE_STRIP " ${CMAKE_CURRENT_SOURCE_DIR}/${m}/include")
  endforeach()
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/docs/api/Doxyfile.in ${WAVAMR_DOC_DIR}/Doxyfile @ONLY)
  add_custom_target(doc COMMAND ${WAVAMR_DOXYGEN} ${WAVAMR_DOC_DIR}/Doxyfile
    WORKING_DIRECTORY ${WAVAMR_DOC_DIR} COMMENT "API reference in ${WAVAMR_DOC_DIR}/html")
endif()

if(WAVAMR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(WAVAMR_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
