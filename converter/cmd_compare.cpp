// wavamr compare A.png B.png [--diff D.png] [--threshold T] [--json]
#include <cmath>
#include <memory>

#include "cli.h"
#include "commands.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/render/image_metrics.h"
#include "wavamr/render/png.h"

namespace wavamr::cli {

namespace {
struct CompareArgs {
    Common common;
    std::string a, b, diff;
    double threshold = 4.0;
};

nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

void addCompareCommand(CLI::App& app) {
    auto a = std::make_shared<CompareArgs>();
    CLI::App* cmd = app.add_subcommand("compare", "Compare two images of the same size: RMSE, PSNR, SSIM, max difference");
    cmd->add_option("a", a->a, "First image (.png)")->required();
    cmd->add_option("b", a->b, "Second image (.png)")->required();
    cmd->add_option("--diff", a->diff, "Write a false-colour image of the per-pixel difference (.png)");
    cmd->add_option("--threshold", a->threshold, "A pixel differs when a channel differs by more than this, in 0..255 (default 4)")
        ->check(finiteIn(0, 255));
    addCommon(cmd, a->common);
    cmd->callback([a]() {
        Stopwatch total;
        if (!(a->threshold >= 0 && a->threshold <= 255)) throw InputError("--threshold must be in [0, 255]");
        if (!a->diff.empty()) {
            if (extensionOf(a->diff) != ".png") throw InputError(fileMessage(a->diff, "--diff writes a .png image"));
            checkOutputPath(a->diff);
            refuseOverwrite(a->diff, {a->a, a->b}, "--diff");
        }
        const PixelImage A = readPng(a->a), B = readPng(a->b);
        if (A.width != B.width || A.height != B.height)
            throw InputError(fileMessage(a->b, "size " + std::to_string(B.width) + "x" + std::to_string(B.height) +
                                                   " differs from " + a->a + " (" + std::to_string(A.width) + "x" +
                                                   std::to_string(A.height) + ")"));
        CompareOptions opt;
        opt.threshold = a->threshold;
        const ImageMetrics m = compareImages(A, B, opt);
        nlohmann::json j;
        j["a"] = a->a;
        j["b"] = a->b;
        j["width"] = A.width;
        j["height"] = A.height;
        j["rmse"] = m.rmse;
        j["psnr_db"] = finiteOrNull(m.psnr);  // null: identical images (infinite PSNR)
        j["identical"] = m.rmse == 0.0;
        j["ssim"] = finiteOrNull(m.ssim);
        j["max_abs_diff"] = m.maxAbsDiff;
        j["threshold"] = a->threshold;
        j["differing_pixels"] = m.differingPixels;
        j["differing_share"] = m.differingShare;
        if (!a->diff.empty()) {
            double scale = 1;
            writePng(a->diff, differenceImage(A, B, &scale));
            j["diff"] = a->diff;
            j["diff_scale"] = scale;
        }
        j["seconds"] = total.seconds();
        emit(a->common, j);
    });
}

}  // namespace wavamr::cli
