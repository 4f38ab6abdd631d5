#include "ergbd/esl/esl.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "ergbd/pattern/dmd.hpp"
#include "ergbd/pattern/render.hpp"

namespace ergbd::esl {

std::vector<int> scan_order(const pattern::Sequence& sequence) {
    std::vector<int> order(sequence.patterns.size(), -1);
    int next = 0;
    for (std::size_t p = 0; p < sequence.patterns.size(); ++p) {
        const pattern::Pattern& pat = sequence.patterns[p];
        if (pat.role != pattern::Role::Depth || pat.depth_index < 0) continue;
        if (pat.depth_index < next) break;  // mode 4: the next colour's pass begins
        order[p] = pat.depth_index;
        next = pat.depth_index + 1;
    }
    return order;
}

TimeMapBuilder::TimeMapBuilder(int width, int height, const std::vector<pattern::Sequence>& sequences)
    : width_(width),
      height_(height),
      last_(height, width, std::numeric_limits<double>::quiet_NaN()),
      first_onset_(height, width, 0.0) {
    for (const auto& s : sequences) order_.push_back(scan_order(s));
}

void TimeMapBuilder::add(std::span<const tag::TaggedEvent> events) {
    for (const tag::TaggedEvent& te : events) {
        if (te.scan < scan_ || te.scan < 0) continue;
        if (te.scan > scan_) {
            if (scan_ >= 0) close();
            scan_ = te.scan;
            sequence_ = te.sequence;
            onsets_.clear();
        }
        // The window ends where ours does: the late half of a depth pattern before a colour one holds the colour
        // flash's first events, which would be every pixel's "last" event.
        if (te.p != 1 || te.pattern < 0 || te.sequence != sequence_ || te.outcome == tag::Outcome::NearFlash) continue;
        const int k = order_[static_cast<std::size_t>(te.sequence)][static_cast<std::size_t>(te.pattern)];
        if (k < 0) continue;
        if (onsets_.size() <= static_cast<std::size_t>(k)) onsets_.resize(static_cast<std::size_t>(k) + 1, -1);
        onsets_[static_cast<std::size_t>(k)] = static_cast<double>(te.t) - te.since_onset;
        if (std::isnan(last_(te.y, te.x))) first_onset_(te.y, te.x) = onsets_[static_cast<std::size_t>(k)];
        last_(te.y, te.x) = static_cast<double>(te.t);  // time order: the last one stays
    }
}

void TimeMapBuilder::close() {
    // 0 and 1 where the first and the last depth pattern's light arrives: their onsets plus the delay of a pixel's
    // last event. (ESL scales between its first and last lit pixel; here the colour flashes around the depth
    // patterns light pixels at both ends of the window, and the trigger tells where the scan starts and ends.)
    std::size_t first = 0;
    while (first < onsets_.size() && onsets_[first] < 0) ++first;
    std::size_t last = onsets_.size();
    while (last > first + 1 && onsets_[last - 1] < 0) --last;
    TimeMap m{scan_, sequence_, cv::Mat1f(height_, width_, -1.0f)};
    if (last > first + 1) {
        // Patterns are evenly spaced in time; extrapolate to the first and last order if no event saw them.
        const double period = (onsets_[last - 1] - onsets_[first]) / static_cast<double>(last - 1 - first);
        const std::vector<int>& order = order_[static_cast<std::size_t>(sequence_)];
        const int n = *std::max_element(order.begin(), order.end()) + 1;
        const double onset0 = onsets_[first] - static_cast<double>(first) * period;
        // How long after the onset of its light a pixel's last event comes, typically: the median over pixels of
        // the last event's time after the onset of the pattern its first event came in (the last event often
        // comes in the next pattern's window, the first one rarely does).
        std::vector<double> delays;
        for (int y = 0; y < height_; ++y) {
            for (int x = 0; x < width_; ++x) {
                if (!std::isnan(last_(y, x))) delays.push_back(last_(y, x) - first_onset_(y, x));
            }
        }
        double delay = latency_us_;
        if (!delays.empty()) {
            const auto mid = delays.begin() + static_cast<long>(delays.size() / 2);
            std::nth_element(delays.begin(), mid, delays.end());
            delay = *mid;
        }
        const double t0 = onset0 + delay;
        const double span = std::max(1.0, static_cast<double>(n - 1) * period);
        for (int y = 0; y < height_; ++y) {
            for (int x = 0; x < width_; ++x) {
                const double t = last_(y, x);
                if (!std::isnan(t)) m.time(y, x) = static_cast<float>(std::clamp((t - t0) / span, 0.0, 1.0));
            }
        }
    }
    last_.setTo(std::numeric_limits<double>::quiet_NaN());
    maps_.push_back(std::move(m));
}

void TimeMapBuilder::finish() {
    if (scan_ >= 0) close();
    scan_ = -1;
}

Esl::Esl(const rig::Rig& rig, const pattern::Sequence& sequence, EslOptions options)
    : rig_(rig), options_(options), lookup_(rig, sequence, options.range) {
    // The projector's time map: the order of the depth pattern that lights each cell.
    const std::vector<int> order = scan_order(sequence);
    const int n = *std::max_element(order.begin(), order.end()) + 1;
    projector_time_ = cv::Mat1f(pattern::Dmd::kOrthoHeight, pattern::Dmd::kOrthoWidth, -1.0f);
    for (std::size_t p = 0; p < order.size(); ++p) {
        if (order[p] < 0) continue;
        const cv::Mat1b lit = pattern::render_preview(pattern::render_native(sequence, static_cast<int>(p)));
        projector_time_.setTo(n > 1 ? static_cast<float>(order[p]) / static_cast<float>(n - 1) : 0.0f, lit > 0);
    }

    // Resampled on the rectified rows the camera's pixels fall on, over the projector's rectified extent.
    const depth::Rectification& rect = lookup_.rectification();
    double v_lo = std::numeric_limits<double>::max(), v_hi = std::numeric_limits<double>::lowest();
    for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(lookup_.width() * lookup_.height()); ++i) {
        v_lo = std::min(v_lo, static_cast<double>(lookup_.rectified(i).y()));
        v_hi = std::max(v_hi, static_cast<double>(lookup_.rectified(i).y()));
    }
    double x_lo = std::numeric_limits<double>::max(), x_hi = std::numeric_limits<double>::lowest();
    const int pw = rig.projector.width, ph = rig.projector.height;
    for (int s = 0; s <= 64; ++s) {
        for (const auto& [px, py] : {std::pair{pw * s / 64.0, 0.0}, std::pair{pw * s / 64.0, double(ph)},
                                     std::pair{0.0, ph * s / 64.0}, std::pair{double(pw), ph * s / 64.0}}) {
            const Eigen::Vector2d r = rect.projector_point(rig, px, py);
            x_lo = std::min(x_lo, r.x());
            x_hi = std::max(x_hi, r.x());
        }
    }
    rect_v0_ = std::floor(v_lo);
    rect_x0_ = x_lo;
    const int rows = static_cast<int>(std::ceil(v_hi) - rect_v0_) + 1;
    const int cols = static_cast<int>((x_hi - x_lo) / kStep) + 1;
    rectified_time_ = cv::Mat1f(rows, cols, -1.0f);
    const Eigen::Matrix3d to_projector = rect.projector_to_rectified.transpose();
    for (int r = 0; r < rows; ++r) {
        float* out = rectified_time_[r];
        for (int c = 0; c < cols; ++c) {
            const Eigen::Vector3d d((rect_x0_ + c * kStep - rect.cx) / rect.f, (rect_v0_ + r - rect.cy) / rect.f, 1.0);
            const Eigen::Vector3d p = to_projector * d;
            if (!(p.z() > 0)) continue;
            const Eigen::Vector2d q = rig.projector.project(p);
            const int qx = static_cast<int>(std::floor(q.x())), qy = static_cast<int>(std::floor(q.y()));
            if (qx < 0 || qy < 0 || qx >= projector_time_.cols || qy >= projector_time_.rows) continue;
            out[c] = projector_time_(qy, qx);
        }
    }
}

cv::Mat1f Esl::initial(const cv::Mat1f& camera_time) const {
    const int width = lookup_.width(), height = lookup_.height();
    cv::Mat1f depth(height, width, 0.0f);
    const depth::Rectification& rect = lookup_.rectification();
    const double fb = rect.f * rect.baseline;
    // Every pixel on its own: rows on OpenCV's threads, as E-RGB-D's frames (both methods use the same machine).
    cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
            for (int x = 0; x < width; ++x) {
                const float tc = camera_time(y, x);
                if (tc < 0) continue;
                const auto i = static_cast<std::uint32_t>(y * width + x);
                const Eigen::Vector2f& uv = lookup_.rectified(i);
                const int row = static_cast<int>(std::lround(uv.y() - rect_v0_));
                if (row < 0 || row >= rectified_time_.rows) continue;
                // From the smallest disparity (the far end of the range) to the largest, as ESL searches.
                const double x_far = uv.x() - fb / options_.range.max_mm, x_near = uv.x() - fb / options_.range.min_mm;
                const int c_far = static_cast<int>(std::lround((x_far - rect_x0_) / kStep));
                const int c_near = static_cast<int>(std::lround((x_near - rect_x0_) / kStep));
                const int step = c_near >= c_far ? 1 : -1;
                const float* times = rectified_time_[row];
                float best = std::numeric_limits<float>::max();
                int best_c = -1;
                for (int c = c_far;; c += step) {
                    if (c >= 0 && c < rectified_time_.cols && times[c] >= 0) {
                        const float d = (times[c] - tc) * (times[c] - tc);
                        if (d < best) {
                            best = d;
                            best_c = c;
                        }
                    }
                    if (c == c_near) break;
                }
                if (best_c < 0) continue;
                Eigen::Vector3f p;
                if (lookup_.point(i, static_cast<float>(rect_x0_ + best_c * kStep), p)) depth(y, x) = p.z();
            }
        }
    });
    return depth;
}

cv::Mat1f Esl::refine(const cv::Mat1f& camera_time, const cv::Mat1f& initial) const {
    const int width = lookup_.width(), height = lookup_.height();
    const depth::Rectification& rect = lookup_.rectification();
    const double fb = std::abs(rect.f * rect.baseline);
    const auto projector_at = [&](double px, double py) {
        const int qx = static_cast<int>(std::floor(px)), qy = static_cast<int>(std::floor(py));
        if (qx < 0 || qy < 0 || qx >= projector_time_.cols || qy >= projector_time_.rows) return -1.0f;
        return projector_time_(qy, qx);
    };
    const int samples = std::max(3, options_.refine_samples);
    cv::Mat1f out(height, width, 0.0f);
    cv::parallel_for_(cv::Range(1, std::max(1, height - 1)), [&](const cv::Range& rows) {
        std::vector<double> cost(static_cast<std::size_t>(samples));
        for (int y = rows.start; y < rows.end; ++y) {
            for (int x = 1; x + 1 < width; ++x) {
                const double z0 = initial(y, x);
                if (!(z0 > 0)) continue;
                const Eigen::Vector3d ray = rig_.camera.ray(x, y);
                const double half = z0 * z0 / fb;  // one disparity step either way
                for (int s = 0; s < samples; ++s) {
                    const double z = z0 - half + 2 * half * s / (samples - 1);
                    const Eigen::Vector3d p = rig_.R * (ray * z) + rig_.T;
                    double c = std::numeric_limits<double>::max();
                    if (p.z() > 0) {
                        const Eigen::Vector2d q = rig_.projector.project(p);
                        c = 0;
                        for (int dy = -1; dy <= 1; ++dy) {
                            for (int dx = -1; dx <= 1; ++dx) {
                                const double d = camera_time(y + dy, x + dx) - projector_at(q.x() + dx, q.y() + dy);
                                c += d * d;
                            }
                        }
                    }
                    cost[static_cast<std::size_t>(s)] = c;
                }
                // The middle of the first run of lowest cost.
                const auto lowest = std::min_element(cost.begin(), cost.end());
                auto end = lowest;
                while (end != cost.end() && *end == *lowest) ++end;
                const double middle = 0.5 * static_cast<double>((lowest - cost.begin()) + (end - cost.begin()) - 1);
                out(y, x) = static_cast<float>(z0 - half + 2 * half * middle / (samples - 1));
            }
        }
    });
    return out;
}

cv::Mat1f Esl::regularise(const cv::Mat1f& depth) const {
    const cv::Mat1b mask(depth > 0);
    cv::Mat1f smooth;
    cv::bilateralFilter(depth, smooth, options_.bilateral_diameter, options_.bilateral_sigma_mm,
                        options_.bilateral_sigma_px);
    smooth.setTo(0, ~mask);
    cv::Mat1f out = tv_denoise(smooth, mask, options_.tv_weight_mm, options_.tv_iterations);
    out.setTo(0, ~mask);
    return out;
}

cv::Mat1f tv_denoise(const cv::Mat1f& f, const cv::Mat1b& mask, double weight, int iterations) {
    // Chambolle-Pock on min_u sum_mask (u - f)^2 / 2 + weight |K u|_1, K the forward differences between pixels that
    // are both in the mask (so that a hole neither pulls nor is pulled). |K|^2 <= 8: tau = sigma = 0.35.
    const int h = f.rows, w = f.cols;
    const float tau = 0.35f, sigma = 0.35f, lambda = static_cast<float>(weight);
    cv::Mat1f u = f.clone(), bar = f.clone(), px(h, w, 0.0f), py(h, w, 0.0f);
    const auto in = [&](int y, int x) { return mask(y, x) != 0; };
    // Each half-step writes only its own pixel's values from values the other half-step wrote: rows in parallel.
    const auto rows = [&](auto&& row) {
        cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& r) {
            for (int y = r.start; y < r.end; ++y) row(y);
        });
    };
    for (int it = 0; it < iterations; ++it) {
        rows([&](int y) {
            for (int x = 0; x < w; ++x) {
                if (!in(y, x)) continue;
                if (x + 1 < w && in(y, x + 1)) {
                    px(y, x) = std::clamp(px(y, x) + sigma * (bar(y, x + 1) - bar(y, x)), -lambda, lambda);
                }
                if (y + 1 < h && in(y + 1, x)) {
                    py(y, x) = std::clamp(py(y, x) + sigma * (bar(y + 1, x) - bar(y, x)), -lambda, lambda);
                }
            }
        });
        rows([&](int y) {
            for (int x = 0; x < w; ++x) {
                if (!in(y, x)) continue;
                // K^T p at (y, x): minus the divergence over the differences this pixel takes part in.
                float kt = 0;
                if (x + 1 < w && in(y, x + 1)) kt -= px(y, x);
                if (x > 0 && in(y, x - 1)) kt += px(y, x - 1);
                if (y + 1 < h && in(y + 1, x)) kt -= py(y, x);
                if (y > 0 && in(y - 1, x)) kt += py(y - 1, x);
                const float next = (u(y, x) - tau * kt + tau * f(y, x)) / (1 + tau);
                bar(y, x) = 2 * next - u(y, x);
                u(y, x) = next;
            }
        });
    }
    return u;
}

}  // namespace ergbd::esl
