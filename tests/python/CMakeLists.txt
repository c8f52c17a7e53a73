# tests/python/test_*.py: unittest scripts run by the module's interpreter
# (Debian's /usr/bin/python3, with python3-vtk9, h5py and yt) against the build
# tree's package. A missing module is a failure, not a skip.
file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(t ${_tests})
  get_filename_component(_name ${t} NAME_WE)
  add_test(NAME python_${_name} COMMAND ${Python3_EXECUTABLE} ${t})
  set_tests_properties(python_${_name} PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;WAVAMR_BINARY=$<TARGET_FILE:wavamr>;WAVAMR_SOURCE_DIR=${PROJECT_SOURCE_DIR};WAVAMR_SHARED_DATA=${WAVAMR_SHARED_DATA};PYTHONDONTWRITEBYTECODE=1")
endforeach()
