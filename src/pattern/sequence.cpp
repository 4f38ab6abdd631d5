#include "ergbd/pattern/sequence.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <regex>
#include <set>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

namespace ergbd::pattern {
namespace {

constexpr Led kColourLeds[3] = {Led::Red, Led::Green, Led::Blue};
constexpr const char* kColourLetters[3] = {"R", "G", "B"};

// The centre of the mirror nearest an orthogonal point, so that a dot is symmetric about its centre.
OrthoPoint snap_to_mirror(double x, double y) {
    const int row = std::clamp(static_cast<int>(std::floor(y)), 0, Dmd::kRows - 1);
    const int column = std::clamp(static_cast<int>(std::lround((x - (row & 1) - 1.0) / 2.0)), 0, Dmd::kColumns - 1);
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
    const int w = spec.line_width;
    if (w < 1) throw SequenceError(fmt::format("line_width {} must be at least 1 DMD column", w));
    int gap = 0;
    std::optional<int> first = spec.first_column;
    if (spec.region) {
        const auto [a, b] = *spec.region;
        if (b < a) throw SequenceError(fmt::format("region [{}, {}]: the last column is before the first", a, b));
        if (b - a + 1 < n * w) {
            throw SequenceError(fmt::format("region [{}, {}] holds {} columns, fewer than {} lines of {} ({})", a, b,
                                            b - a + 1, n, w, n * w));
        }
        first = a;
        gap = n > 1 ? (b - a + 1 - n * w) / (n - 1) : 0;
    } else if (spec.line_gap) {
        gap = *spec.line_gap;
        if (gap < 0) throw SequenceError(fmt::format("line_gap {} must not be negative", gap));
    } else if (n > 1) {
        const double room = spread_fraction(spec.spread) * Dmd::kColumns - n * w;
        gap = std::max(0, static_cast<int>(std::lround(room / (n - 1))));
    }
    const int span = n * w + (n - 1) * gap;
    const int start = first.value_or((Dmd::kColumns - span) / 2);
    if (start < 0 || start + span > Dmd::kColumns) {
        throw SequenceError(fmt::format(
            "{} lines of {} columns with gaps of {} span columns {} to {}: the DMD has columns 0 to {} ({} too many)",
            n, w, gap, start, start + span - 1, Dmd::kColumns - 1, std::max(-start, start + span - Dmd::kColumns)));
    }
    for (int m = 0; m < n; ++m) seq.lines.push_back({start + m * (w + gap), w});
    seq.coverage_percentage = 100.0 * n * w / span;
}

void layout_dots(const SequenceSpec& spec, Sequence& seq) {
    const int n = spec.count;
    const int s = spec.dot_size;
    if (s < 2 || s % 2 != 0) throw SequenceError(fmt::format("dot_size {} must be even and at least 2", s));
    const Region r = spread_region(spec.spread);
    if (spec.depth_kind == PatternKind::Dots) {
        // The n patterns shift one grid through kx x ky offsets, so that together they tile a grid kx (ky) times
        // finer: one dot pattern is sparse enough to tell its dots apart, the scan is dense.
        const int kx = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
        const int ky = (n + kx - 1) / kx;
        const int pitch = spec.dot_pitch.value_or(2 * s * std::max(kx, ky));
        if (pitch < s) throw SequenceError(fmt::format("dot_pitch {} is below the dot size {}", pitch, s));
        for (int m = 0; m < n; ++m) {
            const double ox = (m % kx) * static_cast<double>(pitch) / kx;
            const double oy = (m / kx) * static_cast<double>(pitch) / ky;
            std::vector<Dot> set;
            for (double y = r.y0 + s / 2.0 + oy; y < r.y1 - s / 2.0; y += pitch) {
                for (double x = r.x0 + s / 2.0 + ox; x < r.x1 - s / 2.0; x += pitch) {
                    set.push_back({snap_to_mirror(x, y), s});
                }
            }
            seq.dots.push_back(std::move(set));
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
    // Coverage: mirrors lit over the scan (each mirror covers 2 square units) over the region's area.
    std::size_t lit = 0;
    for (std::size_t m = 0; m < seq.dots.size(); ++m) {
        std::set<std::pair<int, int>> on;
        for (const Dot& d : seq.dots[m]) {
            for (int row = static_cast<int>(d.center.y) - s; row <= static_cast<int>(d.center.y) + s; ++row) {
                for (int col = static_cast<int>(d.center.x / 2) - s; col <= static_cast<int>(d.center.x / 2) + s;
                     ++col) {
                    if (Dmd::contains(col, row) && in_dot(d, Dmd::mirror_center(col, row))) on.insert({col, row});
                }
            }
        }
        lit += on.size();
    }
    seq.coverage_percentage = 100.0 * 2.0 * static_cast<double>(lit) / ((r.x1 - r.x0) * (r.y1 - r.y0));
}

Pattern make_pattern(std::string label, Role role, PatternKind kind, int depth_index, Led led, int exposure, int gap) {
    return {std::move(label), role, kind, depth_index, led, exposure, exposure + gap};
}

void build_patterns(const SequenceSpec& spec, Sequence& seq) {
    const int id_exposure = spec.id_exposure_us.value_or(default_id_exposure_us(spec.mode));
    const int e = spec.exposure_us;
    const int g = spec.gap_us;
    seq.patterns.push_back(make_pattern("ID", Role::Id, PatternKind::Blank, -1, Led::White, id_exposure, g));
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
        if (spec.colour_kind != PatternKind::Solid && spec.colour_kind != PatternKind::DepthUnion) {
            throw SequenceError("the colour patterns are 'solid' or 'depth' (every depth line or dot at once)");
        }
        if (spec.mode == 1 && spec.colour_kind == PatternKind::DepthUnion) {
            throw SequenceError("mode 1 has no depth patterns for its colour patterns to show: use 'solid'");
        }
        for (int c = 0; c < 3; ++c) {
            seq.patterns.push_back(
                make_pattern(kColourLetters[c], Role::Colour, spec.colour_kind, -1, kColourLeds[c], e, g));
        }
    }
    for (const auto& [label, o] : spec.overrides) {
        auto it =
            std::find_if(seq.patterns.begin(), seq.patterns.end(), [&](const Pattern& p) { return p.label == label; });
        if (it == seq.patterns.end()) {
            throw SequenceError(fmt::format("override for '{}': the sequence has no pattern of that name", label));
        }
        if (o.exposure_us) {
            it->exposure_us = *o.exposure_us;
            it->period_us = *o.exposure_us + g;
        }
        if (o.period_us) it->period_us = *o.period_us;
        if (o.led) it->led = *o.led;
    }
}

void check_limits(const Sequence& seq) {
    using L = Dlpc350Limits;
    if (static_cast<int>(seq.patterns.size()) > L::kMaxLutEntries) {
        throw SequenceError(fmt::format("{} has {} patterns: the DLPC350's pattern LUT holds {} ({} too many)",
                                        seq.name, seq.patterns.size(), L::kMaxLutEntries,
                                        seq.patterns.size() - L::kMaxLutEntries));
    }
    for (const Pattern& p : seq.patterns) {
        if (p.exposure_us < L::kMinExposure1BitUs) {
            throw SequenceError(
                fmt::format("pattern {}: exposure {} us is {} us below the DLPC350's minimum of {} us "
                            "for 1-bit patterns",
                            p.label, p.exposure_us, L::kMinExposure1BitUs - p.exposure_us, L::kMinExposure1BitUs));
        }
        const int dark = p.period_us - p.exposure_us;
        if (dark < 0 || (dark > 0 && dark <= L::kMinDarkGapUs)) {
            throw SequenceError(fmt::format(
                "pattern {}: period {} us and exposure {} us: the DLPC350 needs the period equal to the exposure or "
                "more than {} us longer ({} us short)",
                p.label, p.period_us, p.exposure_us, L::kMinDarkGapUs, dark < 0 ? -dark : L::kMinDarkGapUs + 1 - dark));
        }
    }
    // The ID must be told apart by its pulse width: from every other pattern, and from the other modes' IDs.
    const int id = seq.id_exposure_us();
    for (std::size_t i = 1; i < seq.patterns.size(); ++i) {
        const int d = std::abs(seq.patterns[i].exposure_us - id);
        if (d < kMinIdSeparationUs) {
            throw SequenceError(
                fmt::format("the ID exposure {} us is within {} us of pattern {}'s {} us: the "
                            "sequencer tells them apart by pulse width and needs {} us",
                            id, d, seq.patterns[i].label, seq.patterns[i].exposure_us, kMinIdSeparationUs));
        }
    }
    for (int mode = 1; mode <= 4; ++mode) {
        const int d = std::abs(default_id_exposure_us(mode) - id);
        if (mode != seq.spec.mode && d < kMinIdSeparationUs) {
            throw SequenceError(
                fmt::format("the ID exposure {} us is within {} us of mode {}'s ID ({} us): the "
                            "sequencer could not tell the modes apart (needs {} us)",
                            id, d, mode, default_id_exposure_us(mode), kMinIdSeparationUs));
        }
    }
}

}  // namespace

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

std::pair<double, double> Sequence::depth_span_x() const {
    if (!lines.empty()) {
        return {Dmd::mirror_center(lines.front().first_column, 0).x - 1.0,
                Dmd::mirror_center(lines.back().first_column + lines.back().width - 1, 1).x + 1.0};
    }
    double lo = Dmd::kOrthoWidth;
    double hi = 0;
    for (const auto& set : dots) {
        for (const Dot& d : set) {
            lo = std::min(lo, d.center.x - d.size / 2.0);
            hi = std::max(hi, d.center.x + d.size / 2.0);
        }
    }
    return {lo, hi};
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
    }
    return false;
}

Sequence make_sequence(const SequenceSpec& spec) {
    if (spec.mode < 1 || spec.mode > 4) throw SequenceError(fmt::format("mode {} is not 1, 2, 3 or 4", spec.mode));
    Sequence seq;
    seq.spec = spec;
    if (spec.mode == 1) seq.spec.count = 0;
    seq.name = spec.name.empty() ? "custom" : spec.name;
    if (seq.spec.mode >= 2) {
        if (spec.count < 1) throw SequenceError(fmt::format("mode {} needs at least one depth pattern", spec.mode));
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
    for (const Pattern& p : seq.patterns) seq.duration_us += p.period_us;
    check_limits(seq);
    return seq;
}

SequenceSpec parse_sequence_name(std::string_view name) {
    static const std::regex re(R"(M([1-4])(?:([LDR])([0-9]{1,3}))?(?:-(wide|normal|dense))?)", std::regex::icase);
    std::cmatch m;
    const std::string text(name);
    if (!std::regex_match(text.c_str(), m, re)) {
        throw SequenceError(fmt::format(
            "'{}' is not a sequence name: expected M1, or M2..M4 with L (lines), D (dots) or R (random dots) and a "
            "count, such as M3L45 or M4L23-dense",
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
        const std::string s = m[4].str();
        spec.spread = s == "wide" ? Spread::Wide : s == "dense" ? Spread::Dense : Spread::Normal;
    }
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
                                PatternKind::DepthUnion}) {
        if (v == kind_name(k)) return k;
    }
    throw SequenceError(
        fmt::format("{}: pattern kind '{}': expected lines, dots, random-dots, solid or depth", where, v));
}

}  // namespace

SequenceSpec load_sequence_file(const std::filesystem::path& path) {
    const std::string file = path.string();
    YAML::Node root;
    try {
        root = YAML::LoadFile(file);
    } catch (const YAML::BadFile&) {
        throw SequenceError(fmt::format("{}: cannot read the file", file));
    } catch (const YAML::Exception& e) {
        throw SequenceError(fmt::format("{}: line {}: {}", file, e.mark.line + 1, e.msg));
    }
    if (!root.IsMap()) throw SequenceError(fmt::format("{}: expected a map of keys such as 'mode: 3'", file));
    SequenceSpec spec;
    spec.name = path.stem().string();
    static const std::set<std::string> kKeys{
        "name",         "mode",           "depth",     "count",       "spread",      "line_width", "line_gap",
        "first_column", "dot_size",       "dot_pitch", "random_dots", "random_seed", "colour",     "depth_led",
        "exposure_us",  "id_exposure_us", "gap_us",    "overrides",   "region"};
    for (const auto& kv : root) {
        const std::string key = kv.first.as<std::string>();
        const std::string where = fmt::format("{}: line {}: '{}'", file, kv.first.Mark().line + 1, key);
        if (!kKeys.contains(key)) {
            throw SequenceError(
                fmt::format("{}: unknown key (expected one of mode, depth, count, spread, "
                            "line_width, line_gap, first_column, region, dot_size, dot_pitch, random_dots, "
                            "random_seed, colour, depth_led, exposure_us, id_exposure_us, gap_us, "
                            "overrides, name)",
                            where));
        }
        try {
            const YAML::Node& v = kv.second;
            if (key == "name") spec.name = v.as<std::string>();
            if (key == "mode") spec.mode = v.as<int>();
            if (key == "depth") spec.depth_kind = parse_kind(v.as<std::string>(), where);
            if (key == "count") spec.count = v.as<int>();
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
            if (key == "gap_us") spec.gap_us = v.as<int>();
            if (key == "overrides") {
                for (const auto& o : v) {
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
    } catch (const SequenceError& by_name) {
        std::error_code ec;
        if (std::filesystem::is_regular_file(name_or_path, ec)) return load_sequence_file(name_or_path);
        throw;
    }
}

}  // namespace ergbd::pattern
