# A consumer of the wavelet core alone: find_package(wavamr COMPONENTS wavelet)
# must need neither VTK, OpenVDB, HDF5 nor CGAL (package_test.sh checks the
# executable's NEEDED libraries).
cmake_minimum_required(VERSION 3.20)
project(wavamr_core_consumer CXX)
find_package(wavamr 0.1 REQUIRED COMPONENTS wavelet)
add_executable(core_consumer core_consumer.cpp)
target_link_libraries(core_consumer PRIVATE wavamr::wavelet)
