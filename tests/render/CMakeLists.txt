wavamr_add_test(test_render wavamr::render wavamr::io ZLIB::ZLIB)  # zlib: the PNG tests check CRCs
# The CLI tests need the executable. The shared wavamr_add_test passes its
# environment as a list that gtest_discover_tests splits (only the first
# variable arrives), so the path is also compiled in.
target_compile_definitions(test_render PRIVATE WAVAMR_BINARY_PATH="${WAVAMR_TOOL_PATH}")
if(NOT WAVAMR_TSAN)  # the ThreadSanitizer build runs test_render without the tool (tests/CMakeLists.txt)
  add_dependencies(test_render wavamr)
endif()

# Interop checks against independent implementations in Debian's Python
# (numpy/scipy for the image metrics, VTK for the camera).
if(EXISTS /usr/bin/python3)
  add_test(NAME render_interop_metrics_numpy
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop_metrics.py $<TARGET_FILE:wavamr>)
  find_program(WAVAMR_XVFB_RUN xvfb-run)
  if(WAVAMR_XVFB_RUN)
    # xvfb-run -a starts its search for a free display at -n: start it at a
    # number drawn from the shell's pid, so that concurrent runs on a shared
    # machine do not race for the same display.
    add_test(NAME render_interop_vtk_camera
             COMMAND sh -c "exec ${WAVAMR_XVFB_RUN} -a -n $(( $$ % 5000 + 200 )) /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop_vtk_camera.py $<TARGET_FILE:wavamr>")
    # VTK's unstructured-grid mappers with wavamr's camera and transfer function.
    add_test(NAME render_interop_vtk_mappers
             COMMAND sh -c "exec ${WAVAMR_XVFB_RUN} -a -n $(( $$ % 5000 + 200 )) /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop_vtk_mappers.py $<TARGET_FILE:wavamr>")
  endif()
endif()
