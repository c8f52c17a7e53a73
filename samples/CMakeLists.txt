wavamr_module(samples wavamr::wavelet)
