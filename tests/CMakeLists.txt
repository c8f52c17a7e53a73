include(GoogleTest)
# One GoogleTest executable per module (STYLE.md 8): tests/<module>/*.cpp.
function(wavamr_add_test name)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_executable(${name} ${_srcs})
  target_link_libraries(${name} PRIVATE GTest::gtest_main ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    PROPERTIES ENVIRONMENT "WAVAMR_SOURCE_DIR=${PROJECT_SOURCE_DIR};WAVAMR_BINARY=$<TARGET_FILE:wavamr>;WAVAMR_SHARED_DATA=${PROJECT_SOURCE_DIR}/../shared/data")
endfunction()
foreach(module wavelet samples amr tetra io render converter)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
