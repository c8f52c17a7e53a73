# The reference ray caster: cameras, transfer functions, field samplers
# (uniform volume, direct wavelet summation), images and image metrics.
# io gives the atomic output used by the PNG writer.
wavamr_module(render wavamr::wavelet wavamr::io PNG::PNG nlohmann_json::nlohmann_json)
# The samplers' inner functions call each other across the shared library's
# exported symbols; without this flag every such call goes through the PLT and
# none is inlined.
target_compile_options(wavamr_render PRIVATE -fno-semantic-interposition)
