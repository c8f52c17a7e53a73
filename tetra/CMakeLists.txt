# Tetrahedral meshes of the AMR leaves: the conforming (crack-free) split,
# the CGAL Delaunay backend and the mesh checks (conformity, quality).
wavamr_module(tetra wavamr::amr)
# The CGAL backend lives in its own file outside src/ (CGAL headers cost ~8 s
# per translation unit); without it buildDelaunayMesh() throws.
if(WAVAMR_USE_CGAL)
  target_sources(wavamr_tetra PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cgal/delaunay_cgal.cpp)
  target_compile_definitions(wavamr_tetra PRIVATE WAVAMR_HAVE_CGAL=1)
  target_link_libraries(wavamr_tetra PRIVATE CGAL::CGAL)
endif()
