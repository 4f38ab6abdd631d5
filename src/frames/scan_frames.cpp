#include "ergbd/frames/scan_frames.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace ergbd::frames {

namespace {

// The frame's passes run on OpenCV's threads, the image cut into stripes of rows. Each pass reads what the passes
// before it wrote and writes only its own stripe's pixels (or lists what it changes per stripe, applied once every
// stripe is done), so a frame is the same whatever the number of threads.
struct Stripes {
    int rows = 0, count = 1;
    explicit Stripes(int rows_) : rows(rows_), count(std::clamp(4 * cv::getNumThreads(), 1, std::max(1, rows / 16))) {}
    [[nodiscard]] int begin(int s) const { return rows * s / count; }
    [[nodiscard]] int end(int s) const { return rows * (s + 1) / count; }
    /// pass(stripe, first row, end row), the stripes in parallel.
    template <class Pass>
    void run(Pass&& pass) const {
        cv::parallel_for_(cv::Range(0, count), [&](const cv::Range& range) {
            for (int s = range.start; s < range.end; ++s) pass(s, begin(s), end(s));
        });
    }
};

}  // namespace

ScanAccumulator::ScanAccumulator(tag::Tagger& tagger, FrameOptions options)
    : tagger_(tagger),
      options_(options),
      response_(options.colour.value_or(tagger.rig().colour)),
      width_(tagger.rig().camera.width),
      height_(tagger.rig().camera.height),
      pixels_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_)),
      words_per_row_((width_ + 63) / 64),
      touched_(static_cast<std::size_t>(words_per_row_) * static_cast<std::size_t>(height_)),
      x_(pixels_.size()),
      weight_(pixels_.size()) {
    options_.average_scans = std::max(1, options_.average_scans);
    last_colour_ = cv::Mat(height_, width_, CV_32FC3, cv::Scalar::all(-1));
}

void ScanAccumulator::add(std::span<const tag::TaggedEvent> events) {
    constexpr std::size_t kAhead = 16;  // a pixel's state is a cache miss: fetch it while the events before it go
    for (std::size_t e = 0; e < events.size(); ++e) {
        if (e + kAhead < events.size()) {
            const tag::TaggedEvent& later = events[e + kAhead];
            __builtin_prefetch(&pixels_[static_cast<std::size_t>(later.y) * static_cast<std::size_t>(width_) + later.x],
                               1);
        }
        const tag::TaggedEvent& te = events[e];
        if (te.scan < scan_) continue;  // before the first scan, or between scans
        if (te.scan > scan_) {
            if (scan_ >= 0) close_scan();
            scan_ = te.scan;
            sequence_ = te.sequence;
            scan_start_ = scan_end_ = te.t - static_cast<timestamp_us>(te.since_onset);
        }
        const timestamp_us slot_start = te.t - static_cast<timestamp_us>(te.since_onset);
        scan_start_ = std::min(scan_start_, slot_start);
        scan_end_ = std::max(scan_end_, slot_start);
        const std::uint32_t index = static_cast<std::uint32_t>(te.y) * static_cast<std::uint32_t>(width_) + te.x;
        PixelScan& px = pixels_[index];
        if (!px.touched) {
            px = PixelScan{};
            px.touched = true;
            touched_[static_cast<std::size_t>(te.y) * static_cast<std::size_t>(words_per_row_) + te.x / 64] |=
                std::uint64_t{1} << (te.x % 64);
        }
        if (te.reason == tag::Reason::Depth) {
            std::size_t slot = 0;
            while (slot < px.k.size() && px.k[slot] != te.depth_index && px.k[slot] >= 0) ++slot;
            if (slot == px.k.size()) {
                ++stats_.rejected;  // a fifth pattern at one pixel: an outlier whatever it is
            } else {
                px.k[slot] = te.depth_index;
                if (px.count[slot] < UINT16_MAX) ++px.count[slot];
            }
        }
        if (te.channel >= 0 && te.reason != tag::Reason::NoPattern && te.reason != tag::Reason::Blank) {
            px.answer.add(te.channel, te.p == 1, te.since_onset);
        }
    }
}

void ScanAccumulator::close_scan() {
    const depth::DepthLookup& lookup = tagger_.lookup(sequence_);
    const std::size_t n = pixels_.size();
    const int patterns = lookup.depth_patterns();
    ScanResult r;
    r.scan = scan_;
    r.start = scan_start_;
    r.end = scan_end_;
    r.sequence = sequence_;

    // Every pass below visits only the pixels the scan touched (a quarter of the image on a typical scene), in
    // raster order: the neighbours a vote or a filter reads are then in cache.
    PixelList& touched = touched_pixels_;
    touched.clear(height_);
    for (int y = 0; y < height_; ++y) {
        std::uint64_t* const words = &touched_[static_cast<std::size_t>(y) * static_cast<std::size_t>(words_per_row_)];
        for (int w = 0; w < words_per_row_; ++w) {
            for (std::uint64_t bits = words[w]; bits != 0; bits &= bits - 1) {
                touched.index.push_back(static_cast<std::uint32_t>(y * width_ + w * 64 + std::countr_zero(bits)));
            }
            words[w] = 0;
        }
        touched.row_begin[static_cast<std::size_t>(y) + 1] = static_cast<std::uint32_t>(touched.index.size());
    }

    // The images of the scan before are written over unless someone still holds them (fresh memory costs a page
    // fault per 4 KiB, as much as the rest of the work). Emptied whole, each stripe its rows as the first pass
    // begins: a sequential fill costs less than emptying only what the scan before wrote.
    last_colour_.release();
    const auto image = [&](cv::Mat& m, int type) -> cv::Mat& {
        if (m.empty() || m.u->refcount > 1) m = cv::Mat(height_, width_, type);
        return m;
    };
    r.depth = image(work_[0], CV_32F);
    r.points = image(work_[1], CV_32FC3);
    r.colour = image(work_[2], CV_32FC3);
    r.temporal = image(work_[3], CV_32F);
    const auto empty_rows = [&](int y0, int y1) {
        r.depth.rowRange(y0, y1).setTo(0);
        r.points.rowRange(y0, y1).setTo(cv::Scalar::all(0));
        r.colour.rowRange(y0, y1).setTo(cv::Scalar::all(-1));
        r.temporal.rowRange(y0, y1).setTo(-1);
        std::fill(best_.begin() + y0 * width_, best_.begin() + y1 * width_, std::int16_t{-1});
    };
    auto* const colour = r.colour.ptr<cv::Vec3f>();

    const Stripes stripes(height_);
    const auto pixels_of = [&](int y0, int y1) {
        return std::span<const std::uint32_t>(touched.index.data() + touched.row_begin[static_cast<std::size_t>(y0)],
                                              touched.index.data() + touched.row_begin[static_cast<std::size_t>(y1)]);
    };

    // The winning pattern per pixel, its projector x, and how many events voted for it.
    std::vector<std::int16_t>& best = best_;
    std::vector<float>& x = x_;
    std::vector<float>& weight = weight_;
    best.resize(n);
    std::vector<std::uint64_t> rejected(static_cast<std::size_t>(stripes.count), 0);
    stripes.run([&](int stripe, int y0, int y1) {
        empty_rows(y0, y1);
        for (const std::uint32_t i : pixels_of(y0, y1)) {
            const PixelScan& px = pixels_[i];
            std::size_t b = 0;
            for (std::size_t s = 1; s < px.k.size(); ++s) {
                if (px.count[s] > px.count[b]) b = s;
            }
            if (px.count[b] > 0) {
                best[i] = px.k[b];
                bool ambiguous = false;
                x[i] = lookup.lines() ? lookup.line_x(px.k[b], i) : lookup.dot_x(px.k[b], i, ambiguous);
                weight[i] = px.count[b];
                for (std::size_t s = 0; s < px.k.size(); ++s) {
                    const bool neighbour = lookup.lines() && std::abs(px.k[s] - px.k[b]) == 1;
                    if (s != b && !neighbour) rejected[static_cast<std::size_t>(stripe)] += px.count[s];
                }
            }
            if (px.answer.any()) {
                const auto rgb = response_.rgb(px.answer);
                colour[i] = {rgb[0], rgb[1], rgb[2]};
            }
        }
    });
    for (const std::uint64_t count : rejected) r.rejected += count;
    if (options_.on_scan_answers) {
        answers_.assign(n, colour::PixelAnswer{});
        for (const std::uint32_t i : touched.index) answers_[i] = pixels_[i].answer;
        options_.on_scan_answers(scan_, answers_);
    }

    if (!options_.raw) {
        // A pixel's pattern by the vote of its neighbours: a line's column, three rows up and down (a line is lit
        // along the column), or a dot's 3 x 3 pixels. A late or early event (jitter, a dim pixel's slow
        // photoreceptor) names the pattern before or after, and its neighbours outvote it.
        const int rx = lookup.lines() ? 0 : 1, ry = lookup.lines() ? 3 : 1;
        revoted_.resize(static_cast<std::size_t>(stripes.count));
        stripes.run([&](int stripe, int y0, int y1) {
            auto& revoted = revoted_[static_cast<std::size_t>(stripe)];
            revoted.clear();
            for (int yy = y0; yy < y1; ++yy) {
                for (const std::uint32_t i : pixels_of(yy, yy + 1)) {
                    if (best[i] < 0) continue;
                    const int xx = static_cast<int>(i) - yy * width_;
                    const int dy0 = std::max(-ry, -yy), dy1 = std::min(ry, height_ - 1 - yy);
                    const int dx0 = std::max(-rx, -xx), dx1 = std::min(rx, width_ - 1 - xx);
                    // Where every neighbour's own winner is this pixel's (or it has none), each one's count for it is
                    // its largest, so their sum is too: the pixel keeps its pattern. Most pixels; the vote is for the
                    // others.
                    bool agree = true;
                    for (int dy = dy0; dy <= dy1 && agree; ++dy) {
                        for (int dx = dx0; dx <= dx1; ++dx) {
                            const std::int16_t k = best[static_cast<std::size_t>((yy + dy) * width_ + xx + dx)];
                            agree = agree && (k < 0 || k == best[i]);
                        }
                    }
                    if (agree) continue;
                    // Votes for the patterns best - 1, best and best + 1; the pixel's own count twice.
                    std::array<int, 3> score{};
                    const auto add_votes = [&](std::size_t at) {
                        if (best[at] < 0) return;  // no depth event there (only the pass below changes best)
                        const PixelScan& px = pixels_[at];
                        for (std::size_t s = 0; s < px.k.size(); ++s) {
                            const int d = px.k[s] - best[i] + 1;
                            if (px.k[s] >= 0 && d >= 0 && d <= 2) score[static_cast<std::size_t>(d)] += px.count[s];
                        }
                    };
                    add_votes(i);
                    for (int dy = dy0; dy <= dy1; ++dy) {
                        for (int dx = dx0; dx <= dx1; ++dx) {
                            add_votes(static_cast<std::size_t>((yy + dy) * width_ + xx + dx));
                        }
                    }
                    int best_score = -1, best_k = best[i];
                    for (int k = best[i] - 1; k <= best[i] + 1; ++k) {
                        if (k < 0 || k >= patterns) continue;
                        const int sc = score[static_cast<std::size_t>(k - best[i] + 1)];
                        if (sc > best_score || (sc == best_score && k == best[i])) {
                            best_score = sc;
                            best_k = k;
                        }
                    }
                    if (best_k != best[i]) {
                        // x is no neighbour's vote: it changes now, the pattern once every pixel has voted.
                        bool ambiguous = false;
                        x[i] = lookup.lines() ? lookup.line_x(best_k, i) : lookup.dot_x(best_k, i, ambiguous);
                        revoted.emplace_back(i,
                                             std::isnan(x[i]) ? std::int16_t{-1} : static_cast<std::int16_t>(best_k));
                    }
                }
            }
        });
        for (const auto& revoted : revoted_) {
            for (const auto& [i, k] : revoted) best[i] = k;
        }
    }

    auto* const depth = r.depth.ptr<float>();
    auto* const points = r.points.ptr<cv::Vec3f>();
    auto* const temporal = r.temporal.ptr<float>();
    const bool subpixel = options_.subpixel && !options_.raw;
    stripes.run([&](int, int y0, int y1) {
        // Runs of pixels on one line along each camera row; a run's centroid and the neighbouring runs' give each
        // pixel its own projector x (written in place: a row's runs are all measured before any of its x changes).
        struct Run {
            int k = 0;
            std::uint32_t begin = 0, end = 0;  // in touched.index
            double u = 0, x = 0;
        };
        std::vector<Run> runs;
        if (subpixel) {
            for (int y = y0; y < y1; ++y) {
                runs.clear();
                const std::uint32_t row_end = touched.row_begin[static_cast<std::size_t>(y) + 1];
                for (std::uint32_t j = touched.row_begin[static_cast<std::size_t>(y)]; j < row_end;) {
                    const std::int16_t k = best[touched.index[j]];
                    if (k < 0) {
                        ++j;
                        continue;
                    }
                    Run run{k, j, j, 0, 0};
                    double w = 0;
                    // Along the run the pixels are touched, next to each other, and on one line.
                    while (run.end < row_end && best[touched.index[run.end]] == k &&
                           touched.index[run.end] == touched.index[j] + (run.end - j)) {
                        const std::uint32_t i = touched.index[run.end];
                        run.u += weight[i] * lookup.rectified(i).x();
                        run.x += weight[i] * x[i];
                        w += weight[i];
                        ++run.end;
                    }
                    run.u /= w;
                    run.x /= w;
                    runs.push_back(run);
                    j = run.end;
                }
                for (std::size_t j = 0; j < runs.size(); ++j) {
                    double slope_sum = 0;
                    int slopes = 0;
                    for (const std::size_t o : {j - 1, j + 1}) {
                        if (o >= runs.size() || std::abs(runs[o].k - runs[j].k) != 1) continue;
                        const double s = (runs[o].x - runs[j].x) / (runs[o].u - runs[j].u);
                        if (s > 0.25 && s < 4) {  // 1 on a plane facing the rig; other values: a depth edge between
                            slope_sum += s;
                            ++slopes;
                        }
                    }
                    if (slopes == 0) continue;
                    const double slope = slope_sum / slopes;
                    for (std::uint32_t m = runs[j].begin; m < runs[j].end; ++m) {
                        const std::uint32_t i = touched.index[m];
                        x[i] = static_cast<float>(runs[j].x + (lookup.rectified(i).x() - runs[j].u) * slope);
                    }
                }
            }
        }
        // The points, where the rows' x are final.
        for (const std::uint32_t i : pixels_of(y0, y1)) {
            pixels_[i].touched = false;  // the last pass that reads the scan's pixel state
            Eigen::Vector3f p;
            if (best[i] < 0 || !lookup.point(i, x[i], p)) continue;
            depth[i] = p.z();
            points[i] = {p.x(), p.y(), p.z()};
            temporal[i] = patterns > 1 ? static_cast<float>(best[i]) / static_cast<float>(patterns - 1) : 0;
        }
    });
    if (!options_.raw) {
        r.isolated =
            drop_unsupported(r.depth, r.points, r.temporal, lookup.lines() ? kLineSupport : kDotSupport, touched);
    }
    stats_.rejected += r.rejected;
    stats_.isolated += r.isolated;
    ++stats_.scans;
    last_colour_ = r.colour;
    recent_.push_back(std::move(r));
    if (recent_.size() >= static_cast<std::size_t>(options_.average_scans)) emit_frame();
}

std::uint64_t drop_unsupported(cv::Mat& depth, cv::Mat& points, cv::Mat& temporal, Support support) {
    PixelList with_depth;
    with_depth.clear(depth.rows);
    for (int y = 0; y < depth.rows; ++y) {
        const float* row = depth.ptr<float>(y);
        for (int x = 0; x < depth.cols; ++x) {
            if (row[x] > 0) with_depth.index.push_back(static_cast<std::uint32_t>(y * depth.cols + x));
        }
        with_depth.row_begin[static_cast<std::size_t>(y) + 1] = static_cast<std::uint32_t>(with_depth.index.size());
    }
    return drop_unsupported(depth, points, temporal, support, with_depth);
}

std::uint64_t drop_unsupported(cv::Mat& depth_image, cv::Mat& points, cv::Mat& temporal, Support support,
                               const PixelList& candidates) {
    // A depth that its neighbourhood (5 x 5) does not back up is noise or a pixel that took the wrong line: fewer
    // than `support.near` neighbours within 2% of it, or more than 2% from the median around it. True surfaces give
    // runs along each line.
    if (depth_image.type() != CV_32F || !depth_image.isContinuous() || !points.isContinuous() ||
        !temporal.isContinuous()) {
        throw std::invalid_argument("drop_unsupported: expected continuous images, the depth CV_32F");
    }
    const int height = depth_image.rows, width = depth_image.cols;
    auto* const depth = depth_image.ptr<float>();
    // Kept from call to call (no allocation per scan); named here, since the stripes' threads have their own.
    thread_local std::vector<std::vector<std::uint32_t>> dropped_per_stripe;
    thread_local cv::Mat1f bordered_image, far_image, nearest_image;
    thread_local PixelList with_depth_list;
    auto& dropped = dropped_per_stripe;
    cv::Mat1f &bordered = bordered_image, &far = far_image, &nearest = nearest_image;
    PixelList& with_depth = with_depth_list;
    const Stripes stripes(height);
    dropped.resize(static_cast<std::size_t>(stripes.count));
    // Each pass reads the depths as they were before it: the candidates with a depth that `drops(i, x, y)`, found
    // stripe by stripe, are emptied once every stripe is done.
    const auto drop_where = [&](auto&& drops) -> std::uint64_t {
        stripes.run([&](int stripe, int y0, int y1) {
            std::vector<std::uint32_t>& out = dropped[static_cast<std::size_t>(stripe)];
            out.clear();
            for (int y = y0; y < y1; ++y) {
                for (std::uint32_t j = candidates.row_begin[static_cast<std::size_t>(y)];
                     j < candidates.row_begin[static_cast<std::size_t>(y) + 1]; ++j) {
                    const std::uint32_t i = candidates.index[j];
                    if (depth[i] > 0 && drops(i, static_cast<int>(i) - y * width, y)) out.push_back(i);
                }
            }
        });
        std::uint64_t count = 0;
        for (const std::vector<std::uint32_t>& list : dropped) {
            for (const std::uint32_t i : list) {
                depth[i] = 0;
                points.ptr<cv::Vec3f>()[i] = {0, 0, 0};
                temporal.ptr<float>()[i] = -1;
            }
            count += list.size();
        }
        return count;
    };
    // Bordered with empty pixels, so that every neighbourhood is a whole 5 x 5 (a fixed loop the compiler unrolls).
    cv::copyMakeBorder(depth_image, bordered, 2, 2, 2, 2, cv::BORDER_CONSTANT, cv::Scalar(0));
    std::uint64_t removed = drop_where([&](std::uint32_t i, int x, int y) {
        const float z = depth[i];
        // The median m of the neighbourhood is within 2% of z (z / 1.02 <= m <= z / 0.98) exactly when at most
        // half of the depths lie below z / 1.02 and more than half at or below z / 0.98: counts, no sorting.
        const float low = z / 1.02f, high = z / 0.98f;
        int found = 0, agree = -1, below = 0, at_most = 0;  // agree: not itself
        for (int dy = 0; dy < 5; ++dy) {
            const float* near = bordered[y + dy] + x;  // rows y - 2 .. y + 2, columns x - 2 .. x + 2
            for (int dx = 0; dx < 5; ++dx) {
                // Without branches: most neighbours are empty, in no pattern a predictor could learn.
                const float d = near[dx];
                const int has = d > 0;
                found += has;
                agree += has & (std::abs(d - z) <= 0.02f * z);
                below += has & (d < low);
                at_most += has & (d <= high);
            }
        }
        return !(agree >= support.near && below <= found / 2 && at_most > found / 2);
    });
    // Then, among what is left: beside a surface 10% nearer (within three pixels), a pixel may see both, the far one
    // through the silhouette's edge (a "flying pixel"): drop it. The nearest depth around each pixel is an erosion
    // with the empty pixels counted as infinitely far (over the whole image: OpenCV's is vectorised).
    depth_image.copyTo(far);
    far.setTo(std::numeric_limits<float>::max(), depth_image <= 0);
    cv::erode(far, nearest, cv::getStructuringElement(cv::MORPH_RECT, {7, 7}));
    removed += drop_where([&](std::uint32_t i, int, int) { return nearest.ptr<float>()[i] < 0.9f * depth[i]; });
    if (support.wide == 0) return removed;
    // Last, for dots: the pixels at its depth (3%) in the 41 x 41 around it, outside the 5 x 5, found among each
    // row's depths by their column (they are in raster order); enough of them end the search.
    constexpr int kWide = 20;
    with_depth.clear(height);  // what is left, so that a row holds only what can count
    for (int y = 0; y < height; ++y) {
        for (std::uint32_t j = candidates.row_begin[static_cast<std::size_t>(y)];
             j < candidates.row_begin[static_cast<std::size_t>(y) + 1]; ++j) {
            if (depth[candidates.index[j]] > 0) with_depth.index.push_back(candidates.index[j]);
        }
        with_depth.row_begin[static_cast<std::size_t>(y) + 1] = static_cast<std::uint32_t>(with_depth.index.size());
    }
    return removed + drop_where([&](std::uint32_t i, int x, int y) {
               const float z = depth[i];
               int found = 0;
               // Rows nearest first: the search mostly ends there.
               for (int step = 0; step <= 2 * kWide && found < support.wide; ++step) {
                   const int yy = y + (step % 2 == 0 ? step / 2 : -(step + 1) / 2);
                   if (yy < 0 || yy >= height) continue;
                   const auto* const row_first =
                       with_depth.index.data() + with_depth.row_begin[static_cast<std::size_t>(yy)];
                   const auto* const row_last =
                       with_depth.index.data() + with_depth.row_begin[static_cast<std::size_t>(yy) + 1];
                   const auto row_start = static_cast<std::uint32_t>(yy * width);
                   for (const auto* c = std::lower_bound(row_first, row_last, row_start + std::max(0, x - kWide));
                        c != row_last && *c <= row_start + std::min(width - 1, x + kWide); ++c) {
                       const int dx = static_cast<int>(*c - row_start) - x;
                       if (std::abs(dx) <= 2 && std::abs(yy - y) <= 2) continue;
                       found += std::abs(depth[*c] - z) <= 0.03f * z;
                   }
               }
               return found < support.wide;
           });
}

void ScanAccumulator::emit_frame() {
    Frame f;
    f.first_scan = recent_.front().scan;
    f.last_scan = recent_.back().scan;
    f.start = recent_.front().start;
    f.end = recent_.back().end;
    f.sequence = recent_.back().sequence;
    for (const auto& r : recent_) {
        f.rejected += r.rejected;
        f.isolated += r.isolated;
    }
    if (recent_.size() == 1) {
        f.depth = recent_.front().depth;
        f.points = recent_.front().points;
        f.colour = recent_.front().colour;
        f.temporal = recent_.front().temporal;
    } else {
        // Depth: the median of the scans that have one; colour: the mean.
        const depth::DepthLookup& lookup = tagger_.lookup(f.sequence);
        f.depth = cv::Mat(height_, width_, CV_32F, cv::Scalar(0));
        f.points = cv::Mat(height_, width_, CV_32FC3, cv::Scalar::all(0));
        f.colour = cv::Mat(height_, width_, CV_32FC3, cv::Scalar::all(-1));
        f.temporal = recent_.back().temporal.clone();
        std::vector<float> values;
        for (int y = 0; y < height_; ++y) {
            for (int c = 0; c < width_; ++c) {
                values.clear();
                cv::Vec3f sum(0, 0, 0);
                int colours = 0;
                for (const auto& r : recent_) {
                    const float z = r.depth.at<float>(y, c);
                    if (z > 0) values.push_back(z);
                    const cv::Vec3f rgb = r.colour.at<cv::Vec3f>(y, c);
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
                const std::uint32_t i = static_cast<std::uint32_t>(y * width_ + c);
                const Eigen::Vector3f ray = lookup.ray(lookup.rectified(i));
                const Eigen::Vector3f p = ray * (z / ray.z());
                f.depth.at<float>(y, c) = z;
                f.points.at<cv::Vec3f>(y, c) = {p.x(), p.y(), p.z()};
            }
        }
    }
    recent_.clear();
    ++stats_.frames;
    frames_.push_back(std::move(f));
}

void ScanAccumulator::finish() {
    if (scan_ >= 0) close_scan();
    scan_ = -1;
    if (!recent_.empty()) emit_frame();
}

}  // namespace ergbd::frames
