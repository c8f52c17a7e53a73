# wavamr_module(NAME DEPS...): a library target wavamr_NAME with alias
# wavamr::NAME, built from NAME/src/*.cpp, public headers in NAME/include.
# Sources are globbed so that modules can grow file by file.
function(wavamr_module name)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  if(_srcs)
    add_library(wavamr_${name} ${_srcs})
    target_include_directories(wavamr_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(wavamr_${name} PUBLIC ${ARGN})
  else()  # headers only, for now
    add_library(wavamr_${name} INTERFACE)
    target_include_directories(wavamr_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(wavamr_${name} INTERFACE ${ARGN})
  endif()
  add_library(wavamr::${name} ALIAS wavamr_${name})
endfunction()
