#include "wavamr/pipeline/figures.h"

namespace wavamr {

nlohmann::json fieldFigures(const WaveletField& f) {
    const GridHierarchy& g = f.grid;
    nlohmann::json j;
    j["dims"] = {g.axis(0).size, g.axis(1).size, g.axis(2).size};
    j["padded_dims"] = {g.axis(0).paddedSize, g.axis(1).paddedSize, g.axis(2).paddedSize};
    j["periodic"] = {g.axis(0).periodic, g.axis(1).periodic, g.axis(2).periodic};
    j["axis_levels"] = {g.axis(0).levels, g.axis(1).levels, g.axis(2).levels};
    j["origin"] = f.origin;
    j["spacing"] = f.spacing;
    j["field"] = f.name;
    j["source_type"] = f.sourceType;
    j["order"] = g.order();
    j["levels"] = g.maxLevel();
    j["coarse_dims"] = {g.count(0, 0), g.count(1, 0), g.count(2, 0)};
    j["eps"] = f.eps;
    j["norm"] = normName(f.norm);
    j["norm_value"] = f.normValue;
    j["range"] = {f.inputMin, f.inputMax};
    j["points_total"] = g.inputCount();
    j["points_kept"] = f.keptCount();
    j["coarse_points"] = f.coarseCount();
    j["sigma"] = f.sigma();
    nlohmann::json per = nlohmann::json::array();
    for (int l = 1; l <= g.maxLevel(); ++l) per.push_back(f.levelDetailCount(l));
    j["details_per_level"] = per;
    return j;
}

nlohmann::json solverFigures(const WabbitData& d) {
    return {{"format", "wabbit"}, {"blocks", d.blocks.size()}, {"block_size", d.bs}, {"levels", {d.minLevel, d.maxLevel}},
            {"time", d.time}, {"iteration", d.iteration}, {"pruned", d.pruned}, {"shared_node_mismatch", d.sharedNodeMismatch}};
}

}  // namespace wavamr
