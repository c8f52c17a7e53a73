wavamr_module(amr wavamr::wavelet)
