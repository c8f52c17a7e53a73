# Consumers of parts of the package: the wavelet core alone (COMPONENTS
# wavelet) must load neither an I/O library nor VTK, OpenVDB, HDF5, CGAL or
# libpng; the file formats without VTK and OpenVDB (COMPONENTS io) load HDF5
# but neither VTK nor OpenVDB (package_test.sh checks both with ldd).
cmake_minimum_required(VERSION 3.20)
project(wavamr_part_consumers CXX)
find_package(wavamr 0.1 REQUIRED COMPONENTS wavelet io)
add_executable(core_consumer core_consumer.cpp)
target_link_libraries(core_consumer PRIVATE wavamr::wavelet)
add_executable(io_consumer io_consumer.cpp)
target_link_libraries(io_consumer PRIVATE wavamr::io)
