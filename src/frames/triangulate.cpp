#include "scan_passes.hpp"

namespace ergbd::frames {

void triangulate(std::span<const std::uint32_t> touched, const depth::DepthLookup& lookup, const ScanVotes& votes,
                 Frame& scan) {
    auto* const depth = scan.depth.ptr<float>();
    auto* const points = scan.points.ptr<cv::Vec3f>();
    auto* const temporal = scan.temporal.ptr<float>();
    const int patterns = lookup.depth_patterns();
    for (const std::uint32_t i : touched) {
        Eigen::Vector3f p;
        if (votes.best[i] < 0 || !lookup.point(i, votes.x[i], p)) continue;
        depth[i] = p.z();
        points[i] = {p.x(), p.y(), p.z()};
        temporal[i] = patterns > 1 ? static_cast<float>(votes.best[i]) / static_cast<float>(patterns - 1) : 0;
    }
}

}  // namespace ergbd::frames
