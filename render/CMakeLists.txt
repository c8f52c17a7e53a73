# The reference ray caster: cameras, transfer functions, field samplers
# (uniform volume, direct wavelet summation), images and image metrics.
# io gives the atomic output used by the PNG writer.
wavamr_module(render wavamr::wavelet wavamr::io PNG::PNG nlohmann_json::nlohmann_json)
