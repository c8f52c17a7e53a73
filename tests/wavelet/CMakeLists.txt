wavamr_add_test(test_wavelet test_grid.cpp test_transform.cpp test_threshold.cpp test_evaluate.cpp)
target_link_libraries(test_wavelet PRIVATE wavamr::wavelet)
