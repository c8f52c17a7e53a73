#include "cli.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <tbb/global_control.h>

#include "wavamr/error.h"

namespace wavamr::cli {

void addCommon(CLI::App* cmd, Common& c) {
    cmd->add_flag("--json", c.json, "Print the figures as one JSON object on stdout");
    cmd->add_flag("--progress", c.progress, "Show a progress bar on stderr even when it is not a terminal");
    cmd->add_option("--threads", c.threads, "Worker threads (0: all cores); results do not depend on it")->check(CLI::NonNegativeNumber);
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

void Progress::update(double percent) {
    if (!enabled_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (elapsed < 1.0 && percent < 100.0) return;
    if (elapsed < 1.0 && !shown_) return;
    shown_ = true;
    const int width = 30;
    const int filled = int(percent / 100.0 * width + 0.5);
    std::fprintf(stderr, "\r%s [%.*s%*s] %5.1f%%", label_.c_str(), filled, "##############################", width - filled, "", percent);
    std::fflush(stderr);
}

ProgressCallback Progress::callback() {
    return [this](double p) {
        update(p);
        return false;
    };
}

std::array<bool, 3> parseAxes(const std::string& s) {
    std::array<bool, 3> p{false, false, false};
    if (s == "none" || s.empty()) return p;
    if (s == "all") return {true, true, true};
    for (char ch : s) {
        if (ch == 'x' || ch == 'X') p[0] = true;
        else if (ch == 'y' || ch == 'Y') p[1] = true;
        else if (ch == 'z' || ch == 'Z') p[2] = true;
        else if (ch != ',') throw InputError("--periodic: '" + s + "' is not a set of axes (use e.g. xyz, xz, all, none)");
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
