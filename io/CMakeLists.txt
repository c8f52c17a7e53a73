# VTK, HDF5 and OpenVDB backends each live in their own source file (their
# headers are costly to compile).
wavamr_module(io wavamr::wavelet wavamr::amr ${HDF5_C_LIBRARIES} ZLIB::ZLIB ${VTK_LIBRARIES} OpenVDB::openvdb nlohmann_json::nlohmann_json)
target_include_directories(wavamr_io PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(wavamr_io PRIVATE ${HDF5_C_DEFINITIONS})
vtk_module_autoinit(TARGETS wavamr_io MODULES ${VTK_LIBRARIES})
