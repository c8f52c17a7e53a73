include(GoogleTest)
# One GoogleTest executable per module (STYLE.md 8): tests/<module>/*.cpp.
# The shared sample data (/work/shared/data beside the checkout); tests that
# need it skip when it is missing.
set(_shared ${PROJECT_SOURCE_DIR}/../shared/data)
if(NOT EXISTS ${_shared} AND EXISTS ${PROJECT_SOURCE_DIR}/../../shared/data)
  set(_shared ${PROJECT_SOURCE_DIR}/../../shared/data)  # a worktree one level deeper
endif()
set(WAVAMR_SHARED_DATA ${_shared} CACHE PATH "Folder of the shared sample data")
# The tool's path: $<TARGET_FILE:wavamr> makes every test depend on the tool;
# the ThreadSanitizer build (scripts/sanitize tsan) builds only the threaded
# modules' tests, without the tool, so it names the path instead.
if(WAVAMR_TSAN)
  set(WAVAMR_TOOL_PATH ${PROJECT_BINARY_DIR}/converter/wavamr)
else()
  set(WAVAMR_TOOL_PATH $<TARGET_FILE:wavamr>)
endif()
function(wavamr_add_test name)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_executable(${name} ${_srcs})
  target_link_libraries(${name} PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  # The same three values as compile definitions: gtest_discover_tests passes
  # only the first variable of a multi-variable ENVIRONMENT property through
  # (CMake 3.25), so tests fall back to these when a variable is unset.
  target_compile_definitions(${name} PRIVATE
    WAVAMR_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    WAVAMR_TEST_BINARY="${WAVAMR_TOOL_PATH}"
    WAVAMR_TEST_SHARED_DATA="${WAVAMR_SHARED_DATA}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    PROPERTIES ENVIRONMENT "WAVAMR_SOURCE_DIR=${PROJECT_SOURCE_DIR};WAVAMR_BINARY=${WAVAMR_TOOL_PATH};WAVAMR_SHARED_DATA=${WAVAMR_SHARED_DATA}")
endfunction()
foreach(module wavelet samples amr tetra io render converter)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
# The Python module's tests (tests/python/*.py under the module's interpreter).
if(TARGET wavamr_python)
  add_subdirectory(python)
endif()

# The fuzz targets (fuzz/, scripts/fuzz) as one ctest, label "fuzz": builds
# them with clang-14 in fuzz-build/ (ASan+UBSan), replays the corpus and runs
# each target 20 s. The sanitizer runs (scripts/sanitize), label "sanitize":
# sanitize_asan builds the GoogleTest executables and the wavamr tool in the
# same ASan+UBSan folder as the fuzz targets (one configuration,
# scripts/sanitizer-config.sh; the two share the sanitized libraries, so they
# hold one lock and run one after the other) and runs the whole suite there
# (not these tests themselves; the no_asan tests and the Python module's are
# left out and named in its output); sanitize_tsan builds the modules with
# threaded code with ThreadSanitizer in tsan-build/ and runs their unit tests.
# Registered where clang++-14 is installed, not inside a sanitized build; the
# two sanitizer runs only with -DWAVAMR_SANITIZE_TESTS=ON until both pass
# (docs/results.md "Hardening (issue 15, part D)": TSan reports left in
# test_amr and test_render, the ASan suite not yet rerun with the suppressions);
# `ctest -LE 'fuzz|sanitize'` leaves all three out. COST starts them first
# under ctest -j: they are the longest tests (docs/reliability.md
# "Sanitizers and fuzzing in CI").
option(WAVAMR_SANITIZE_TESTS "Register the ctests sanitize_asan and sanitize_tsan (clang-14 builds of the suite)" OFF)
find_program(WAVAMR_CLANGXX14 clang++-14)
if(WAVAMR_CLANGXX14 AND NOT WAVAMR_FUZZ AND NOT WAVAMR_TSAN)
  add_test(NAME fuzz_readers COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz)
  set_tests_properties(fuzz_readers PROPERTIES LABELS fuzz TIMEOUT 3600 RESOURCE_LOCK wavamr_fuzz_build COST 1000
    ENVIRONMENT "WAVAMR_FUZZ_SECONDS=20;WAVAMR_FUZZ_BUILD=${PROJECT_BINARY_DIR}/fuzz-build;WAVAMR_SHARED_DATA=${WAVAMR_SHARED_DATA}")
endif()
if(WAVAMR_CLANGXX14 AND WAVAMR_SANITIZE_TESTS AND NOT WAVAMR_FUZZ AND NOT WAVAMR_TSAN)
  add_test(NAME sanitize_asan COMMAND ${PROJECT_SOURCE_DIR}/scripts/sanitize asan)
  set_tests_properties(sanitize_asan PROPERTIES LABELS sanitize TIMEOUT 3600 RESOURCE_LOCK wavamr_fuzz_build COST 900
    ENVIRONMENT "WAVAMR_SANITIZE_BUILD=${PROJECT_BINARY_DIR}/fuzz-build;WAVAMR_SHARED_DATA=${WAVAMR_SHARED_DATA}")
  add_test(NAME sanitize_tsan COMMAND ${PROJECT_SOURCE_DIR}/scripts/sanitize tsan)
  set_tests_properties(sanitize_tsan PROPERTIES LABELS sanitize TIMEOUT 3600 COST 1100
    ENVIRONMENT "WAVAMR_SANITIZE_BUILD=${PROJECT_BINARY_DIR}/tsan-build;WAVAMR_SHARED_DATA=${WAVAMR_SHARED_DATA}")
endif()

# The installed CMake package (docs/library.md): install, relocate, build the
# README's C++ quick start and a core-only consumer against it.
add_test(NAME package_install
  COMMAND ${PROJECT_SOURCE_DIR}/tests/package/package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/package_test)
# Label no_asan: in the sanitizer folder it would build and install the
# consumers again with clang (minutes); it checks packaging, not behaviour.
set_tests_properties(package_install PROPERTIES TIMEOUT 900 LABELS no_asan)
# The build without VTK, OpenVDB and CGAL (docs/library.md, "Build options"):
# a second configure and build of the executable, then the same bytes as this
# build where no left-out library is needed, and clear refusals where one is.
# Label no_asan as package_install (a third build, of packaging).
add_test(NAME minimal_build
  COMMAND ${PROJECT_SOURCE_DIR}/tests/package/minimal_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/minimal_test)
set_tests_properties(minimal_build PROPERTIES TIMEOUT 1500 LABELS no_asan)

# The API reference builds without a warning (docs/library.md). Debian's
# doxygen is in scripts/packages.txt, so CI always runs it.
if(WAVAMR_DOXYGEN)
  add_test(NAME api_reference COMMAND ${WAVAMR_DOXYGEN} ${WAVAMR_DOC_DIR}/Doxyfile WORKING_DIRECTORY ${WAVAMR_DOC_DIR})
else()
  add_test(NAME api_reference COMMAND sh -c "echo 'doxygen not found: install it (scripts/packages.txt)'; exit 1")
endif()
# Label no_asan: doxygen over the headers, no wavamr code runs.
set_tests_properties(api_reference PROPERTIES LABELS no_asan)
