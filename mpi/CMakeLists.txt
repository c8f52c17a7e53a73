# wavamr-mpi: the MPI converter, its own executable (docs/mpi.md). It links the
# parallel HDF5 (libhdf5_openmpi) and no VTK: Debian's VTK links the serial
# HDF5 and both export the same symbols, so one process must never load both.
# The HDF5 parts of io it needs are compiled again against the parallel HDF5
# into wavamr_io_h5mpi; wavelet and amr hold no HDF5.
set(_io ${PROJECT_SOURCE_DIR}/io/src)
add_library(wavamr_io_h5mpi STATIC
  ${_io}/hdf5_util.cpp ${_io}/wabbit.cpp ${_io}/wabbit_tree.cpp ${_io}/vtkhdf_writer.cpp ${_io}/vtu_piece.cpp ${_io}/vtk_compression.cpp ${_io}/input_checks.cpp
  ${_io}/chombo_writer.cpp ${_io}/wabbit_export.cpp ${_io}/decoded_grid.cpp
  ${_io}/wavelet_file.cpp ${_io}/detail_code.cpp ${_io}/error_bound.cpp)
target_include_directories(wavamr_io_h5mpi PUBLIC ${PROJECT_SOURCE_DIR}/io/include)
pkg_check_modules(WAVAMR_MPI_ZSTD REQUIRED IMPORTED_TARGET libzstd)  # wavelet files' detail codes
target_link_libraries(wavamr_io_h5mpi PRIVATE PkgConfig::WAVAMR_MPI_ZSTD ZLIB::ZLIB)  # zlib: CRC-32 of the v3 segments
target_link_libraries(wavamr_io_h5mpi PUBLIC wavamr::amr wavamr::wavelet wavamr::core PkgConfig::WAVAMR_HDF5_MPI MPI::MPI_CXX)

add_executable(wavamr-mpi src/main.cpp)
target_link_libraries(wavamr-mpi PRIVATE wavamr_io_h5mpi wavamr::tetra CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
