wavamr_add_test(test_converter wavamr::io wavamr::pipeline wavamr::amr)
add_dependencies(test_converter wavamr)
# wavamr report end to end: formats, renderers, stability sections, target
# PSNR, failing children, and the page in headless Chromium.
add_test(NAME interop_report
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/interop/report_check.py $<TARGET_FILE:wavamr> ${CMAKE_CURRENT_BINARY_DIR}/interop_report)
set_tests_properties(interop_report PROPERTIES TIMEOUT 600)
# wavamr report on a *.wlt.h5 and a WABBIT file (reference: the decoded field),
# with --region/--max-level, and the refusal of a reference over the memory limit.
add_test(NAME interop_report_field
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/interop/report_field_check.py $<TARGET_FILE:wavamr> ${CMAKE_CURRENT_BINARY_DIR}/interop_report_field)
set_tests_properties(interop_report_field PROPERTIES TIMEOUT 300)
