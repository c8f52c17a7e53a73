wavamr_module(wavelet wavamr::core)
