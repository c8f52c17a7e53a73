add_library(wavamr_wavelet
  src/grid.cpp
  src/transform.cpp
  src/threshold.cpp
  src/field.cpp
  src/basis.cpp
  src/evaluate.cpp)
add_library(wavamr::wavelet ALIAS wavamr_wavelet)
target_include_directories(wavamr_wavelet PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wavamr_wavelet PUBLIC TBB::tbb)
