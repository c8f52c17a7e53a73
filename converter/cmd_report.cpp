// wavamr report INPUT -o DIR [--eps LIST] [--formats LIST] [--renderers LIST] [--budget SECONDS]
//               [--region X0,X1,Y0,Y1,Z0,Z1] [--max-level L]
// INPUT: a uniform volume (the ground truth), a *.wlt.h5 or a WABBIT file (the
// reference is then the field decoded at its finest kept level, or at L, over
// the region: scripts/report/report.py says which in the page).
// The report is orchestrated by scripts/report/report.py under Debian's
// Python (WAVAMR_PYTHON; matplotlib for the charts); it runs this binary in child
// processes with time and memory limits, so a failing run is recorded, not fatal.
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "wavamr/error.h"

// Where the report's scripts and interpreter are (CMake sets both): the
// source tree's scripts/ (used by a binary in its build tree) and the Python
// with numpy/matplotlib/VTK (WAVAMR_PYTHON, default Debian's /usr/bin/python3).
#ifndef WAVAMR_SOURCE_SCRIPTS_DIR
#define WAVAMR_SOURCE_SCRIPTS_DIR ""
#endif
#ifndef WAVAMR_PYTHON
#define WAVAMR_PYTHON "python3"
#endif

namespace wavamr::cli {

namespace {
struct ReportArgs {
    Common common;
    std::string input, output, eps = "1e-3,1e-2,5e-2", formats = "tetra,voxel,conforming,chombo,vdb,htg", renderers = "wavelet,amr",
                               periodic = "none", size = "400x400", dims, dtype, region;
    std::string tf;
    double budget = 300, memoryLimit = 0, targetPsnr = 0, azimuth = 0, elevation = 0;
    int order = 4, maxLevel = -1;
    bool stability = false;
    bool where = false;
};

std::string selfPath() {
    char buf[PATH_MAX];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) throw RuntimeError("cannot find the wavamr binary (/proc/self/exe)");
    buf[n] = '\0';
    return buf;
}

/// The folder holding report/report.py: $WAVAMR_SCRIPTS_DIR if set; else the
/// installed layout relative to this binary (BIN/../share/wavamr/scripts, so an
/// installed tree can be moved); else the source tree the binary was built
/// from. @throws RuntimeError naming what was tried.
std::string scriptsDir() {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (const char* env = std::getenv("WAVAMR_SCRIPTS_DIR")) {
        if (fs::exists(fs::path(env) / "report" / "report.py", ec)) return env;
        throw RuntimeError(std::string("the report script is missing: ") + env + "/report/report.py (from WAVAMR_SCRIPTS_DIR)");
    }
    const fs::path installed = fs::path(selfPath()).parent_path().parent_path() / "share" / "wavamr" / "scripts";
    if (fs::exists(installed / "report" / "report.py", ec)) return installed.string();
    const std::string source = WAVAMR_SOURCE_SCRIPTS_DIR;
    if (!source.empty() && fs::exists(fs::path(source) / "report" / "report.py", ec)) return source;
    throw RuntimeError("the report scripts are missing: neither " + installed.string() + "/report/report.py" +
                       (source.empty() ? std::string() : " nor " + source + "/report/report.py") + " exists (set WAVAMR_SCRIPTS_DIR)");
}

/// The interpreter of the report: $WAVAMR_PYTHON, else the one CMake chose.
std::string pythonPath() {
    const char* env = std::getenv("WAVAMR_PYTHON");
    return env && *env ? env : WAVAMR_PYTHON;
}
}  // namespace

void addReportCommand(CLI::App& app) {
    auto a = std::make_shared<ReportArgs>();
    CLI::App* cmd = app.add_subcommand("report", "Measure what every eps and format costs and loses: tables, charts, images, index.html");
    cmd->add_option("input", a->input, "Uniform volume (the ground truth): .npy, .raw (with --dims/--dtype), .vti, .nrrd, FILE.h5:/dataset; "
                                        "or a field without one, *.wlt.h5 or WABBIT (reference: the field decoded at its finest kept level)");
    cmd->add_option("-o,--output", a->output, "Output folder (created)");
    cmd->add_flag("--where", a->where, "Print the scripts folder and the Python the report would use, and exit");
    cmd->add_option("--eps", a->eps, "Comma-separated thresholds (default 1e-3,1e-2,5e-2)");
    cmd->add_option("--formats", a->formats, "Comma-separated: tetra, voxel, conforming, delaunay, chombo, vdb, htg");
    cmd->add_option("--renderers", a->renderers, "Comma-separated: wavelet, amr, vtk-pt, vtk-rc, vtk-zs (VTK's mappers)");
    cmd->add_option("--budget", a->budget, "Seconds each child run may take, in (0, 1e7] (default 300)")->check(finiteAbove(0, 1e7));
    cmd->add_option("--memory-limit", a->memoryLimit, "Bytes each child run may use, 0: 3/4 of available memory (default 0)")->check(finiteIn(0, 1.2e18));
    cmd->add_option("--order", a->order, "Wavelet order of a volume's encoding: 2, 4 or 6 (default 4)")->check(CLI::IsMember({2, 4, 6}));
    cmd->add_option("--region", a->region, "Restrict every child run and the reference to this box, X0,X1,Y0,Y1,Z0,Z1 in world "
                                           "coordinates (2-D: X0,X1,Y0,Y1), as convert/render --region");
    cmd->add_option("--max-level", a->maxLevel, "Keep no detail finer than this level in every child run; the reference of a field "
                                                "is then decoded at this level (as convert/render --max-level)")->check(CLI::Range(0, 30));
    cmd->add_option("--periodic", a->periodic, "Periodic axes (default none)");
    cmd->add_option("--size", a->size, "Image size WxH (default 400x400)");
    cmd->add_option("--tf", a->tf, "Transfer function of every rendering: a preset or a .json file (see render --help)");
    cmd->add_option("--azimuth", a->azimuth, "Camera azimuth in degrees (see render --help)")->check(finiteIn(-1e6, 1e6));
    cmd->add_option("--elevation", a->elevation, "Camera elevation in degrees (see render --help)")->check(finiteIn(-1e6, 1e6));
    cmd->add_option("--target-psnr", a->targetPsnr, "Also find the largest eps whose wavelet rendering keeps this PSNR (dB), in [0, 1000]; 0: not asked (default 0)")
        ->check(finiteIn(0, 1000));
    cmd->add_flag("--stability", a->stability, "Add the stability sections (boundaries, eps sweep, jumps, integers, tiny grids, VTK limits)");
    cmd->add_option("--dims", a->dims, ".raw only: X,Y,Z");
    cmd->add_option("--dtype", a->dtype, ".raw only: sample type");
    addCommon(cmd, a->common);
    cmd->callback([a]() {
        namespace fs = std::filesystem;
        std::error_code ec;
        if (a->where) {
            std::printf("scripts: %s\npython: %s\n", scriptsDir().c_str(), pythonPath().c_str());
            return;
        }
        if (a->input.empty()) throw InputError("report: INPUT is required (run 'wavamr report --help')");
        if (a->output.empty()) throw InputError("report: -o,--output is required (run 'wavamr report --help')");
        if (!fs::exists(a->input.substr(0, a->input.find(".h5:") == std::string::npos ? std::string::npos : a->input.find(".h5:") + 3), ec))
            throw InputError(fileMessage(a->input, "cannot open the file"));
        const fs::path parent = fs::path(a->output).has_parent_path() ? fs::path(a->output).parent_path() : fs::path(".");
        if (!fs::is_directory(parent, ec)) throw InputError(fileMessage(a->output, "folder '" + parent.string() + "' does not exist"));
        // The report writes a folder of files: an existing file there, or the input itself, is refused.
        if (fs::exists(a->output, ec) && !fs::is_directory(a->output, ec))
            throw InputError(fileMessage(a->output, "exists and is not a folder (the report is a folder: index.html, images, tables)"));
        refuseOverwrite(a->output, {a->input});
        // The lists and the size are read by the script; checked here so that
        // a typo is one line and exit 2, not a failed run per child.
        auto items = [](const std::string& s) {
            std::vector<std::string> out;
            std::size_t pos = 0;
            while (pos <= s.size()) {
                const auto c = s.find(',', pos);
                const std::string item = s.substr(pos, c == std::string::npos ? std::string::npos : c - pos);
                if (!item.empty()) out.push_back(item);  // the script skips empty items too
                if (c == std::string::npos) break;
                pos = c + 1;
            }
            return out;
        };
        for (const std::string& e : items(a->eps)) {
            char* end = nullptr;
            const double v = std::strtod(e.c_str(), &end);
            if (e.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0) || v > 1)
                throw InputError("--eps: '" + a->eps + "' is not a comma-separated list of thresholds in (0, 1]");
        }
        {
            const auto x = a->size.find_first_of("xX");
            bool ok = x != std::string::npos;
            for (const std::string& t : {a->size.substr(0, x), x == std::string::npos ? std::string() : a->size.substr(x + 1)}) {
                char* end = nullptr;
                const long v = std::strtol(t.c_str(), &end, 10);
                ok = ok && !t.empty() && *end == '\0' && v >= 1 && v <= 16384;
            }
            if (!ok) throw InputError("--size: '" + a->size + "' is not WxH with each side in 1..16384");
        }
        const std::vector<std::string> knownFormats = {"tetra", "voxel", "conforming", "delaunay", "chombo", "vdb", "htg"};
        for (const std::string& f : items(a->formats))
            if (std::find(knownFormats.begin(), knownFormats.end(), f) == knownFormats.end())
                throw InputError("--formats: unknown format '" + f + "' (expected tetra, voxel, conforming, delaunay, chombo, vdb, htg)");
        const std::vector<std::string> knownRenderers = {"wavelet", "amr", "vtk-pt", "vtk-rc", "vtk-zs"};
        for (const std::string& r : items(a->renderers))
            if (std::find(knownRenderers.begin(), knownRenderers.end(), r) == knownRenderers.end())
                throw InputError("--renderers: unknown renderer '" + r + "' (expected wavelet, amr, vtk-pt, vtk-rc, vtk-zs)");
        const std::string script = scriptsDir() + "/report/report.py";
        const std::string python = pythonPath();
        std::vector<std::string> args = {python, script, a->input, "-o", a->output, "--wavamr", selfPath(),
                                         "--eps", a->eps, "--formats", a->formats, "--renderers", a->renderers,
                                         "--budget", std::to_string(a->budget), "--memory-limit", std::to_string(a->memoryLimit),
                                         "--order", std::to_string(a->order), "--periodic", a->periodic, "--size", a->size,
                                         "--target-psnr", std::to_string(a->targetPsnr)};
        if (a->stability) args.push_back("--stability");
        if (!a->region.empty()) args.push_back("--region=" + a->region);  // "=": argparse reads "-5,5,..." as an option otherwise
        if (a->maxLevel >= 0) args.insert(args.end(), {"--max-level", std::to_string(a->maxLevel)});
        if (!a->tf.empty()) args.insert(args.end(), {"--tf", a->tf});
        args.insert(args.end(), {"--azimuth", std::to_string(a->azimuth), "--elevation", std::to_string(a->elevation)});
        if (a->common.progress) args.push_back("--progress");
        if (!a->dims.empty()) {
            args.insert(args.end(), {"--dims", a->dims, "--dtype", a->dtype});
        }
        std::vector<char*> argv;
        for (auto& s : args) argv.push_back(s.data());
        argv.push_back(nullptr);
        ::execvp(argv[0], argv.data());
        throw RuntimeError("cannot run " + python + " for the report (set WAVAMR_PYTHON): " + std::strerror(errno));
    });
}

}  // namespace wavamr::cli
