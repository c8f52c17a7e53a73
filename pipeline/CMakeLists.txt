wavamr_module(pipeline wavamr::io wavamr::amr wavamr::wavelet nlohmann_json::nlohmann_json)
# The mesh cell kinds of convertField (conforming, delaunay): no public header needs tetra/.
target_link_libraries(wavamr_pipeline PRIVATE wavamr::tetra wavamr::io_vtk wavamr::io_vdb)
