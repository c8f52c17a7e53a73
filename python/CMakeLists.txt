# The Python module wavamr (docs/python.md): pybind11 bindings over the
# libraries (src/), the pure-Python package beside it (wavamr/: to_yt, the
# VTK/ParaView reader). Built for the interpreter Python3_EXECUTABLE, by
# default Debian's /usr/bin/python3 (the one with python3-vtk9, h5py and yt).
# WAVAMR_WITH_PYTHON: AUTO builds it when that interpreter's headers
# (python3-dev) and pybind11 (pybind11-dev) are found, ON requires them.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  if(WAVAMR_WITH_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "WAVAMR_WITH_PYTHON=ON needs Python 3 with its headers (Debian: python3-dev) and pybind11 (pybind11-dev)")
  endif()
  message(STATUS "Python module not built: Python 3 headers or pybind11 not found")
  return()
endif()

# The package in the build tree: PYTHONPATH=<build>/python imports it.
set(WAVAMR_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/wavamr)
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no LTO or strip (the static libraries are large; linking them with LTO costs minutes).
pybind11_add_module(wavamr_python MODULE NO_EXTRAS ${_srcs})
set_target_properties(wavamr_python PROPERTIES
  OUTPUT_NAME _wavamr
  LIBRARY_OUTPUT_DIRECTORY ${WAVAMR_PYTHON_PACKAGE_DIR}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# wavamr::huge_pages: the executable's allocator (blocks of 8 MiB and more on
# transparent huge pages; docs/library.md). It replaces operator new for the
# wavamr libraries the module loads (they resolve it in the module's scope
# first); it hands out malloc'd memory released by free(), so memory that
# another extension's libstdc++ allocates or frees stays compatible.
target_link_libraries(wavamr_python PRIVATE wavamr::pipeline wavamr::render wavamr::io wavamr::amr wavamr::wavelet
                      wavamr::huge_pages nlohmann_json::nlohmann_json)

file(GLOB _py RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wavamr/*.py)
set(_copied)
foreach(f ${_py})
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${PROJECT_BINARY_DIR}/python/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  list(APPEND _copied ${PROJECT_BINARY_DIR}/python/${f})
endforeach()
add_custom_target(wavamr_python_files ALL DEPENDS ${_copied})
add_dependencies(wavamr_python wavamr_python_files)

# Installed into the interpreter's own package folder for the prefix
# (Debian: /usr -> lib/python3/dist-packages, /usr/local -> lib/python3.X/dist-packages),
# relative to CMAKE_INSTALL_PREFIX; WAVAMR_PYTHON_INSTALL_DIR overrides it.
execute_process(COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/site_dir.py ${CMAKE_INSTALL_PREFIX}
                OUTPUT_VARIABLE _site OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0 OR _site STREQUAL "")
  set(_site lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
if(NOT WAVAMR_PYTHON_INSTALL_DIR)
  set(WAVAMR_PYTHON_INSTALL_DIR ${_site})
endif()
# Where the libraries are shared, the installed module finds them beside the prefix's lib folder.
include(GNUInstallDirs)
file(RELATIVE_PATH _rpath ${CMAKE_INSTALL_PREFIX}/${WAVAMR_PYTHON_INSTALL_DIR}/wavamr ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR})
set_target_properties(wavamr_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_rpath}")
install(TARGETS wavamr_python LIBRARY DESTINATION ${WAVAMR_PYTHON_INSTALL_DIR}/wavamr COMPONENT python)
foreach(f ${_py})
  install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/${f} DESTINATION ${WAVAMR_PYTHON_INSTALL_DIR}/wavamr COMPONENT python)
endforeach()
message(STATUS "Python module: ${Python3_EXECUTABLE} (${Python3_VERSION}), installs into <prefix>/${WAVAMR_PYTHON_INSTALL_DIR}")
