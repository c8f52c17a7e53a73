#include "cli.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <tbb/global_control.h>

#include "wavamr/error.h"
#include "wavamr/atomic_file.h"

namespace wavamr::cli {

void addCommon(CLI::App* cmd, Common& c) {
    cmd->add_flag("--json", c.json, "Print the figures as one JSON object on stdout");
    cmd->add_flag("--progress", c.progress, "Show a progress bar on stderr even when it is not a terminal");
    cmd->add_option("--threads", c.threads, "Worker threads (0: all cores); results do not depend on it")
        ->check(finiteIn(0, kMaxThreads));
}

namespace {
std::string number(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}
CLI::Validator numberValidator(double lo, double hi, bool openLow) {
    const std::string range = (openLow ? "(" : "[") + number(lo) + ", " + number(hi) + "]";
    return CLI::Validator(
        [lo, hi, openLow, range](std::string& in) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(in.c_str(), &end);
            if (in.empty() || *end != '\0') return "'" + in + "' is not a number";
            if (!std::isfinite(v) || (openLow ? !(v > lo) : !(v >= lo)) || !(v <= hi)) return in + " is not in " + range;
            return std::string();
        },
        "in " + range);
}
}  // namespace

CLI::Validator finiteIn(double lo, double hi) { return numberValidator(lo, hi, false); }
CLI::Validator finiteAbove(double lo, double hi) { return numberValidator(lo, hi, true); }

void requireRepresentable(const WaveletField& f, const std::string& input) {
    const auto bad = [](const std::vector<double>& v) {
        return std::find_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }) != v.end();
    };
    if (bad(f.value) || bad(f.coarse) || !std::isfinite(f.normValue))
        throw InputError(fileMessage(input, "its values are too large to encode: wavelet details overflow the float64 range "
                                            "(values near +-1.8e308); scale the data down"));
}

void refuseOverwrite(const std::string& output, const std::vector<std::string>& inputs, const std::string& option) {
    checkNotAnInput(output, inputs, option);
}

ThreadScope::ThreadScope(int threads) {
    if (threads > 0) control_ = new tbb::global_control(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
}
ThreadScope::~ThreadScope() { delete static_cast<tbb::global_control*>(control_); }

void emit(const Common& c, const nlohmann::json& figures) {
    if (c.json) {
        std::cout << figures.dump() << std::endl;
        return;
    }
    for (auto it = figures.begin(); it != figures.end(); ++it) {
        std::cout << it.key() << ": ";
        if (it->is_string()) std::cout << it->get<std::string>();
        else std::cout << it->dump();
        std::cout << "\n";
    }
    std::cout.flush();
}

Progress::Progress(const Common& c, std::string label)
    : enabled_(c.progress || ::isatty(2)), label_(std::move(label)), start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() {
    if (shown_) std::fprintf(stderr, "\r%-60s\r", "");
}

namespace {
/// WAVAMR_TEST_STOP_AT_PERCENT, read once (NaN when unset: never stop).
double stopAtPercent() {
    static const double at = [] {
        const char* v = std::getenv("WAVAMR_TEST_STOP_AT_PERCENT");
        return v && *v ? std::strtod(v, nullptr) : std::nan("");
    }();
    return at;
}
}  // namespace

bool Progress::update(double percent) {
    const bool stop = percent >= stopAtPercent();
    if (!enabled_) return stop;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (elapsed < 1.0 && percent < 100.0) return stop;
    if (elapsed < 1.0 && !shown_) return stop;
    shown_ = true;
    const int width = 30;
    const int filled = int(percent / 100.0 * width + 0.5);
    std::fprintf(stderr, "\r%s [%.*s%*s] %5.1f%%", label_.c_str(), filled, "##############################", width - filled, "", percent);
    std::fflush(stderr);
    return stop;
}

ProgressCallback Progress::callback() {
    return [this](double p) { return update(p); };
}

std::array<bool, 3> parseAxes(const std::string& s) {
    std::array<bool, 3> p{false, false, false};
    if (s == "none" || s.empty()) return p;
    if (s == "all") return {true, true, true};
    const std::string bad = "--periodic: '" + s + "' is not a set of axes (use e.g. xyz, xz, all, none)";
    for (char ch : s) {
        const int a = (ch == 'x' || ch == 'X') ? 0 : (ch == 'y' || ch == 'Y') ? 1 : (ch == 'z' || ch == 'Z') ? 2 : -1;
        if (a < 0) {
            if (ch != ',') throw InputError(bad);
            continue;
        }
        if (p[std::size_t(a)]) throw InputError("--periodic: '" + s + "' names axis " + std::string(1, "xyz"[a]) + " twice");
        p[std::size_t(a)] = true;
    }
    return p;
}

std::array<int, 3> parseDims(const std::string& s) {
    std::array<int, 3> d{1, 1, 1};
    std::size_t a = 0, pos = 0;
    while (pos <= s.size()) {
        const auto comma = s.find_first_of(",x", pos);
        const std::string tok = s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
        if (a >= 3) throw InputError("--dims: more than three axes in '" + s + "'");
        char* end = nullptr;
        const long v = std::strtol(tok.c_str(), &end, 10);
        if (tok.empty() || *end != '\0' || v <= 0 || v > (1 << 21))
            throw InputError("--dims: '" + s + "' is not a list of positive sizes X,Y,Z");
        d[a++] = int(v);
        if (comma == std::string::npos) break;
        pos = comma + 1;
    }
    return d;
}

}  // namespace wavamr::cli
