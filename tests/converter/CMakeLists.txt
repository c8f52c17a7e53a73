wavamr_add_test(test_converter wavamr::io wavamr::pipeline wavamr::amr)
add_dependencies(test_converter wavamr)
# wavamr report end to end: formats, renderers, stability sections, target
# PSNR, failing children, and the page in headless Chromium.
add_test(NAME interop_report
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/interop/report_check.py $<TARGET_FILE:wavamr> ${CMAKE_CURRENT_BINARY_DIR}/interop_report)
set_tests_properties(interop_report PROPERTIES TIMEOUT 600)
