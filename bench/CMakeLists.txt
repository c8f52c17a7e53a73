# Benchmarks (WAVAMR_BUILD_BENCHMARKS=ON): stage timings printed as JSON; the
# scripts beside them record results with the machine and command in results/.
add_executable(bench_wavelet wavelet/bench_wavelet.cpp)
target_link_libraries(bench_wavelet PRIVATE wavamr::wavelet wavamr::io nlohmann_json::nlohmann_json)
# The AMR pipeline's stages; linked with the executable's huge-page allocator
# so that it measures what `wavamr convert` does.
add_executable(bench_amr convert/bench_amr.cpp)
target_link_libraries(bench_amr PRIVATE wavamr::huge_pages wavamr::amr wavamr::io nlohmann_json::nlohmann_json)
if(TARGET wavamr_tetra)
  add_executable(bench_tetra tetra/bench_tetra.cpp)
  target_link_libraries(bench_tetra PRIVATE wavamr::tetra wavamr::io nlohmann_json::nlohmann_json)
endif()
