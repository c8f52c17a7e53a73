include(GNUInstallDirs)

# _wavamr_export(NAME): the alias wavamr::NAME of target wavamr_NAME, its export
# name and library name, and its installation into the package's wavamrTargets.
function(_wavamr_export name)
  set_target_properties(wavamr_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME wavamr_${name})
  add_library(wavamr::${name} ALIAS wavamr_${name})
  install(TARGETS wavamr_${name} EXPORT wavamrTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# wavamr_module(NAME DEPS...): a library target wavamr_NAME with alias
# wavamr::NAME, built from NAME/src/*.cpp, public headers in NAME/include.
# Sources are globbed so that modules can grow file by file.
#
# DEPS are the libraries the module's public headers need (PUBLIC); add the
# ones only its sources use with target_link_libraries(wavamr_NAME PRIVATE ...).
# The target is exported as wavamr::NAME (EXPORT_NAME NAME) into the
# package's wavamrTargets.cmake, and its headers are installed under include/.
function(wavamr_module name)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  set(_inc $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(_srcs)
    add_library(wavamr_${name} ${_srcs})
    target_include_directories(wavamr_${name} PUBLIC ${_inc})
    target_link_libraries(wavamr_${name} PUBLIC ${ARGN})
  else()  # headers only, for now
    add_library(wavamr_${name} INTERFACE)
    target_include_directories(wavamr_${name} INTERFACE ${_inc})
    target_link_libraries(wavamr_${name} INTERFACE ${ARGN})
  endif()
  _wavamr_export(${name})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# wavamr_module_part(NAME FOLDER PUBLIC_DEPS...): a library target wavamr_NAME
# (alias and export name wavamr::NAME) from FOLDER/*.cpp of the current module,
# sharing the module's public headers (include/) and private ones (src/): a
# part of a module that needs a library the rest does not (io_vtk, io_vdb).
function(wavamr_module_part name folder)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  add_library(wavamr_${name} ${_srcs})
  target_include_directories(wavamr_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(wavamr_${name} PUBLIC ${ARGN})
  _wavamr_export(${name})
endfunction()
