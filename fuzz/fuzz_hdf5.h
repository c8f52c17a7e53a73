#pragma once
// For the HDF5 targets (wavelet_file, wabbit): libFuzzer's initialisation hook
// raises libhdf5's free-list limits, so that the blocks one file open
// allocates and frees (the metadata cache, H5C_t, is over 512 KB) stay in
// HDF5's own free lists for the next input. With the default limits (64 KB a
// list) every open took a fresh mapping from ASan's allocator and page-faulted
// it in while clearing it: 45 % of a run's time was that memset, and a third
// more was the kernel's page faults (perf, docs/results.md "Hardening (issue
// 15, part D)"). What the readers do with the file is unchanged: the same
// code paths, the same coverage.
#include <hdf5.h>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    // Bytes: 64 MiB for each kind of free list (regular, array, block), 16 MiB a list.
    H5set_free_list_limits(64 << 20, 16 << 20, 64 << 20, 16 << 20, 64 << 20, 16 << 20);
    return 0;
}
