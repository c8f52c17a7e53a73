wavamr_module(pipeline wavamr::io wavamr::amr wavamr::wavelet nlohmann_json::nlohmann_json)
