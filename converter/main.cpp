// wavamr: wavelet-adaptive fields to AMR files, and a reference renderer.
// Thin by design (DESIGN.md): parse arguments, call the library, print figures.
// Exit status: 0 success, 1 runtime failure, 2 bad usage or bad input.
#include <signal.h>

#include <iostream>
#include <new>
#include <string>

#include "commands.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/quiet.h"
#include "wavamr/pipeline/convert.h"

int main(int argc, char** argv) {
    // Library messages become ours or nothing (docs/reliability.md); temporaries
    // go on SIGINT/SIGTERM; a file-size limit (ulimit -f) makes writes fail with
    // EFBIG, reported as any failed write, instead of killing the process.
    wavamr::quietLibraryMessages();
    wavamr::installTemporaryCleanup();
    struct sigaction xfsz {};
    if (::sigaction(SIGXFSZ, nullptr, &xfsz) == 0 && xfsz.sa_handler == SIG_DFL) ::signal(SIGXFSZ, SIG_IGN);
    CLI::App app{"wavamr: convert wavelet-adaptive fields to AMR files and render them", "wavamr"};
    app.require_subcommand(1);
    // The version, and the optional parts this build has (docs/library.md, "Build options").
    std::string version = "wavamr 0.1.0 (built with:";
    for (const std::string& f : wavamr::buildFeatures()) version += " " + f;
    app.set_version_flag("--version", version + (wavamr::buildFeatures().empty() ? " none)" : ")"));
#define WAVAMR_ADD(Name) wavamr::cli::add##Name##Command(app);
    WAVAMR_COMMANDS(WAVAMR_ADD)
#undef WAVAMR_ADD
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    } catch (const wavamr::InputError& e) {
        std::cerr << "wavamr: " << e.what() << std::endl;
        return 2;
    } catch (const std::bad_alloc&) {
        std::cerr << "wavamr: out of memory" << std::endl;
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "wavamr: " << e.what() << std::endl;
        return 1;
    }
    return 0;
}
