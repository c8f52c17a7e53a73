wavamr_add_test(test_render wavamr::render wavamr::io)
target_compile_definitions(test_render PRIVATE WAVAMR_RENDER_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# Interop checks against independent implementations in Debian's Python
# (numpy/scipy for the image metrics, VTK for the camera).
if(EXISTS /usr/bin/python3)
  add_test(NAME render_interop_metrics_numpy
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop_metrics.py $<TARGET_FILE:wavamr>)
  find_program(WAVAMR_XVFB_RUN xvfb-run)
  if(WAVAMR_XVFB_RUN)
    add_test(NAME render_interop_vtk_camera
             COMMAND ${WAVAMR_XVFB_RUN} -a /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop_vtk_camera.py $<TARGET_FILE:wavamr>)
  endif()
endif()
