# io and the tool are test-only dependencies: the samples library itself
# depends on the wavelet core alone.
wavamr_add_test(test_samples wavamr::samples wavamr::io)
add_dependencies(test_samples wavamr)
