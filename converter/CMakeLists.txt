file(GLOB _cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(wavamr ${_cli_srcs})
target_link_libraries(wavamr PRIVATE wavamr::wavelet wavamr::io wavamr::samples wavamr::huge_pages CLI11::CLI11 nlohmann_json::nlohmann_json)
foreach(m amr tetra render pipeline)
  if(TARGET wavamr_${m})
    target_link_libraries(wavamr PRIVATE wavamr::${m})
  endif()
endforeach()
# The report's interpreter (numpy, matplotlib, VTK: Debian's) and, for a binary
# run from its build tree, the source tree's scripts; an installed binary finds
# BIN/../share/wavamr/scripts first (cmd_report.cpp, scriptsDir).
set(WAVAMR_PYTHON /usr/bin/python3 CACHE FILEPATH "Python that runs the report (numpy, matplotlib, VTK); WAVAMR_PYTHON in the environment overrides it")
target_compile_definitions(wavamr PRIVATE WAVAMR_SOURCE_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts" WAVAMR_PYTHON="${WAVAMR_PYTHON}")
install(TARGETS wavamr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
