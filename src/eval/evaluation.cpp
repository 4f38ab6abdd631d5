#include "ergbd/eval/evaluation.hpp"

#include <nlohmann/json.hpp>

namespace ergbd::eval {

Evaluation evaluate(const GroundTruth& gt, const Estimate& estimate) {
    Evaluation e{compare_depth(gt, estimate.depth), std::nullopt};
    if (!gt.colour.empty() && !estimate.colour.empty()) e.colour = compare_colour(gt, estimate.colour);
    return e;
}

std::string evaluation_json(const Evaluation& e, const std::string& picture) {
    const DepthMetrics& d = e.depth;
    nlohmann::json j = {{"depth",
                         {{"rmse_mm", d.rmse_mm},
                          {"mae_mm", d.mae_mm},
                          {"median_abs_mm", d.median_abs_mm},
                          {"mean_gt_mm", d.mean_gt_mm},
                          {"rmse_percent_of_mean", d.mean_gt_mm > 0 ? 100 * d.rmse_mm / d.mean_gt_mm : 0},
                          {"fill_rate", d.fill_rate},
                          {"completeness", d.completeness},
                          {"lit_pixels", d.lit},
                          {"estimated_pixels", d.estimated},
                          {"compared_pixels", d.compared}}}};
    if (!picture.empty()) j["picture"] = picture;
    if (const auto& c = e.colour) {
        j["colour"] = {{"psnr_db", c->psnr_db},
                       {"rmse", c->rmse},
                       {"compared_pixels", c->compared},
                       {"visible_pixels", c->visible},
                       {"coverage", c->coverage()}};
        if (!c->patches.empty()) {
            nlohmann::json patches = nlohmann::json::array();
            for (const auto& p : c->patches) patches.push_back(p.delta_e);
            j["colour"]["ciede2000_mean"] = c->mean_delta_e;
            j["colour"]["ciede2000_patches"] = patches;
            j["colour"]["lightness_error_mean"] = c->mean_lightness_error;
            j["colour"]["chroma_error_mean"] = c->mean_chroma_error;
        }
    }
    return j.dump(2);
}

}  // namespace ergbd::eval
