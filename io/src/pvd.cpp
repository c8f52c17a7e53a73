#include "wavamr/io/pvd.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "wavamr/error.h"
#include "wavamr/io/atomic_file.h"

namespace wavamr {

namespace {
std::string xmlEscape(const std::string& s) {
    std::string o;
    for (char c : s) {
        switch (c) {
            case '&': o += "&amp;"; break;
            case '<': o += "&lt;"; break;
            case '>': o += "&gt;"; break;
            case '"': o += "&quot;"; break;
            default: o += c;
        }
    }
    return o;
}
}  // namespace

void writePvdCollection(const std::string& path, const std::vector<std::pair<double, std::string>>& steps) {
    namespace fs = std::filesystem;
    const fs::path dir = fs::absolute(fs::path(path)).parent_path();
    std::ostringstream os;
    os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
    for (const auto& s : steps) {
        fs::path f = fs::absolute(fs::path(s.second));
        const fs::path rel = f.lexically_relative(dir);
        const std::string name = (!rel.empty() && rel.native().rfind("..", 0) != 0) ? rel.string() : f.string();
        os << "    <DataSet timestep=\"" << std::setprecision(17) << s.first << "\" group=\"\" part=\"0\" file=\"" << xmlEscape(name) << "\"/>\n";
    }
    os << "  </Collection>\n</VTKFile>\n";
    AtomicOutput out(path);
    {
        CheckedFile f(out.tempPath(), path);
        f.write(os.str());
        f.close();
    }
    out.commit();
}

}  // namespace wavamr
