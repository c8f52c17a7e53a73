#pragma once
// The subcommands of `wavamr`, one source file each (cmd_<name>.cpp). Adding
// a command: write its file and add one X(...) line here.
#include <CLI/CLI.hpp>

#define WAVAMR_COMMANDS(X) \
    X(Sample)              \
    X(Encode)              \
    X(Decode)              \
    X(Info)                \
    X(Convert)             \
    X(Render)              \
    X(Compare)             \
    X(Report)              \
    X(Check)

namespace wavamr::cli {
#define WAVAMR_DECLARE(Name) void add##Name##Command(CLI::App& app);
WAVAMR_COMMANDS(WAVAMR_DECLARE)
#undef WAVAMR_DECLARE
}  // namespace wavamr::cli
