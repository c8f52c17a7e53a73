#include "wavamr/io/pvd.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "xml_util.h"

namespace wavamr {

namespace {
using detail::xmlEscape;
}  // namespace

namespace {
/// @p file relative to @p dir when it lies inside, else absolute.
std::string relativeName(const std::filesystem::path& dir, const std::string& file) {
    namespace fs = std::filesystem;
    fs::path f = fs::absolute(fs::path(file));
    const fs::path rel = f.lexically_relative(dir);
    return (!rel.empty() && rel.native().rfind("..", 0) != 0) ? rel.string() : f.string();
}

void writeText(const std::string& path, const std::string& text) {
    AtomicOutput out(path);
    {
        CheckedFile f(out.tempPath(), path);
        f.write(text);
        f.close();
    }
    out.commit();
}
}  // namespace

void writePvdCollection(const std::string& path, const std::vector<std::pair<double, std::string>>& steps) {
    namespace fs = std::filesystem;
    const fs::path dir = fs::absolute(fs::path(path)).parent_path();
    std::ostringstream os;
    os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
    for (const auto& s : steps) {
        const std::string name = relativeName(dir, s.second);
        os << "    <DataSet timestep=\"" << std::setprecision(17) << s.first << "\" group=\"\" part=\"0\" file=\"" << xmlEscape(name) << "\"/>\n";
    }
    os << "  </Collection>\n</VTKFile>\n";
    writeText(path, os.str());
}

void writeFileSeriesCollection(const std::string& path, const std::vector<std::pair<double, std::string>>& steps) {
    namespace fs = std::filesystem;
    const fs::path dir = fs::absolute(fs::path(path)).parent_path();
    nlohmann::json files = nlohmann::json::array();
    for (const auto& s : steps) files.push_back({{"name", relativeName(dir, s.second)}, {"time", s.first}});
    const nlohmann::json doc = {{"file-series-version", "1.0"}, {"files", files}};
    writeText(path, doc.dump(2) + "\n");
}

}  // namespace wavamr
