wavamr_add_test(test_converter wavamr::io wavamr::io_vtk wavamr::io_vdb wavamr::pipeline wavamr::amr)
add_dependencies(test_converter wavamr)
# wavamr report end to end: formats, renderers, stability sections, target
# PSNR, failing children, and the page in headless Chromium.
add_test(NAME interop_report
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/interop/report_check.py $<TARGET_FILE:wavamr> ${CMAKE_CURRENT_BINARY_DIR}/interop_report)
# Label no_asan (both report tests): report.py runs each measured command under
# an address-space limit (RLIMIT_AS), which a sanitized wavamr cannot start
# under (ASan reserves terabytes of shadow address space); scripts/sanitize asan
# leaves them out and says so.
set_tests_properties(interop_report PROPERTIES TIMEOUT 600 LABELS no_asan)
# wavamr report on a *.wlt.h5 and a WABBIT file (reference: the decoded field),
# with --region/--max-level, and the refusal of a reference over the memory limit.
add_test(NAME interop_report_field
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/interop/report_field_check.py $<TARGET_FILE:wavamr> ${CMAKE_CURRENT_BINARY_DIR}/interop_report_field)
set_tests_properties(interop_report_field PROPERTIES TIMEOUT 300 LABELS no_asan)
# wavamr-mpi under mpirun (-np 1, 2, 3) against the serial conversion; a corrupt
# input exits 2 on every rank; one HDF5 per process (ldd). Skipped, visibly,
# only where the MPI converter is not built (WAVAMR_WITH_MPI, docs/mpi.md).
if(WAVAMR_HAVE_MPI)
  add_test(NAME mpi_convert
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/interop/mpi_check.py $<TARGET_FILE:wavamr> $<TARGET_FILE:wavamr-mpi> ${CMAKE_CURRENT_BINARY_DIR}/mpi_convert)
  set_tests_properties(mpi_convert PROPERTIES TIMEOUT 600)
else()
  add_test(NAME mpi_convert COMMAND sh -c "echo 'mpi_convert: SKIPPED: wavamr-mpi is not built (MPI or the parallel HDF5 missing; see docs/mpi.md)'; exit 77")
  set_tests_properties(mpi_convert PROPERTIES SKIP_RETURN_CODE 77)
endif()
