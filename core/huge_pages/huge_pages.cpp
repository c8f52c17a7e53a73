// Large allocations go on transparent huge pages: linked into the wavamr
// executable, and into any program that links wavamr::huge_pages (an object
// library: it replaces the global operator new / delete of that program).
//
// Why: on the virtual machines wavamr is benchmarked on, a 4 KiB page fault
// costs about 10 us (the hypervisor handles it), so first touching the few
// hundred MB that encode, decode and the mesh allocate took seconds: convert of
// a 256^3 field spent 70% of its time in page faults and the memset of fresh
// vectors (perf). Transparent huge pages are in "madvise" mode there, so
// blocks of 8 MiB and more are aligned to 2 MiB and madvise(MADV_HUGEPAGE)d:
// 512 times fewer faults (convert 256^3 at eps 1e-2: 7.1 s -> 2.0 s with lz4).
// Same effect as GLIBC_TUNABLES=glibc.malloc.hugetlb=1, without the variable.
// Everything is still malloc'd memory released with free(), so every
// operator delete variant stays compatible.
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kHugeFrom = 4 * kHugePage;

void* allocate(std::size_t n) {
    if (n == 0) n = 1;
    for (;;) {
        void* p = nullptr;
        if (n >= kHugeFrom) {
            if (posix_memalign(&p, kHugePage, n) != 0) p = nullptr;
            if (p) madvise(p, n / kHugePage * kHugePage, MADV_HUGEPAGE);  // advice only: failure is harmless
        } else {
            p = std::malloc(n);
        }
        if (p) return p;
        std::new_handler h = std::get_new_handler();
        if (!h) throw std::bad_alloc();
        h();
    }
}

}  // namespace

void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
