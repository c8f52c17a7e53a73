# File formats, in three targets so that a program takes only the libraries it
# needs (docs/library.md). No public header of io includes a header of VTK,
# HDF5, OpenVDB, zstd, LZ4 or LZMA, so they are linked PRIVATE.
#  - wavamr::io (src/): every reader (volumes, *.wlt.h5, WABBIT, the .vtu/.vtk
#    mesh reader of `check`: our own, no VTK), the wavelet file, Chombo HDF5,
#    VTKHDF, .pvtu pieces, WABBIT HyperTreeGrid: HDF5,
#    zlib, zstd, LZ4, LZMA; no VTK, no OpenVDB.
#  - wavamr::io_vtk (vtk/): the .vtu/.vtk writer, the field HyperTreeGrid
#    writer: VTK.
#  - wavamr::io_vdb (vdb/): the OpenVDB writers and exports: OpenVDB.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
# LZ4 and LZMA decode the blocks of compressed .vti and .vtu files (our own readers, io/src/vtk_xml.cpp).
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(LZMA REQUIRED IMPORTED_TARGET liblzma)
wavamr_module(io wavamr::wavelet wavamr::amr)
target_link_libraries(wavamr_io PRIVATE ${HDF5_C_LIBRARIES} ZLIB::ZLIB nlohmann_json::nlohmann_json
  # zstd codes the details of wavelet files version 2 and 3.
  PkgConfig::ZSTD PkgConfig::LZ4 PkgConfig::LZMA)
target_include_directories(wavamr_io PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(wavamr_io PRIVATE ${HDF5_C_DEFINITIONS})

# Each part only where its library is wanted (WAVAMR_WITH_VTK, WAVAMR_WITH_OPENVDB).
if(WAVAMR_WITH_VTK)
  wavamr_module_part(io_vtk vtk wavamr::io)
  # zlib: vtk_writer.cpp calls it (lld refuses the link without it)
  target_link_libraries(wavamr_io_vtk PRIVATE ${VTK_LIBRARIES} nlohmann_json::nlohmann_json ZLIB::ZLIB)
  vtk_module_autoinit(TARGETS wavamr_io_vtk MODULES ${VTK_LIBRARIES})
endif()
if(WAVAMR_WITH_OPENVDB)
  wavamr_module_part(io_vdb vdb wavamr::io)
  target_link_libraries(wavamr_io_vdb PRIVATE OpenVDB::openvdb)
endif()
