// Sequences: names, files, the geometry of lines and dots, coverage, timing, and the DLPC350's limits.

#include <fstream>
#include <functional>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "ergbd/pattern/render.hpp"
#include "ergbd/pattern/sequence.hpp"
#include "ergbd/pattern/session.hpp"
#include "test_support.hpp"

namespace ergbd::pattern {
namespace {

Sequence named(const char* name) {
    return make_sequence(parse_sequence_name(name));
}

TEST(SequenceNames, ThePapersNamesParse) {
    const SequenceSpec m3d45 = parse_sequence_name("M3D45-dense");
    EXPECT_EQ(m3d45.mode, 3);
    EXPECT_EQ(m3d45.depth_kind, PatternKind::Dots);
    EXPECT_EQ(m3d45.count, 45);
    EXPECT_EQ(m3d45.spread, Spread::Dense);
    EXPECT_EQ(parse_sequence_name("M1").mode, 1);
    EXPECT_EQ(parse_sequence_name("M2L1").count, 1);
    EXPECT_EQ(parse_sequence_name("M4L23-wide").spread, Spread::Wide);
    EXPECT_EQ(parse_sequence_name("m3l45-DENSE").spread, Spread::Dense);
    EXPECT_EQ(parse_sequence_name("M3R30").depth_kind, PatternKind::RandomDots);
    // -gap: the DLPC350's shortest dark gap after every pattern; each pattern's period grows by it.
    EXPECT_EQ(parse_sequence_name("M3L45").gap_us, 0);
    const SequenceSpec gap = parse_sequence_name("M3D45-dense-gap");
    EXPECT_EQ(gap.gap_us, Dlpc350Limits::kMinDarkGapUs);
    EXPECT_EQ(gap.spread, Spread::Dense);
    // 50 patterns (the ID, the code, 45 dot sets, R, G, B), and the gap variant's code 9 x 10 us longer.
    EXPECT_EQ(make_sequence(gap).duration_us,
              make_sequence(parse_sequence_name("M3D45-dense")).duration_us + 50 * Dlpc350Limits::kMinDarkGapUs + 90);
    for (const char* bad : {"M5L3", "M3", "M1L4", "M3X4", "m3l45-huge", "L45", "", "M3L45-gap-dense", "M3L45-gaps"}) {
        EXPECT_THROW(parse_sequence_name(bad), SequenceError) << bad;
    }
}

TEST(SequencePatterns, OrderAndLedsFollowTheModes) {
    auto labels = [](const Sequence& s) {
        std::vector<std::string> v;
        for (const auto& p : s.patterns) v.push_back(p.label + ":" + std::string(led_name(p.led)));
        return v;
    };
    EXPECT_EQ(labels(named("M1")), (std::vector<std::string>{"ID:white", "R:red", "G:green", "B:blue"}));
    EXPECT_EQ(labels(named("M2L2")), (std::vector<std::string>{"ID:white", "D1:white", "D2:white"}));
    EXPECT_EQ(labels(named("M3L2")),
              (std::vector<std::string>{"ID:white", "D1:white", "D2:white", "R:red", "G:green", "B:blue"}));
    EXPECT_EQ(labels(named("M4L2")), (std::vector<std::string>{"ID:white", "D1R:red", "D2R:red", "D1G:green",
                                                               "D2G:green", "D1B:blue", "D2B:blue"}));
    const Sequence m4 = named("M4L2");
    EXPECT_EQ(m4.patterns[3].depth_index, 0);  // D1G shows line 1 again, in green
    EXPECT_EQ(m4.patterns[3].kind, PatternKind::Lines);
}

TEST(SequenceTiming, ScanDurationsAreTheSumOfThePeriods) {
    // ID exposures 250/260/270/280 us, 235 us patterns, no dark gap: the hardware's fastest.
    EXPECT_EQ(named("M1").duration_us, 250 + 3 * 235);
    EXPECT_EQ(named("M2L1").duration_us, 260 + 235);
    EXPECT_EQ(named("M3L23").duration_us, 270 + 26 * 235);  // 6.38 ms; the paper quotes 7.4 (docs/sequences.md)
    EXPECT_EQ(named("M3L45").duration_us, 270 + 48 * 235);  // 11.55 ms; the paper quotes 12.57
    EXPECT_EQ(named("M4L23").duration_us, 280 + 69 * 235);  // 16.495 ms; the paper quotes 17.23
    SequenceSpec gapped = parse_sequence_name("M2L3");
    gapped.gap_us = 300;
    const Sequence g = make_sequence(gapped);
    EXPECT_EQ(g.duration_us, (260 + 300) + (code_exposure_for(9) + 300) + 3 * (235 + 300));  // ID, code, D1..D3
    EXPECT_NEAR(g.scan_rate_hz(), 1e6 / static_cast<double>(g.duration_us), 1e-9);
}

TEST(SequenceTiming, TriggerEdgesRiseAtEachExposureAndFallAtItsEnd) {
    SequenceSpec spec = parse_sequence_name("M2L2");
    spec.gap_us = 240;
    spec.code_exposure_us = 0;  // without its code: the ID, then D1 and D2
    const Sequence seq = make_sequence(spec);
    const auto edges = seq.trigger_edges(1000, 2);
    ASSERT_EQ(edges.size(), 2u * 3u * 2u);
    const std::vector<std::pair<timestamp_us, bool>> first_scan{{1000, true},       {1000 + 260, false},
                                                                {1500, true},       {1500 + 235, false},
                                                                {1500 + 475, true}, {1500 + 475 + 235, false}};
    for (std::size_t i = 0; i < first_scan.size(); ++i) {
        EXPECT_EQ(edges[i].t, first_scan[i].first) << i;
        EXPECT_EQ(edges[i].rising, first_scan[i].second) << i;
    }
    EXPECT_EQ(edges[6].t, 1000 + seq.duration_us);  // the second scan's ID
    EXPECT_EQ(edges[6].pattern, 0);
}

TEST(SequenceLines, ColumnsWidthsAndGapsAsDescribed) {
    SequenceSpec spec = parse_sequence_name("M3L10");
    spec.line_width = 4;
    spec.line_gap = 6;
    spec.first_column = 100;
    const Sequence seq = make_sequence(spec);
    ASSERT_EQ(seq.lines.size(), 10u);
    for (int m = 0; m < 10; ++m) {
        EXPECT_EQ(seq.lines[static_cast<std::size_t>(m)].first_column, 100 + 10 * m);
        EXPECT_EQ(seq.lines[static_cast<std::size_t>(m)].width, 4);
    }
    // CP: lit share of the area between the first and the last line.
    EXPECT_DOUBLE_EQ(seq.coverage_percentage, 100.0 * 40 / (40 + 9 * 6));
    // Mirror on exactly where its line is.
    EXPECT_TRUE(seq.mirror_on(1, 100, 0));
    EXPECT_TRUE(seq.mirror_on(1, 103, 1139));
    EXPECT_FALSE(seq.mirror_on(1, 104, 7));
    EXPECT_FALSE(seq.mirror_on(1, 99, 7));
    EXPECT_TRUE(seq.mirror_on(10, 190, 500));
}

TEST(SequenceLines, SpreadsCentreTheLinesAndSetTheirDensity) {
    double previous_cp = 0;
    for (const char* name : {"M3L45-wide", "M3L45-normal", "M3L45-dense"}) {
        const Sequence seq = named(name);
        const int first = seq.lines.front().first_column;
        const int last = seq.lines.back().first_column + seq.lines.back().width - 1;
        EXPECT_LE(std::abs(first - (Dmd::kColumns - 1 - last)), 1) << name;  // centred on the DMD
        EXPECT_GT(seq.coverage_percentage, previous_cp) << name;             // denser and denser
        previous_cp = seq.coverage_percentage;
        const double span = last - first + 1;
        EXPECT_NEAR(span / Dmd::kColumns, spread_fraction(seq.spec.spread), 0.05) << name;
    }
}

TEST(SequenceDots, DotsAreCentredOnMirrorsInsideTheDmd) {
    const Sequence seq = named("M3D45");
    ASSERT_EQ(seq.dots.size(), 45u);
    std::set<std::pair<double, double>> all;
    for (const auto& set : seq.dots) {
        ASSERT_FALSE(set.empty());
        for (const Dot& d : set) {
            const int row = static_cast<int>(d.center.y);
            const int column = Dmd::column_at(d.center.x, row);
            EXPECT_DOUBLE_EQ(Dmd::mirror_center(column, row).x, d.center.x);
            EXPECT_TRUE(Dmd::contains(column, row));
            all.insert({d.center.x, d.center.y});
        }
    }
    // The patterns share the positions out: together they light many more distinct places than one pattern.
    EXPECT_GT(all.size(), 30 * seq.dots.front().size());
}

TEST(SequenceDots, EachPatternHasOneDotPerRowAndItsNeighboursInADiagonal) {
    const Sequence seq = named("M3D45");
    for (const auto& set : seq.dots) {
        std::map<double, std::vector<double>> rows;
        for (const Dot& d : set) rows[d.center.y].push_back(d.center.x);
        for (const auto& [y, xs] : rows) EXPECT_EQ(xs.size(), 1u) << "row " << y;
        // Any two dots of the pattern on rows k apart are at least a slope of 0.15 apart or 810 units along x
        // (more than the default range's disparities span on the default rig): epipolar lines meet one dot.
        for (const Dot& a : set) {
            for (const Dot& b : set) {
                const double dx = std::abs(a.center.x - b.center.x), dy = std::abs(a.center.y - b.center.y);
                if (dy == 0) continue;
                EXPECT_TRUE(dy / std::max(dx, 1e-9) > 0.15 || dx > 810)
                    << a.center.x << "," << a.center.y << " " << b.center.x << "," << b.center.y;
            }
        }
    }
}

TEST(SequenceLimits, WhatTheHardwareCannotShowIsRefusedWithTheMargin) {
    auto message_of = [](SequenceSpec spec) -> std::string {
        try {
            make_sequence(spec);
        } catch (const SequenceError& e) {
            return e.what();
        }
        return "(accepted)";
    };
    SequenceSpec short_exposure = parse_sequence_name("M3L23");
    short_exposure.exposure_us = 200;
    EXPECT_NE(message_of(short_exposure).find("35 us below"), std::string::npos) << message_of(short_exposure);

    SequenceSpec small_gap = parse_sequence_name("M3L23");
    small_gap.gap_us = 100;
    EXPECT_NE(message_of(small_gap).find("131 us short"), std::string::npos) << message_of(small_gap);
    SequenceSpec exact_gap = parse_sequence_name("M3L23");
    exact_gap.gap_us = 230;  // TI's API takes 230 us of dark time; its GUI refuses 230 or less
    EXPECT_NE(message_of(exact_gap).find("1 us short"), std::string::npos) << message_of(exact_gap);
    exact_gap.gap_us = 231;
    EXPECT_EQ(message_of(exact_gap), "(accepted)");

    SequenceSpec outside = parse_sequence_name("M3L23");
    outside.first_column = 800;
    EXPECT_NE(message_of(outside).find("the DMD has columns 0 to 911"), std::string::npos) << message_of(outside);

    SequenceSpec id_close = parse_sequence_name("M3L23");
    id_close.id_exposure_us = 240;
    EXPECT_NE(message_of(id_close).find("within 5 us of the ID"), std::string::npos) << message_of(id_close);

    SequenceSpec looks_like_mode1 = parse_sequence_name("M3L5");
    looks_like_mode1.exposure_us = 252;  // every depth pulse would read as mode 1's ID
    EXPECT_NE(message_of(looks_like_mode1).find("mode 1's ID"), std::string::npos) << message_of(looks_like_mode1);
    SequenceSpec colour_like_mode2 = parse_sequence_name("M3L5");
    colour_like_mode2.overrides["R"].exposure_us = 260;
    EXPECT_NE(message_of(colour_like_mode2).find("pattern R's exposure 260 us is within 0 us of mode 2's ID"),
              std::string::npos)
        << message_of(colour_like_mode2);

    SequenceSpec huge = parse_sequence_name("M3R5");
    huge.count = 100000;  // refused before any work
    EXPECT_NE(message_of(huge).find("count 100000: expected 1 to 1824"), std::string::npos) << message_of(huge);
    SequenceSpec wide_lines = parse_sequence_name("M3L5");
    wide_lines.line_width = 1000000000;
    EXPECT_NE(message_of(wide_lines).find("line_width 1000000000"), std::string::npos) << message_of(wide_lines);
    SequenceSpec no_dots = parse_sequence_name("M3D4");
    no_dots.dot_size = 1000;
    EXPECT_NE(message_of(no_dots).find("has no dot"), std::string::npos) << message_of(no_dots);

    SequenceSpec other_mode = parse_sequence_name("M3L23");
    other_mode.id_exposure_us = 262;
    EXPECT_NE(message_of(other_mode).find("mode 2's ID"), std::string::npos) << message_of(other_mode);

    EXPECT_EQ(message_of(parse_sequence_name("M4L42")), "(accepted)");
    EXPECT_EQ(message_of(parse_sequence_name("M4L45")), "(accepted)");  // 136 entries: the variable-exposure LUT
}

TEST(SequencePlanes, PatternsShareAPlaneExactlyWhenTheyShowTheSameMirrors) {
    for (const char* name : {"M1", "M3L45", "M3L45-gap", "M4L23", "M3D45-dense", "M3L23-gap", "M3L23-masks4"}) {
        const Sequence seq = named(name);
        ASSERT_EQ(seq.planes.size(), seq.patterns.size()) << name;
        // Against the rendered images: equal planes render equal, different planes differ.
        std::vector<cv::Mat1b> images;
        for (int p = 0; p < static_cast<int>(seq.patterns.size()); ++p) images.push_back(render_native(seq, p));
        for (std::size_t a = 0; a < images.size(); ++a) {
            for (std::size_t b = a + 1; b < images.size(); ++b) {
                const bool same = cv::countNonZero(images[a] != images[b]) == 0;
                EXPECT_EQ(same, seq.planes[a] == seq.planes[b]) << name << ": " << a << ", " << b;
            }
        }
    }
    EXPECT_EQ(named("M3L45").plane_count(), 47);  // blank, 45 lines, solid: two flash images
    EXPECT_EQ(named("M3L45").image_count(), 2);
    EXPECT_EQ(named("M4L23").plane_count(), 24);  // blank and 23 lines shown in three colours: one image
}

TEST(SequenceMasks, EveryMirrorIsLitByExactlyOneMaskOfEachColour) {
    for (const char* name : {"M3L23-masks8-gap", "M1-masks3", "M3L45-masks2"}) {
        const Sequence seq = named(name);
        const int k = seq.spec.masks;
        for (const Led led : {Led::Red, Led::Green, Led::Blue}) {
            std::vector<int> masks;  // this colour's patterns, in order
            for (int p = 0; p < static_cast<int>(seq.patterns.size()); ++p) {
                if (seq.patterns[p].led == led && seq.patterns[p].role == Role::Colour) masks.push_back(p);
            }
            ASSERT_EQ(static_cast<int>(masks.size()), k) << name;
            cv::Mat1i times_lit(Dmd::kRows, Dmd::kColumns, 0);
            for (const int p : masks) {
                const cv::Mat1b img = render_native(seq, p);
                cv::add(times_lit, img / 255, times_lit, cv::noArray(), CV_32S);
                // Each mask lights its share of the DMD to within one block row or column.
                const double share = cv::countNonZero(img) / double(Dmd::kColumns * Dmd::kRows);
                EXPECT_NEAR(share, 1.0 / k, 0.35 / k) << name << " " << seq.patterns[p].label;
            }
            double lo = 0, hi = 0;
            cv::minMaxLoc(times_lit, &lo, &hi);
            EXPECT_EQ(lo, 1) << name;
            EXPECT_EQ(hi, 1) << name;
        }
    }
    // Neighbouring blocks belong to different masks (more than three masks): no two side by side flash together.
    const Sequence seq = named("M3L23-masks8");
    const int b = seq.spec.mask_block;
    for (int row = 0; row + 2 * b < Dmd::kRows; row += 2 * b) {
        for (int column = 0; column + b < Dmd::kColumns; column += b) {
            EXPECT_NE(seq.mask_of(column, row), seq.mask_of(column + b, row));
            EXPECT_NE(seq.mask_of(column, row), seq.mask_of(column, row + 2 * b));
        }
    }
}

TEST(SequenceMasks, NamesLabelsCodesAndThePlanesTheControllerHolds) {
    const Sequence seq = named("M3L23-masks8-gap");
    ASSERT_EQ(seq.patterns.size(), 2u + 23u + 24u);  // ID, code, 23 lines, 8 masks in each colour
    EXPECT_EQ(seq.patterns[25].label, "R1");
    EXPECT_EQ(seq.patterns[32].label, "R8");
    EXPECT_EQ(seq.patterns[33].label, "G1");
    EXPECT_EQ(seq.patterns.back().label, "B8");
    EXPECT_EQ(seq.patterns.back().mask_index, 7);
    EXPECT_EQ(seq.code_exposure_us(), 290 + 10 * (9 + 36));  // gap 9, masks 2 x 18
    EXPECT_EQ(named("M1-masks4").code_exposure_us(), 290 + 10 * 36);
    EXPECT_EQ(seq.plane_count(), 1 + 23 + 8);  // the three colours of a mask share its plane
    // The masks drain the bus for 465 us each (kMaskDrainGapUs); the rest has the -gap's 231.
    EXPECT_EQ(seq.duration_us, 2 * (270 + 231) + (740 - 270) + 23 * (235 + 231) + 24 * (235 + 465));
    EXPECT_EQ(seq.patterns.back().period_us, 700);
    // 45 lines leave room for two masks in the 48 planes the controller preloads, not for three.
    EXPECT_EQ(named("M3L45-masks2").plane_count(), 48);
    std::string what;
    try {
        static_cast<void>(named("M3L45-masks3"));
    } catch (const SequenceError& e) {
        what = e.what();
    }
    EXPECT_NE(what.find("M3L45-masks3 shows 49 distinct 1-bit planes"), std::string::npos) << what;
    for (const char* bad : {"M2L23-masks4", "M4L23-masks4", "M3L23-masks1"}) {
        EXPECT_THROW(static_cast<void>(named(bad)), SequenceError) << bad;
    }
}

TEST(SequenceLimits, MoreImagesThanTheControllerPreloadsNeedTimeToLoadThem) {
    // 61 planes: three images, and at 235 us a pattern image 3 would show for 3 ms while it takes up to 200 ms to load.
    std::string what;
    try {
        static_cast<void>(named("M2L60"));
    } catch (const SequenceError& e) {
        what = e.what();
    }
    for (const char* part :
         {"M2L60 shows 61 distinct 1-bit planes: 3 flash images", "holds 2 images loaded (48 planes)", "up to 200 ms",
          "image 3 shows for 3.06 ms", "at most 48 planes"}) {
        EXPECT_NE(what.find(part), std::string::npos) << what;
    }
    // Slow enough, every image shows for longer than a load: image 3's 13 patterns at 20 ms are 260 ms.
    SequenceSpec slow = parse_sequence_name("M2L60");
    slow.exposure_us = 20'000;
    EXPECT_EQ(make_sequence(slow).image_count(), 3);
    EXPECT_EQ(named("M2L46").image_count(), 2);  // 47 planes: still preloaded
}

class SequenceFiles : public test::ScratchDir {};

TEST_F(SequenceFiles, ASessionNamesItsSequencesAndRigAndRefusesOnesThatChanged) {
    // Written with a name and a file (relative to the session's folder); read back to the same sequences.
    std::ofstream(path("dots.yaml")) << "mode: 3\ndepth: dots\ncount: 30\n";
    write_session(path("session.yaml"), {.sequences = {"M3L45", "dots.yaml"},
                                         .rig = "rig.yaml",
                                         .created = "2026-12-17T12:00:00Z",
                                         .writer = "test",
                                         .folder = {}});
    const Session s = load_session(path("session.yaml"));
    EXPECT_EQ(s.sequences, (std::vector<std::string>{"M3L45", "dots.yaml"}));
    EXPECT_EQ(session_rig(s), path("rig.yaml"));
    const auto sequences = session_sequences(s);
    ASSERT_EQ(sequences.size(), 2u);
    EXPECT_EQ(sequences[1].code_exposure_us(), code_exposure_for(1));  // dots: code 1
    EXPECT_EQ(sequences[1].spec.count, 30);
    // The file changed since (now lines): its code no longer matches what the projector ran.
    std::ofstream(path("dots.yaml")) << "mode: 3\ndepth: lines\ncount: 30\n";
    try {
        static_cast<void>(load_session(path("session.yaml")));
        FAIL() << "a session whose sequence changed was read";
    } catch (const SequenceError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("session.yaml"), std::string::npos) << what;
        EXPECT_NE(what.find("code_exposure_us is 300 in the session but 0"), std::string::npos) << what;
    }
}

TEST(SequenceCodes, ThePapersSequencesKeepTheirPulsesAndEveryVariantHasACode) {
    for (const char* name : {"M1", "M2L1", "M3L23", "M3L45", "M4L23"}) {
        const Sequence seq = make_sequence(parse_sequence_name(name));
        EXPECT_EQ(seq.code_exposure_us(), 0) << name;
        EXPECT_EQ(seq.id_exposure_us(), default_id_exposure_us(seq.spec.mode)) << name;
    }
    const Sequence dots = make_sequence(parse_sequence_name("M3D45"));
    EXPECT_EQ(dots.id_exposure_us(), 270);
    EXPECT_EQ(dots.code_exposure_us(), 300);
    EXPECT_EQ(dots.patterns[1].label, "CODE");
    EXPECT_EQ(dots.duration_us, 270 + 300 + 48 * 235);
    // Every digit of the code: kind + 3 spread + 9 gap + 18 colour.
    EXPECT_EQ(make_sequence(parse_sequence_name("M3R30-dense-gap")).code_exposure_us(), 290 + 10 * (2 + 6 + 9));
    SequenceSpec union_colour = parse_sequence_name("M3L23-wide");
    union_colour.colour_kind = PatternKind::DepthUnion;
    EXPECT_EQ(make_sequence(union_colour).code_exposure_us(), 290 + 10 * (3 + 18));
    EXPECT_EQ(make_sequence(parse_sequence_name("M1-gap")).code_exposure_us(), 290 + 10 * 9);
}

TEST_F(SequenceFiles, AFileCanSetEverything) {
    std::ofstream(path("seq.yaml")) << R"(name: my-scan
mode: 3
depth: lines
count: 12
line_width: 2
line_gap: 5
first_column: 30
colour: depth
depth_led: green
exposure_us: 300
id_exposure_us: 330
code_exposure_us: 0
gap_us: 240
overrides:
  D1: {exposure_us: 500, led: blue}
  B: {period_us: 800}
)";
    const Sequence seq = make_sequence(load_sequence_file(path("seq.yaml")));
    EXPECT_EQ(seq.name, "my-scan");
    EXPECT_EQ(seq.lines.size(), 12u);
    EXPECT_EQ(seq.lines[11].first_column, 30 + 11 * 7);
    EXPECT_EQ(seq.patterns[0].exposure_us, 330);
    EXPECT_EQ(seq.patterns[1].exposure_us, 500);
    EXPECT_EQ(seq.patterns[1].period_us, 740);
    EXPECT_EQ(seq.patterns[1].led, Led::Blue);
    EXPECT_EQ(seq.patterns[2].led, Led::Green);
    EXPECT_EQ(seq.patterns.back().period_us, 800);
    EXPECT_EQ(seq.patterns.back().kind, PatternKind::DepthUnion);
    EXPECT_TRUE(seq.mirror_on(13, 30, 0));  // R shows every line at once
}

TEST_F(SequenceFiles, MasksAreSetByCountAndBlock) {
    std::ofstream(path("masked.yaml")) << "mode: 3\ncount: 10\ncolour: masks\nmasks: 4\nmask_block: 32\n";
    const Sequence seq = make_sequence(load_sequence_file(path("masked.yaml")));
    EXPECT_EQ(seq.patterns.size(), 2u + 10u + 12u);
    EXPECT_EQ(seq.mask_of(31, 63), 0);
    EXPECT_EQ(seq.mask_of(32, 63), 1);
    EXPECT_EQ(seq.mask_of(0, 64), 3);
    std::ofstream(path("bad.yaml")) << "mode: 3\ncount: 10\ncolour: masks\nmasks: 1\n";
    EXPECT_THROW(static_cast<void>(make_sequence(load_sequence_file(path("bad.yaml")))), SequenceError);
}

TEST_F(SequenceFiles, ARegionSetsTheFirstColumnAndTheGap) {
    std::ofstream(path("region.yaml")) << "mode: 2\ncount: 11\nline_width: 4\nregion: [100, 803]\n";
    const Sequence seq = make_sequence(load_sequence_file(path("region.yaml")));
    ASSERT_EQ(seq.lines.size(), 11u);
    EXPECT_EQ(seq.lines.front().first_column, 100);
    EXPECT_EQ(seq.lines.back().first_column + seq.lines.back().width - 1, 803);      // (704 - 44) / 10 = 66 exactly
    std::ofstream(path("uneven.yaml")) << "mode: 2\ncount: 45\nregion: [0, 911]\n";  // 777 dark columns, 44 gaps
    const Sequence uneven = make_sequence(load_sequence_file(path("uneven.yaml")));
    EXPECT_EQ(uneven.lines.front().first_column, 0);
    EXPECT_EQ(uneven.lines.back().first_column + uneven.lines.back().width - 1, 911);
    for (std::size_t m = 1; m < uneven.lines.size(); ++m) {
        const int gap = uneven.lines[m].first_column - uneven.lines[m - 1].first_column - 3;
        EXPECT_TRUE(gap == 17 || gap == 18) << gap;
    }
    std::ofstream(path("tight.yaml")) << "mode: 2\ncount: 11\nline_width: 4\nregion: [100, 120]\n";
    EXPECT_THROW(make_sequence(load_sequence_file(path("tight.yaml"))), SequenceError);
}

TEST_F(SequenceFiles, TheExampleReproducesThePapersM3L23ScanTime) {
    const Sequence seq = make_sequence(
        load_sequence_file(std::filesystem::path(ERGBD_SOURCE_DIR) / "examples/sequences/m3l23_paper_timing.yaml"));
    EXPECT_EQ(seq.duration_us, 7400);
    EXPECT_EQ(seq.lines.size(), 23u);
}

TEST_F(SequenceFiles, MistakesNameTheFileTheLineAndTheKey) {
    std::ofstream(path("typo.yaml")) << "mode: 3\ncount: 4\nline_widht: 3\n";
    try {
        load_sequence_file(path("typo.yaml"));
        FAIL();
    } catch (const SequenceError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("typo.yaml: line 3: 'line_widht': unknown key"), std::string::npos) << m;
    }
    std::ofstream(path("led.yaml")) << "mode: 2\ncount: 4\ndepth_led: purple\n";
    EXPECT_THROW(load_sequence_file(path("led.yaml")), SequenceError);
    std::ofstream(path("broken.yaml")) << "mode: [3\n";
    EXPECT_THROW(load_sequence_file(path("broken.yaml")), SequenceError);
    EXPECT_THROW(load_sequence_file(path("missing.yaml")), SequenceError);
    std::ofstream(path("key.yaml")) << "[a]: 3\n";
    EXPECT_THROW(load_sequence_file(path("key.yaml")), SequenceError);
    std::ofstream(path("overrides.yaml")) << "mode: 2\ncount: 3\noverrides: {D1: 5}\n";
    EXPECT_THROW(load_sequence_file(path("overrides.yaml")), SequenceError);
    std::ofstream(path("colour.yaml")) << "mode: 2\ncount: 3\ncolour: depth\n";
    EXPECT_THROW(make_sequence(load_sequence_file(path("colour.yaml"))), SequenceError);
    try {
        sequence_spec_from_argument((dir_ / "nowhere.yaml").string());
        FAIL();
    } catch (const SequenceError& e) {
        EXPECT_NE(std::string(e.what()).find("cannot read the file"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace ergbd::pattern

namespace ergbd::pattern {
namespace {

// yaml-cpp 0.7 reads a folder as an empty document (and leaks: the fuzz target found it through a session naming
// a sequence ""): every YAML reader refuses one by name first.
TEST(YamlFiles, AFolderIsRefusedByName) {
    const auto folder = std::filesystem::temp_directory_path();
    for (const auto& load : {std::function<void()>([&] { (void)load_sequence_file(folder); }),
                             std::function<void()>([&] { (void)load_session(folder); })}) {
        try {
            load();
            FAIL() << "no error";
        } catch (const SequenceError& e) {
            EXPECT_NE(std::string(e.what()).find("is a folder"), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace ergbd::pattern
