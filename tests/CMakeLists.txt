include(GoogleTest)
# One GoogleTest executable per module (STYLE.md 8): tests/<module>/*.cpp.
# The shared sample data (/work/shared/data beside the checkout); tests that
# need it skip when it is missing.
set(_shared ${PROJECT_SOURCE_DIR}/../shared/data)
if(NOT EXISTS ${_shared} AND EXISTS ${PROJECT_SOURCE_DIR}/../../shared/data)
  set(_shared ${PROJECT_SOURCE_DIR}/../../shared/data)  # a worktree one level deeper
endif()
set(WAVAMR_SHARED_DATA ${_shared} CACHE PATH "Folder of the shared sample data")
function(wavamr_add_test name)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_executable(${name} ${_srcs})
  target_link_libraries(${name} PRIVATE GTest::gtest_main ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  # The same three values as compile definitions: gtest_discover_tests passes
  # only the first variable of a multi-variable ENVIRONMENT property through
  # (CMake 3.25), so tests fall back to these when a variable is unset.
  target_compile_definitions(${name} PRIVATE
    WAVAMR_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    WAVAMR_TEST_BINARY="$<TARGET_FILE:wavamr>"
    WAVAMR_TEST_SHARED_DATA="${WAVAMR_SHARED_DATA}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    PROPERTIES ENVIRONMENT "WAVAMR_SOURCE_DIR=${PROJECT_SOURCE_DIR};WAVAMR_BINARY=$<TARGET_FILE:wavamr>;WAVAMR_SHARED_DATA=${WAVAMR_SHARED_DATA}")
endfunction()
foreach(module wavelet samples amr tetra io render converter)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
