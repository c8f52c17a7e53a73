wavamr_add_test(test_amr wavamr::amr wavamr::io ${VTK_LIBRARIES})
# Interop: VTK's own Python readers open what `wavamr convert` writes.
if(EXISTS /usr/bin/python3)
  add_test(NAME interop_vtk
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/interop/test_vtk.py
            --wavamr $<TARGET_FILE:wavamr> --workdir ${CMAKE_CURRENT_BINARY_DIR}/interop_vtk)
  set_tests_properties(interop_vtk PROPERTIES TIMEOUT 300)
endif()
