# File formats. No public header of io includes VTK, HDF5, OpenVDB or zstd,
# so they are linked PRIVATE: a consumer of wavamr::io compiles against
# wavamr's headers only (with a static build, the libraries still come on its
# link line, found by wavamrConfig.cmake). VTK, HDF5 and OpenVDB backends each
# live in their own source file (their headers are costly to compile).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
# LZ4 and LZMA decode the blocks of compressed .vti files (our own reader, io/src/vti_reader.cpp).
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(LZMA REQUIRED IMPORTED_TARGET liblzma)
wavamr_module(io wavamr::wavelet wavamr::amr)
target_link_libraries(wavamr_io PRIVATE ${HDF5_C_LIBRARIES} ZLIB::ZLIB ${VTK_LIBRARIES} OpenVDB::openvdb nlohmann_json::nlohmann_json
  # zstd codes the details of wavelet files version 2 and 3.
  PkgConfig::ZSTD PkgConfig::LZ4 PkgConfig::LZMA)
target_include_directories(wavamr_io PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(wavamr_io PRIVATE ${HDF5_C_DEFINITIONS})
vtk_module_autoinit(TARGETS wavamr_io MODULES ${VTK_LIBRARIES})
