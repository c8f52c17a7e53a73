# The reference ray caster: cameras, transfer functions, field samplers
# (uniform volume, direct wavelet summation, AMR leaves), images and image
# metrics. It needs no file format library but libpng (its PNG reader and
# writer); the atomic output comes from core.
wavamr_module(render wavamr::wavelet wavamr::amr)
target_link_libraries(wavamr_render PRIVATE PNG::PNG nlohmann_json::nlohmann_json)
# The samplers' inner functions call each other across the shared library's
# exported symbols (BUILD_SHARED_LIBS=ON); without this flag every such call
# goes through the PLT and none is inlined.
target_compile_options(wavamr_render PRIVATE -fno-semantic-interposition)
