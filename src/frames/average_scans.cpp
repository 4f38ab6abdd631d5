#include <algorithm>

#include "scan_passes.hpp"

namespace ergbd::frames {

Frame average_scans(std::span<const Frame> scans, const depth::DepthLookup& lookup) {
    const Frame& last = scans.back();
    const int height = last.depth.rows, width = last.depth.cols;
    Frame f;
    f.first_scan = scans.front().first_scan;
    f.last_scan = last.last_scan;
    f.start = scans.front().start;
    f.end = last.end;
    f.sequence = last.sequence;
    for (const Frame& s : scans) {
        f.rejected += s.rejected;
        f.isolated += s.isolated;
        f.blank_events += s.blank_events;
        f.blank_us += s.blank_us;
        f.depth_events += s.depth_events;
        f.depth_us += s.depth_us;
    }
    f.depth = cv::Mat(height, width, CV_32F, cv::Scalar(0));
    f.points = cv::Mat(height, width, CV_32FC3, cv::Scalar::all(0));
    f.colour = cv::Mat(height, width, CV_32FC3, cv::Scalar::all(-1));
    f.temporal = last.temporal.clone();
    std::vector<float> values;
    for (int y = 0; y < height; ++y) {
        for (int c = 0; c < width; ++c) {
            values.clear();
            cv::Vec3f sum(0, 0, 0);
            int colours = 0;
            for (const Frame& s : scans) {
                const float z = s.depth.at<float>(y, c);
                if (z > 0) values.push_back(z);
                const cv::Vec3f rgb = s.colour.at<cv::Vec3f>(y, c);
                if (rgb[0] >= 0) {
                    sum += rgb;
                    ++colours;
                }
            }
            if (colours > 0) f.colour.at<cv::Vec3f>(y, c) = sum / colours;
            if (values.empty()) continue;
            const auto mid = values.begin() + static_cast<long>(values.size() / 2);
            std::nth_element(values.begin(), mid, values.end());
            float z = *mid;
            if (values.size() % 2 == 0) z = 0.5f * (z + *std::max_element(values.begin(), mid));
            const auto i = static_cast<std::uint32_t>(y * width + c);
            const Eigen::Vector3f ray = lookup.ray(lookup.rectified(i));
            const Eigen::Vector3f p = ray * (z / ray.z());
            f.depth.at<float>(y, c) = z;
            f.points.at<cv::Vec3f>(y, c) = {p.x(), p.y(), p.z()};
        }
    }
    return f;
}

}  // namespace ergbd::frames
