wavamr_module(wavelet TBB::tbb)
