# The base every module builds on, with no I/O library: errors (error.h), the
# deterministic parallel loops and the progress/interrupt check (parallel.h,
# TBB), and atomic output files (atomic_file.h: temporary, rename, cleanup on
# signals) that every writer, the PNG one included, uses; memory as the kernel
# sees it (process_memory.h: RSS, peak, available, byte sizes).
wavamr_module(core TBB::tbb)

# wavamr::huge_pages: the global operator new/delete that put blocks of 8 MiB
# and more on transparent huge pages (huge_pages/huge_pages.cpp says why: the
# measured speed of convert depends on it). An object library, so that a
# program linking it gets the replacement (a static library's object would be
# dropped, nothing references it); the wavamr executable links it.
add_library(wavamr_huge_pages OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/huge_pages/huge_pages.cpp)
set_target_properties(wavamr_huge_pages PROPERTIES EXPORT_NAME huge_pages)
add_library(wavamr::huge_pages ALIAS wavamr_huge_pages)
install(TARGETS wavamr_huge_pages EXPORT wavamrTargets OBJECTS DESTINATION ${CMAKE_INSTALL_LIBDIR}/wavamr)
