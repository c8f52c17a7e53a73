wavamr_add_test(test_wavelet wavamr::wavelet)
