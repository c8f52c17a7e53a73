wavamr_add_test(test_tetra wavamr::tetra wavamr::io wavamr::io_vtk ${VTK_LIBRARIES})
add_dependencies(test_tetra wavamr)
target_compile_definitions(test_tetra PRIVATE WAVAMR_EXPECT_CGAL=$<BOOL:${WAVAMR_USE_CGAL}>)
