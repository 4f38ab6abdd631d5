#include "ergbd/pattern/sequence.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <regex>
#include <set>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "yaml_file.hpp"

namespace ergbd::pattern {
namespace {

constexpr Led kColourLeds[3] = {Led::Red, Led::Green, Led::Blue};
constexpr const char* kColourLetters[3] = {"R", "G", "B"};

// The centre of the mirror nearest an orthogonal point, so that a dot is symmetric about its centre.
OrthoPoint snap_to_mirror(double x, double y) {
    const int row = std::clamp(static_cast<int>(std::floor(y)), 0, Dmd::kRows - 1);
    const int column =
        std::clamp(static_cast<int>(std::lround((x - Dmd::row_shift(row) - 1.0) / 2.0)), 0, Dmd::kColumns - 1);
    return Dmd::mirror_center(column, row);
}

bool in_dot(const Dot& d, const OrthoPoint& c) {
    const double half = d.size / 2.0;
    return std::abs(c.x - d.center.x) < half && std::abs(c.y - d.center.y) < half;
}

// The region of the DMD a spread covers, centred: [x0, x1) x [y0, y1) in orthogonal units.
struct Region {
    double x0, x1, y0, y1;
};
Region spread_region(Spread spread) {
    const double f = spread_fraction(spread);
    const double w = f * Dmd::kOrthoWidth;
    const double h = f * Dmd::kOrthoHeight;
    return {(Dmd::kOrthoWidth - w) / 2, (Dmd::kOrthoWidth + w) / 2, (Dmd::kOrthoHeight - h) / 2,
            (Dmd::kOrthoHeight + h) / 2};
}

void layout_lines(const SequenceSpec& spec, Sequence& seq) {
    const int n = spec.count;
    const int w = spec.line_width;  // ranges checked by check_inputs(): no product below can overflow
    if (spec.region) {
        // Exactly from the first column to the last: the gaps differ by a column at most.
        const auto [a, b] = *spec.region;
        if (a < 0 || b >= Dmd::kColumns || b < a) {
            throw SequenceError(fmt::format("region [{}, {}]: expected first <= last within the DMD's columns 0 to {}",
                                            a, b, Dmd::kColumns - 1));
        }
        if (b - a + 1 < n * w) {
            throw SequenceError(fmt::format("region [{}, {}] holds {} columns, fewer than {} lines of {} ({})", a, b,
                                            b - a + 1, n, w, n * w));
        }
        for (int m = 0; m < n; ++m) {
            const int start =
                n > 1 ? a + static_cast<int>(std::lround(static_cast<double>(m) * (b - a + 1 - w) / (n - 1))) : a;
            seq.lines.push_back({start, w});
        }
        seq.coverage_percentage = 100.0 * n * w / (b - a + 1);
        return;
    }
    int gap = 0;
    if (spec.line_gap) {
        gap = *spec.line_gap;
    } else if (n > 1) {
        const double room = spread_fraction(spec.spread) * Dmd::kColumns - n * w;
        gap = std::max(0, static_cast<int>(std::lround(room / (n - 1))));
    }
    const std::int64_t span = std::int64_t{n} * w + std::int64_t{n - 1} * gap;
    const std::int64_t start = spec.first_column.value_or(static_cast<int>((Dmd::kColumns - span) / 2));
    if (start < 0 || start + span > Dmd::kColumns) {
        throw SequenceError(fmt::format(
            "{} lines of {} columns with gaps of {} span columns {} to {}: the DMD has columns 0 to {} ({} too many)",
            n, w, gap, start, start + span - 1, Dmd::kColumns - 1, std::max(-start, start + span - Dmd::kColumns)));
    }
    for (int m = 0; m < n; ++m) seq.lines.push_back({static_cast<int>(start) + m * (w + gap), w});
    seq.coverage_percentage = 100.0 * static_cast<double>(n * w) / static_cast<double>(span);
}

void layout_dots(const SequenceSpec& spec, Sequence& seq) {
    const int n = spec.count;
    const int s = spec.dot_size;
    const Region r = spread_region(spec.spread);
    if (spec.depth_kind == PatternKind::Dots) {
        // Rows of dot positions 2s apart (so that a rectified camera row meets one row of dots), positions dx
        // apart along them, and position i of row j to pattern (i + j) mod n. With dx the spread's width / n, each
        // pattern has one dot per row, and its dots of neighbouring rows step one position along (a diagonal of
        // slope 2s / dx): another dot of the pattern is on a nearly horizontal line only n - k positions away, k
        // rows down, at a slope of 2s k / (dx (n - k)): epipolar lines tilted less than that meet one dot of their
        // pattern whatever the depth (9 degrees within 810 DMD units for M3D45).
        const double dx = spec.dot_pitch ? static_cast<double>(*spec.dot_pitch) : std::max(2.0 * s, (r.x1 - r.x0) / n);
        if (dx < s || dx > 4 * Dmd::kOrthoWidth) {
            throw SequenceError(
                fmt::format("dot_pitch {}: expected from the dot size ({}) to {}", dx, s, 4 * Dmd::kOrthoWidth));
        }
        seq.dots.assign(static_cast<std::size_t>(n), {});
        int j = 0;
        for (double y = r.y0 + s / 2.0; y < r.y1 - s / 2.0; y += 2.0 * s, ++j) {
            int i = 0;
            for (double x = r.x0 + s / 2.0; x <= r.x1 - s / 2.0; x += dx, ++i) {
                const auto m = static_cast<std::size_t>((i + j) % n);
                seq.dots[m].push_back({snap_to_mirror(x, y), s});
            }
        }
    } else {
        std::mt19937_64 rng(spec.random_seed);
        auto uniform = [&rng](double lo, double hi) {
            return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
        };
        for (int m = 0; m < n; ++m) {
            std::vector<Dot> set;
            for (int k = 0; k < spec.random_dots; ++k) {
                set.push_back(
                    {snap_to_mirror(uniform(r.x0 + s / 2.0, r.x1 - s / 2.0), uniform(r.y0 + s / 2.0, r.y1 - s / 2.0)),
                     s});
            }
            seq.dots.push_back(std::move(set));
        }
    }
    for (std::size_t m = 0; m < seq.dots.size(); ++m) {
        if (seq.dots[m].empty()) {
            throw SequenceError(
                fmt::format("depth pattern {} has no dot: a dot of {} units does not fit the {} spread "
                            "({:.0f} x {:.0f} units)",
                            m + 1, s, spread_name(spec.spread), r.x1 - r.x0, r.y1 - r.y0));
        }
    }
    // Coverage: the mirrors lit at some time in the scan (each covers 2 square units) over the region's area.
    std::vector<unsigned char> lit(static_cast<std::size_t>(Dmd::kColumns) * Dmd::kRows, 0);
    for (const auto& set : seq.dots) {
        for (const Dot& d : set) {
            for (int row = static_cast<int>(d.center.y) - s; row <= static_cast<int>(d.center.y) + s; ++row) {
                for (int col = static_cast<int>(d.center.x / 2) - s; col <= static_cast<int>(d.center.x / 2) + s;
                     ++col) {
                    if (Dmd::contains(col, row) && in_dot(d, Dmd::mirror_center(col, row))) {
                        lit[static_cast<std::size_t>(row) * Dmd::kColumns + static_cast<std::size_t>(col)] = 1;
                    }
                }
            }
        }
    }
    const auto on = static_cast<double>(std::count(lit.begin(), lit.end(), 1));
    seq.coverage_percentage = 100.0 * 2.0 * on / ((r.x1 - r.x0) * (r.y1 - r.y0));
}

Pattern make_pattern(std::string label, Role role, PatternKind kind, int depth_index, Led led, int exposure, int gap) {
    return {std::move(label), role, kind, depth_index, led, exposure, exposure + gap};
}

void build_patterns(const SequenceSpec& spec, Sequence& seq) {
    const int id_exposure = spec.id_exposure_us.value_or(default_id_exposure_us(spec.mode));
    const int e = spec.exposure_us;
    const int g = spec.gap_us;
    seq.patterns.push_back(make_pattern("ID", Role::Id, PatternKind::Blank, -1, Led::White, id_exposure, g));
    const int code = spec.code_exposure_us.value_or(code_exposure_for(variant_code(spec)));
    if (code > 0) seq.patterns.push_back(make_pattern("CODE", Role::Id, PatternKind::Blank, -1, Led::White, code, g));
    const bool has_depth = spec.mode >= 2;
    if (has_depth && spec.mode != 4) {
        for (int m = 0; m < spec.count; ++m) {
            seq.patterns.push_back(
                make_pattern(fmt::format("D{}", m + 1), Role::Depth, spec.depth_kind, m, spec.depth_led, e, g));
        }
    }
    if (spec.mode == 4) {
        for (int c = 0; c < 3; ++c) {
            for (int m = 0; m < spec.count; ++m) {
                seq.patterns.push_back(make_pattern(fmt::format("D{}{}", m + 1, kColourLetters[c]), Role::Depth,
                                                    spec.depth_kind, m, kColourLeds[c], e, g));
            }
        }
    }
    if (spec.mode == 1 || spec.mode == 3) {
        const PatternKind colour = spec.colour_kind.value_or(PatternKind::Solid);
        if (colour != PatternKind::Solid && colour != PatternKind::DepthUnion && colour != PatternKind::Mask) {
            throw SequenceError(
                "the colour patterns are 'solid', 'depth' (every depth line or dot at once) or 'masks'");
        }
        if (spec.mode == 1 && colour == PatternKind::DepthUnion) {
            throw SequenceError("mode 1 has no depth patterns for its colour patterns to show: use 'solid'");
        }
        for (int c = 0; c < 3; ++c) {
            if (colour != PatternKind::Mask) {
                seq.patterns.push_back(make_pattern(kColourLetters[c], Role::Colour, colour, -1, kColourLeds[c], e,
                                                    spec.colour_gap_us.value_or(g)));
                continue;
            }
            // A colour's masks one after the other: each pixel's light rises from dark in its own mask's pattern,
            // and a mask's OFF answers fall in the next mask's pattern, where its own pixels are dark.
            for (int k = 0; k < spec.masks; ++k) {
                Pattern p = make_pattern(fmt::format("{}{}", kColourLetters[c], k + 1), Role::Colour, colour, -1,
                                         kColourLeds[c], e, spec.colour_gap_us.value_or(g));
                p.mask_index = k;
                seq.patterns.push_back(std::move(p));
            }
        }
    } else if (spec.colour_kind) {
        throw SequenceError(
            fmt::format("mode {} has no colour patterns of its own: 'colour' applies to modes 1 and 3", spec.mode));
    }
    for (const auto& override_entry : spec.overrides) {
        const std::string& label = override_entry.first;  // not a structured binding: clang 14 cannot capture one
        const auto& o = override_entry.second;
        auto it =
            std::find_if(seq.patterns.begin(), seq.patterns.end(), [&](const Pattern& p) { return p.label == label; });
        if (it == seq.patterns.end()) {
            throw SequenceError(fmt::format("override for '{}': the sequence has no pattern of that name", label));
        }
        if (o.exposure_us) {
            it->period_us = *o.exposure_us + (it->period_us - it->exposure_us);  // its own dark time kept
            it->exposure_us = *o.exposure_us;
        }
        if (o.period_us) it->period_us = *o.period_us;
        if (o.led) it->led = *o.led;
    }
}

// The number of patterns a mode, count and colour make.
int pattern_count(int mode, int count, int colour_patterns) {
    switch (mode) {
        case 1:
            return 1 + colour_patterns;
        case 2:
            return 1 + count;
        case 3:
            return 1 + count + colour_patterns;
        default:
            return 1 + 3 * count;
    }
}

// Ranges first, so that no layout arithmetic can overflow and no huge request does work before it is refused.
void check_inputs(const SequenceSpec& spec) {
    using L = Dlpc350Limits;
    auto in = [](std::string_view what, std::int64_t v, std::int64_t lo, std::int64_t hi) {
        if (v < lo || v > hi) throw SequenceError(fmt::format("{} {}: expected {} to {}", what, v, lo, hi));
    };
    if (spec.mode < 1 || spec.mode > 4) throw SequenceError(fmt::format("mode {} is not 1, 2, 3 or 4", spec.mode));
    const bool masked = spec.colour_kind == PatternKind::Mask;
    if (masked) {
        in("masks", spec.masks, 2, 64);
        in("mask_block", spec.mask_block, 1, Dmd::kColumns);
    }
    const int colour_patterns = masked ? 3 * spec.masks : 3;
    if (spec.mode >= 2) {
        in("count", spec.count, 1, L::kMaxVarExpLutEntries);
        const int patterns = pattern_count(spec.mode, spec.count, colour_patterns);
        if (patterns > L::kMaxVarExpLutEntries) {
            throw SequenceError(fmt::format(
                "mode {} with {} depth patterns makes {} patterns: the DLPC350's pattern LUT "
                "holds {} ({} too many)",
                spec.mode, spec.count, patterns, L::kMaxVarExpLutEntries, patterns - L::kMaxVarExpLutEntries));
        }
        in("line_width", spec.line_width, 1, Dmd::kColumns);
        if (spec.line_gap) in("line_gap", *spec.line_gap, 0, Dmd::kColumns);
        if (spec.first_column) in("first_column", *spec.first_column, 0, Dmd::kColumns - 1);
        if (spec.region && (spec.line_gap || spec.first_column)) {
            throw SequenceError("'region' sets the first column and the gap: give it, or line_gap and first_column");
        }
        in("dot_size", spec.dot_size, 2, Dmd::kRows);
        if (spec.dot_size % 2 != 0) throw SequenceError(fmt::format("dot_size {} must be even", spec.dot_size));
        if (spec.depth_kind == PatternKind::RandomDots) {
            in("random_dots", spec.random_dots, 1, 100'000);
            in("random_dots x count", std::int64_t{spec.random_dots} * spec.count, 1, 2'000'000);
        }
    }
    in("exposure_us", spec.exposure_us, 1, L::kMaxTimeUs);
    if (spec.id_exposure_us) in("id_exposure_us", *spec.id_exposure_us, 1, L::kMaxTimeUs);
    if (spec.code_exposure_us) in("code_exposure_us", *spec.code_exposure_us, 0, L::kMaxTimeUs);
    in("gap_us", spec.gap_us, 0, L::kMaxTimeUs);
    if (spec.colour_gap_us) in("colour_gap_us", *spec.colour_gap_us, 0, L::kMaxTimeUs);
    if (spec.led_current) {
        for (std::size_t c = 0; c < 3; ++c) in(fmt::format("led_current {}", "RGB"[c]), (*spec.led_current)[c], 0, 255);
    }
    for (const auto& [label, o] : spec.overrides) {
        if (o.exposure_us) in(fmt::format("{} exposure_us", label), *o.exposure_us, 1, L::kMaxTimeUs);
        if (o.period_us) in(fmt::format("{} period_us", label), *o.period_us, 1, 2 * L::kMaxTimeUs);
    }
}

// A sequence of more images than the controller preloads must show each image for as long as the next takes to
// load (Dlpc350Limits::kImageLoadUs).
void check_image_loads(const Sequence& seq) {
    using L = Dlpc350Limits;
    const int images = seq.image_count();
    if (images <= L::kPreloadedImages) return;
    // The runs of patterns on one image, in projection order; the scan repeats, so the last run joins the first.
    std::vector<std::pair<int, std::int64_t>> runs;  // image, how long it shows
    for (std::size_t p = 0; p < seq.patterns.size(); ++p) {
        const int image = seq.planes[p] / L::kPatternsPerImage;
        if (runs.empty() || runs.back().first != image) runs.emplace_back(image, 0);
        runs.back().second += seq.patterns[p].period_us;
    }
    if (runs.size() > 1 && runs.front().first == runs.back().first) {
        runs.front().second += runs.back().second;
        runs.pop_back();
    }
    const auto shortest =
        std::min_element(runs.begin(), runs.end(), [](auto& a, auto& b) { return a.second < b.second; });
    if (shortest->second >= L::kImageLoadUs) return;
    throw SequenceError(fmt::format(
        "{} shows {} distinct 1-bit planes: {} flash images of {}. The DLPC350 holds {} images loaded ({} planes); "
        "with more, each image loads from flash while the one before it shows, up to {} ms, but image {} shows for "
        "{:.2f} ms a scan. What fits: at most {} planes (such as 45 lines with the ID and the colours), or patterns "
        "long enough that each image shows for {} ms",
        seq.name, seq.plane_count(), images, L::kPatternsPerImage, L::kPreloadedImages,
        L::kPreloadedImages * L::kPatternsPerImage, L::kImageLoadUs / 1000, shortest->first + 1,
        static_cast<double>(shortest->second) / 1000.0, L::kPreloadedImages * L::kPatternsPerImage,
        L::kImageLoadUs / 1000));
}

void check_limits(const Sequence& seq) {
    using L = Dlpc350Limits;
    for (const Pattern& p : seq.patterns) {
        if (p.exposure_us < L::kMinExposure1BitUs) {
            throw SequenceError(
                fmt::format("pattern {}: exposure {} us is {} us below the DLPC350's minimum of {} us "
                            "for 1-bit patterns",
                            p.label, p.exposure_us, L::kMinExposure1BitUs - p.exposure_us, L::kMinExposure1BitUs));
        }
        const int dark = p.period_us - p.exposure_us;
        if (dark < 0 || (dark > 0 && dark < L::kMinDarkGapUs)) {
            throw SequenceError(fmt::format(
                "pattern {}: period {} us and exposure {} us: the DLPC350 needs the period equal to the exposure or "
                "at least {} us longer ({} us short)",
                p.label, p.period_us, p.exposure_us, L::kMinDarkGapUs, dark < 0 ? -dark : L::kMinDarkGapUs - dark));
        }
    }
    // Only the ID may look like an ID: the sequencer tells the mode from the pulse width, so every other pattern
    // keeps clear of every mode's ID, and the ID of this one keeps clear of the other modes' IDs.
    const int id = seq.id_exposure_us();
    std::vector<std::pair<int, std::string>> ids{{id, fmt::format("the ID ({} us)", id)}};
    for (int mode = 1; mode <= 4; ++mode) {
        if (mode != seq.spec.mode) {
            ids.emplace_back(default_id_exposure_us(mode),
                             fmt::format("mode {}'s ID ({} us)", mode, default_id_exposure_us(mode)));
            const int d = std::abs(default_id_exposure_us(mode) - id);
            if (d < kMinIdSeparationUs) {
                throw SequenceError(
                    fmt::format("the ID exposure {} us is within {} us of mode {}'s ID ({} us): the "
                                "sequencer could not tell the modes apart (needs {} us)",
                                id, d, mode, default_id_exposure_us(mode), kMinIdSeparationUs));
            }
        }
    }
    for (std::size_t i = 1; i < seq.patterns.size(); ++i) {
        const Pattern& p = seq.patterns[i];
        for (const auto& [exposure, what] : ids) {
            const int d = std::abs(p.exposure_us - exposure);
            if (d < kMinIdSeparationUs) {
                throw SequenceError(
                    fmt::format("pattern {}'s exposure {} us is within {} us of {}: the sequencer "
                                "tells IDs by pulse width and needs {} us",
                                p.label, p.exposure_us, d, what, kMinIdSeparationUs));
            }
        }
    }
}

}  // namespace

int variant_code(const SequenceSpec& spec) {
    const int gap = spec.gap_us > 0 ? 1 : 0;
    const int kind = spec.depth_kind == PatternKind::Dots ? 1 : spec.depth_kind == PatternKind::RandomDots ? 2 : 0;
    const int spread = spec.spread == Spread::Wide ? 1 : spec.spread == Spread::Dense ? 2 : 0;
    const int colour = spec.colour_kind == PatternKind::DepthUnion ? 1 : spec.colour_kind == PatternKind::Mask ? 2 : 0;
    if (spec.mode == 1) return 9 * gap + 18 * colour;
    return kind + 3 * spread + 9 * gap + 18 * colour;
}

std::string_view led_name(Led led) {
    switch (led) {
        case Led::Off:
            return "off";
        case Led::Red:
            return "red";
        case Led::Green:
            return "green";
        case Led::Blue:
            return "blue";
        case Led::White:
            return "white";
    }
    return "?";
}

std::string_view kind_name(PatternKind kind) {
    switch (kind) {
        case PatternKind::Blank:
            return "blank";
        case PatternKind::Solid:
            return "solid";
        case PatternKind::Lines:
            return "lines";
        case PatternKind::Dots:
            return "dots";
        case PatternKind::RandomDots:
            return "random-dots";
        case PatternKind::DepthUnion:
            return "depth";
        case PatternKind::Mask:
            return "masks";
    }
    return "?";
}

std::string_view spread_name(Spread spread) {
    switch (spread) {
        case Spread::Wide:
            return "wide";
        case Spread::Normal:
            return "normal";
        case Spread::Dense:
            return "dense";
    }
    return "?";
}

double spread_fraction(Spread spread) {
    switch (spread) {
        case Spread::Wide:
            return 0.9;
        case Spread::Normal:
            return 0.6;
        case Spread::Dense:
            return 0.3;
    }
    return 0.6;
}

std::vector<TriggerEdge> Sequence::trigger_edges(timestamp_us t0, int scans) const {
    std::vector<TriggerEdge> edges;
    edges.reserve(patterns.size() * 2 * static_cast<std::size_t>(std::max(scans, 0)));
    timestamp_us t = t0;
    for (int s = 0; s < scans; ++s) {
        for (std::size_t p = 0; p < patterns.size(); ++p) {
            edges.push_back({t, true, static_cast<int>(p)});
            edges.push_back({t + patterns[p].exposure_us, false, static_cast<int>(p)});
            t += patterns[p].period_us;
        }
    }
    return edges;
}

int Sequence::depth_pattern(int m) const {
    for (std::size_t p = 0; p < patterns.size(); ++p) {
        if (patterns[p].role == Role::Depth && patterns[p].depth_index == m) return static_cast<int>(p);
    }
    return -1;
}

bool Sequence::mirror_on(int p, int column, int row) const {
    if (!Dmd::contains(column, row)) return false;
    const Pattern& pattern = patterns.at(static_cast<std::size_t>(p));
    auto depth_on = [&](int m) {
        if (!lines.empty()) {
            const Line& l = lines[static_cast<std::size_t>(m)];
            return column >= l.first_column && column < l.first_column + l.width;
        }
        const OrthoPoint c = Dmd::mirror_center(column, row);
        const auto& set = dots[static_cast<std::size_t>(m)];
        return std::any_of(set.begin(), set.end(), [&](const Dot& d) { return in_dot(d, c); });
    };
    switch (pattern.kind) {
        case PatternKind::Blank:
            return false;
        case PatternKind::Solid:
            return true;
        case PatternKind::Lines:
        case PatternKind::Dots:
        case PatternKind::RandomDots:
            return depth_on(pattern.depth_index);
        case PatternKind::DepthUnion:
            for (int m = 0; m < spec.count; ++m) {
                if (depth_on(m)) return true;
            }
            return false;
        case PatternKind::Mask:
            return mask_of(column, row) == pattern.mask_index;
    }
    return false;
}

int Sequence::mask_of(int column, int row) const {
    const int bx = column / spec.mask_block;
    const int by = row / (2 * spec.mask_block);
    return (bx + 3 * by) % spec.masks;
}

std::vector<int> plane_of_patterns(const std::vector<Pattern>& patterns) {
    // By what each shows, not by rendering it.
    std::map<std::pair<PatternKind, int>, int> plane_of;
    std::vector<int> planes;
    for (const Pattern& p : patterns) {
        const bool whole = p.kind == PatternKind::Blank || p.kind == PatternKind::Solid ||
                           p.kind == PatternKind::DepthUnion;  // the same mirrors whatever the depth index
        const auto key = std::pair{p.kind, whole ? -1 : p.kind == PatternKind::Mask ? p.mask_index : p.depth_index};
        planes.push_back(plane_of.emplace(key, static_cast<int>(plane_of.size())).first->second);
    }
    return planes;
}

std::array<double, 3> Sequence::led_scale() const {
    std::array<double, 3> scale{1, 1, 1};
    if (spec.led_current) {
        for (std::size_t c = 0; c < 3; ++c) scale[c] = (*spec.led_current)[c] / double(kDefaultLedCurrent[c]);
    }
    return scale;
}

int Sequence::plane_count() const {
    return planes.empty() ? 0 : *std::max_element(planes.begin(), planes.end()) + 1;
}

int Sequence::image_count() const {
    return (plane_count() + Dlpc350Limits::kPatternsPerImage - 1) / Dlpc350Limits::kPatternsPerImage;
}

Sequence make_sequence(const SequenceSpec& spec) {
    check_inputs(spec);
    Sequence seq;
    seq.spec = spec;
    if (spec.mode == 1) seq.spec.count = 0;
    seq.name = spec.name.empty() ? "custom" : spec.name;
    if (seq.spec.mode >= 2) {
        switch (spec.depth_kind) {
            case PatternKind::Lines:
                layout_lines(seq.spec, seq);
                break;
            case PatternKind::Dots:
            case PatternKind::RandomDots:
                layout_dots(seq.spec, seq);
                break;
            default:
                throw SequenceError(
                    fmt::format("depth patterns are lines, dots or random-dots, not {}", kind_name(spec.depth_kind)));
        }
    }
    build_patterns(seq.spec, seq);
    seq.planes = plane_of_patterns(seq.patterns);
    for (const Pattern& p : seq.patterns) seq.duration_us += p.period_us;
    check_limits(seq);
    check_image_loads(seq);
    return seq;
}

SequenceSpec parse_sequence_name(std::string_view name) {
    static const std::regex re(
        R"(M([1-4])(?:([LDR])([0-9]{1,3}))?(?:-(wide|normal|dense))?(?:-masks([0-9]{1,2}))?(-gap)?)",
        std::regex::icase);
    std::cmatch m;
    const std::string text(name);
    if (!std::regex_match(text.c_str(), m, re)) {
        throw SequenceError(fmt::format(
            "'{}' is not a sequence name: expected M1, or M2..M4 with L (lines), D (dots) or R (random dots) and a "
            "count, such as M3L45 or M4L23-dense, then optionally -masksK (colour in K masks) and -gap "
            "(M3L23-masks8-gap)",
            name));
    }
    SequenceSpec spec;
    spec.name = text;
    spec.mode = m[1].str()[0] - '0';
    if (m[2].matched) {
        if (spec.mode == 1) throw SequenceError(fmt::format("'{}': mode 1 is colour only, it has no depth part", name));
        const char k = static_cast<char>(std::toupper(m[2].str()[0]));
        spec.depth_kind = k == 'L' ? PatternKind::Lines : k == 'D' ? PatternKind::Dots : PatternKind::RandomDots;
        spec.count = std::stoi(m[3].str());
    } else if (spec.mode != 1) {
        throw SequenceError(
            fmt::format("'{}': mode {} needs its depth part, such as M{}L23", name, spec.mode, spec.mode));
    }
    if (m[4].matched) {
        std::string s = m[4].str();
        std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
        spec.spread = s == "wide" ? Spread::Wide : s == "dense" ? Spread::Dense : Spread::Normal;
    }
    if (m[5].matched) {
        if (spec.mode != 1 && spec.mode != 3) {
            throw SequenceError(fmt::format("'{}': only modes 1 and 3 have colour patterns to mask", name));
        }
        spec.colour_kind = PatternKind::Mask;
        spec.masks = std::stoi(m[5].str());
        spec.colour_gap_us = kMaskDrainGapUs;
    }
    // The shortest dark gap after each pattern: dim pixels, which answer a pattern up to a pattern's length late,
    // then answer within their own pattern's window (docs/sequences.md).
    if (m[6].matched) spec.gap_us = Dlpc350Limits::kMinDarkGapUs;
    return spec;
}

namespace {

Led parse_led(const std::string& v, const std::string& where) {
    for (const Led l : {Led::Off, Led::Red, Led::Green, Led::Blue, Led::White}) {
        if (v == led_name(l)) return l;
    }
    throw SequenceError(fmt::format("{}: LED '{}': expected red, green, blue, white or off", where, v));
}

PatternKind parse_kind(const std::string& v, const std::string& where) {
    for (const PatternKind k : {PatternKind::Lines, PatternKind::Dots, PatternKind::RandomDots, PatternKind::Solid,
                                PatternKind::DepthUnion, PatternKind::Mask}) {
        if (v == kind_name(k)) return k;
    }
    throw SequenceError(
        fmt::format("{}: pattern kind '{}': expected lines, dots, random-dots, solid, depth or masks", where, v));
}

}  // namespace

SequenceSpec load_sequence_file(const std::filesystem::path& path) {
    const std::string file = path.string();
    const YAML::Node root = detail::load_yaml(path, "sequence file");
    if (!root.IsMap()) throw SequenceError(fmt::format("{}: expected a map of keys such as 'mode: 3'", file));
    SequenceSpec spec;
    spec.name = path.stem().string();
    static const std::set<std::string> kKeys{"name",        "mode",       "depth",       "count",
                                             "spread",      "line_width", "line_gap",    "first_column",
                                             "dot_size",    "dot_pitch",  "random_dots", "random_seed",
                                             "colour",      "depth_led",  "exposure_us", "id_exposure_us",
                                             "gap_us",      "overrides",  "region",      "code_exposure_us",
                                             "led_current", "masks",      "mask_block",  "colour_gap_us"};
    for (const auto& kv : root) {
        if (!kv.first.IsScalar()) {
            throw SequenceError(fmt::format("{}: line {}: expected a key such as 'mode', not a list or map", file,
                                            kv.first.Mark().line + 1));
        }
        const std::string key = kv.first.Scalar();
        const std::string where = fmt::format("{}: line {}: '{}'", file, kv.first.Mark().line + 1, key);
        if (!kKeys.contains(key)) {
            throw SequenceError(fmt::format(
                "{}: unknown key (expected one of mode, depth, count, spread, "
                "line_width, line_gap, first_column, region, dot_size, dot_pitch, "
                "random_dots, random_seed, colour, masks, mask_block, colour_gap_us, depth_led, exposure_us, "
                "id_exposure_us, code_exposure_us, gap_us, led_current, overrides, name)",
                where));
        }
        try {
            const YAML::Node& v = kv.second;
            if (key == "name") spec.name = v.as<std::string>();
            if (key == "mode") spec.mode = v.as<int>();
            if (key == "depth") spec.depth_kind = parse_kind(v.as<std::string>(), where);
            if (key == "count") spec.count = v.as<int>();
            if (key == "masks") spec.masks = v.as<int>();
            if (key == "mask_block") spec.mask_block = v.as<int>();
            if (key == "colour_gap_us") spec.colour_gap_us = v.as<int>();
            if (key == "spread") {
                const auto s = v.as<std::string>();
                if (s != "wide" && s != "normal" && s != "dense") {
                    throw SequenceError(fmt::format("{}: '{}': expected wide, normal or dense", where, s));
                }
                spec.spread = s == "wide" ? Spread::Wide : s == "dense" ? Spread::Dense : Spread::Normal;
            }
            if (key == "line_width") spec.line_width = v.as<int>();
            if (key == "line_gap") spec.line_gap = v.as<int>();
            if (key == "first_column") spec.first_column = v.as<int>();
            if (key == "region") {
                if (!v.IsSequence() || v.size() != 2) {
                    throw SequenceError(fmt::format("{}: expected [first column, last column]", where));
                }
                spec.region = std::pair{v[0].as<int>(), v[1].as<int>()};
            }
            if (key == "dot_size") spec.dot_size = v.as<int>();
            if (key == "dot_pitch") spec.dot_pitch = v.as<int>();
            if (key == "random_dots") spec.random_dots = v.as<int>();
            if (key == "random_seed") spec.random_seed = v.as<std::uint64_t>();
            if (key == "colour") spec.colour_kind = parse_kind(v.as<std::string>(), where);
            if (key == "depth_led") spec.depth_led = parse_led(v.as<std::string>(), where);
            if (key == "exposure_us") spec.exposure_us = v.as<int>();
            if (key == "id_exposure_us") spec.id_exposure_us = v.as<int>();
            if (key == "code_exposure_us") spec.code_exposure_us = v.as<int>();
            if (key == "gap_us") spec.gap_us = v.as<int>();
            if (key == "led_current") {
                if (!v.IsSequence() || v.size() != 3) {
                    throw SequenceError(fmt::format("{}: expected [red, green, blue], each 0 to 255", where));
                }
                spec.led_current = std::array{v[0].as<int>(), v[1].as<int>(), v[2].as<int>()};
            }
            if (key == "overrides") {
                if (!v.IsMap())
                    throw SequenceError(fmt::format("{}: expected a map such as 'D1: {{exposure_us: 500}}'", where));
                for (const auto& o : v) {
                    if (!o.second.IsMap()) {
                        throw SequenceError(fmt::format("{}: '{}': expected a map of exposure_us, period_us and led",
                                                        where, o.first.as<std::string>()));
                    }
                    SequenceSpec::Override ov;
                    for (const auto& f : o.second) {
                        const std::string fk = f.first.as<std::string>();
                        if (fk == "exposure_us") {
                            ov.exposure_us = f.second.as<int>();
                        } else if (fk == "period_us") {
                            ov.period_us = f.second.as<int>();
                        } else if (fk == "led") {
                            ov.led = parse_led(f.second.as<std::string>(), where);
                        } else {
                            throw SequenceError(
                                fmt::format("{}: override key '{}': expected exposure_us, period_us "
                                            "or led",
                                            where, fk));
                        }
                    }
                    spec.overrides[o.first.as<std::string>()] = ov;
                }
            }
        } catch (const YAML::Exception& e) {
            throw SequenceError(fmt::format("{}: {}", where, e.msg));
        }
    }
    return spec;
}

SequenceSpec sequence_spec_from_argument(const std::string& name_or_path) {
    try {
        return parse_sequence_name(name_or_path);
    } catch (const SequenceError&) {
        const std::filesystem::path path(name_or_path);
        std::error_code ec;
        const bool looks_like_a_file =
            path.has_parent_path() || path.extension() == ".yaml" || path.extension() == ".yml";
        if (std::filesystem::exists(path, ec) || looks_like_a_file) return load_sequence_file(path);
        throw;
    }
}

}  // namespace ergbd::pattern
