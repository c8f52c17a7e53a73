# libFuzzer targets, one per reader (built with -DWAVAMR_FUZZ=ON and
# CMAKE_CXX_COMPILER=clang++-14; scripts/fuzz builds and runs them).
set(WAVAMR_FUZZ_TARGETS npy raw nrrd vti vtk_mesh wavelet_file wabbit png transfer_function)
add_custom_target(fuzz_all)
foreach(t ${WAVAMR_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE wavamr::io wavamr::io_vtk wavamr::render)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all fuzz_${t})
endforeach()
# The HDF5 targets set libhdf5's free-list limits (fuzz/fuzz_hdf5.h).
foreach(t wavelet_file wabbit)
  target_link_libraries(fuzz_${t} PRIVATE ${HDF5_C_LIBRARIES})
  target_include_directories(fuzz_${t} PRIVATE ${HDF5_C_INCLUDE_DIRS})
  target_compile_definitions(fuzz_${t} PRIVATE ${HDF5_C_DEFINITIONS})
endforeach()
set(WAVAMR_FUZZ_TARGETS ${WAVAMR_FUZZ_TARGETS} PARENT_SCOPE)
# Seeds that need wavamr's writers (*.wlt.h5, PNG); fuzz/make_seeds.py writes the rest.
add_executable(fuzz_seed_writer seed_writer.cpp)
target_link_libraries(fuzz_seed_writer PRIVATE wavamr::io wavamr::render)
add_dependencies(fuzz_all fuzz_seed_writer)
