wavamr_add_test(test_tetra wavamr::tetra wavamr::io ${VTK_LIBRARIES})
add_dependencies(test_tetra wavamr)
