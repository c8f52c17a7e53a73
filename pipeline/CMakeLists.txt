# render: the scene of `wavamr render` and wavamr.render (render_scene.h).
wavamr_module(pipeline wavamr::io wavamr::amr wavamr::wavelet wavamr::render nlohmann_json::nlohmann_json)
# The mesh cell kinds of convertField (conforming, delaunay): no public header needs tetra/.
target_link_libraries(wavamr_pipeline PRIVATE wavamr::tetra)
# The formats whose library was left out are refused at run time (convert.cpp,
# buildFeatures()); WAVAMR_HAVE_VTK / WAVAMR_HAVE_OPENVDB say which.
if(WAVAMR_WITH_VTK)
  target_link_libraries(wavamr_pipeline PRIVATE wavamr::io_vtk)
endif()
if(WAVAMR_WITH_OPENVDB)
  target_link_libraries(wavamr_pipeline PRIVATE wavamr::io_vdb)
endif()
target_compile_definitions(wavamr_pipeline PRIVATE WAVAMR_HAVE_VTK=$<BOOL:${WAVAMR_WITH_VTK}> WAVAMR_HAVE_OPENVDB=$<BOOL:${WAVAMR_WITH_OPENVDB}>
  WAVAMR_HAVE_CGAL=$<BOOL:${WAVAMR_USE_CGAL}>)
