// The sequencer on trigger streams built by hand from the sequences' own timelines.

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "ergbd/trigger/sequencer.hpp"

namespace ergbd::trigger {
namespace {

pattern::Sequence seq(const char* name) {
    return pattern::make_sequence(pattern::parse_sequence_name(name));
}

std::vector<EventExtTrigger> edges_of(const pattern::Sequence& s, timestamp_us t0, int scans) {
    std::vector<EventExtTrigger> out;
    for (const auto& e : s.trigger_edges(t0, scans)) out.push_back({static_cast<std::int16_t>(e.rising), e.t, 0});
    return out;
}

std::vector<PatternSlot> run(Sequencer& s, const std::vector<EventExtTrigger>& edges) {
    s.push(edges);
    s.finish();
    return {s.slots().begin(), s.slots().end()};
}

// Every pattern of every scan, in order, starting where the timeline says.
void expect_scans(const std::vector<PatternSlot>& slots, const pattern::Sequence& s, timestamp_us t0, int scans,
                  int sequence = 0, std::int64_t first_scan = 0) {
    ASSERT_EQ(slots.size(), s.patterns.size() * static_cast<std::size_t>(scans));
    const auto edges = s.trigger_edges(t0, scans);
    std::size_t rise = 0;
    for (std::size_t i = 0; i < slots.size(); ++i) {
        while (!edges[rise].rising) ++rise;
        EXPECT_EQ(slots[i].start, edges[rise].t) << i;
        EXPECT_EQ(slots[i].end - slots[i].start, s.patterns[i % s.patterns.size()].period_us) << i;
        EXPECT_EQ(slots[i].pattern, static_cast<int>(i % s.patterns.size())) << i;
        EXPECT_EQ(slots[i].scan, first_scan + static_cast<std::int64_t>(i / s.patterns.size())) << i;
        EXPECT_EQ(slots[i].sequence, sequence) << i;
        ++rise;
    }
}

TEST(Sequencer, SequencesWithTheSamePulsesAreRefusedByName) {
    // The paper's M3D45 (no code pulse) has M3L45's pulses: no recording could tell them apart.
    pattern::SequenceSpec papers_dots = pattern::parse_sequence_name("M3D45");
    papers_dots.code_exposure_us = 0;
    papers_dots.name = "papers-M3D45";
    try {
        Sequencer s({seq("M3L45"), pattern::make_sequence(papers_dots)});
        FAIL() << "accepted two sequences with the same pulses";
    } catch (const AmbiguousSequences& e) {
        EXPECT_NE(std::string(e.what()).find("M3L45 and papers-M3D45 have the same trigger pulses"), std::string::npos)
            << e.what();
    }
    // Ours has a code pulse after the ID: the two are told apart at the second pulse.
    Sequencer s({seq("M3L45"), seq("M3D45")});
    run(s, edges_of(seq("M3D45"), 1000, 2));
    EXPECT_EQ(s.scans_per_candidate(), (std::vector<std::uint64_t>{0, 2}));
}

TEST(Sequencer, AScanStillSeveralSequencesAtTheRecordingsEndIsNotGuessed) {
    // One whole scan of M3L45 and the first 20 patterns of the next: M3L23 and M3L45 agree that far.
    const auto m3l45 = seq("M3L45");
    auto edges = edges_of(m3l45, 1000, 2);
    edges.resize(edges.size() / 2 + 40);
    Sequencer s({seq("M3L23"), m3l45});
    const auto slots = run(s, edges);
    EXPECT_EQ(s.scans_per_candidate(), (std::vector<std::uint64_t>{0, 1}));
    EXPECT_EQ(s.counts().undecided, 1u);
    EXPECT_EQ(slots.size(), m3l45.patterns.size());  // the first scan's only
}

TEST(Sequencer, FollowsCleanScansPatternByPattern) {
    const auto m3 = seq("M3L45");
    Sequencer s({m3});
    const auto slots = run(s, edges_of(m3, 1000, 3));
    expect_scans(slots, m3, 1000, 3);
    const auto& c = s.counts();
    EXPECT_EQ(c.scans, 3u);
    EXPECT_EQ(c.missed + c.extra + c.unknown_widths + c.unsynced + c.undecided + c.rejected, 0u);
    EXPECT_EQ(c.pulses, 3 * m3.patterns.size());
}

TEST(Sequencer, StreamingEdgeByEdgeGivesTheSameSlotsAndNeverRevisesThePast) {
    const auto m3 = seq("M3L23");
    const auto edges = edges_of(m3, 500, 4);
    Sequencer whole({m3});
    const auto reference = run(whole, edges);
    Sequencer s({m3});
    std::vector<PatternSlot> got;
    timestamp_us resolved = std::numeric_limits<timestamp_us>::min();
    for (const auto& e : edges) {
        s.push(e);
        s.advance(e.t);
        for (const auto& slot : s.slots()) {
            EXPECT_GE(slot.start, resolved) << "a slot starts before what was already resolved";
            got.push_back(slot);
        }
        s.slots().clear();
        EXPECT_GE(s.resolved_until(), resolved);
        resolved = s.resolved_until();
    }
    s.finish();
    got.insert(got.end(), s.slots().begin(), s.slots().end());
    ASSERT_EQ(got.size(), reference.size());
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].start, reference[i].start);
}

TEST(Sequencer, ARecordingThatStartsMidSequenceSyncsAtTheFirstId) {
    const auto m3 = seq("M3L45");
    auto edges = edges_of(m3, 0, 3);
    const std::size_t cut = 2 * 20;  // starts in pattern 20 of the first scan
    edges.erase(edges.begin(), edges.begin() + static_cast<long>(cut));
    Sequencer s({m3});
    const auto slots = run(s, edges);
    expect_scans(slots, m3, m3.duration_us, 2);
    EXPECT_EQ(s.counts().unsynced, m3.patterns.size() - 20);
}

TEST(Sequencer, AMissedPulseIsFilledInFromTheTimeline) {
    const auto m3 = seq("M3L45");
    auto edges = edges_of(m3, 0, 2);
    // Pattern 10 of the first scan: its rising and falling edges are lost.
    edges.erase(edges.begin() + 20, edges.begin() + 22);
    Sequencer s({m3});
    const auto slots = run(s, edges);
    expect_scans(slots, m3, 0, 2);
    EXPECT_FALSE(slots[10].observed);
    EXPECT_EQ(std::count_if(slots.begin(), slots.end(), [](const auto& x) { return !x.observed; }), 1);
    EXPECT_EQ(s.counts().missed, 1u);
}

TEST(Sequencer, AnExtraPulseIsCountedAndIgnored) {
    const auto m3 = seq("M3L45");
    auto edges = edges_of(m3, 0, 2);
    // A glitch in the middle of pattern 5 of the first scan.
    const timestamp_us t = edges[10].t + 100;
    edges.insert(edges.begin() + 11, {{1, t, 0}, {0, t + 3, 0}});
    Sequencer s({m3});
    const auto slots = run(s, edges);
    expect_scans(slots, m3, 0, 2);
    EXPECT_EQ(s.counts().extra + s.counts().unknown_widths, 1u);
}

TEST(Sequencer, AnUnknownWidthIsCountedAndTheScanGoesOn) {
    const auto m3 = seq("M3L45");
    auto edges = edges_of(m3, 0, 2);
    edges[2 * 7 + 1].t -= 80;  // pattern 7's pulse 155 us wide
    Sequencer s({m3});
    const auto slots = run(s, edges);
    expect_scans(slots, m3, 0, 2);
    EXPECT_EQ(s.counts().unknown_widths, 1u);
}

TEST(Sequencer, SequencesThatChangeWhileRunningAreFollowedScanByScan) {
    const auto m3 = seq("M3L45"), m1 = seq("M1"), m4 = seq("M4L23");
    auto edges = edges_of(m3, 0, 2);
    const timestamp_us t1 = 2 * m3.duration_us;
    const auto more = edges_of(m1, t1, 3);
    edges.insert(edges.end(), more.begin(), more.end());
    const timestamp_us t2 = t1 + 3 * m1.duration_us;
    const auto last = edges_of(m4, t2, 1);
    edges.insert(edges.end(), last.begin(), last.end());
    Sequencer s({m1, m3, m4});
    const auto slots = run(s, edges);
    const std::vector<PatternSlot> a(slots.begin(), slots.begin() + static_cast<long>(2 * m3.patterns.size()));
    const std::vector<PatternSlot> b(slots.begin() + static_cast<long>(a.size()),
                                     slots.begin() + static_cast<long>(a.size() + 3 * m1.patterns.size()));
    const std::vector<PatternSlot> c(slots.begin() + static_cast<long>(a.size() + b.size()), slots.end());
    expect_scans(a, m3, 0, 2, 1, 0);
    expect_scans(b, m1, t1, 3, 0, 2);
    expect_scans(c, m4, t2, 1, 2, 5);
    EXPECT_EQ(s.counts().changes, 2u);
    EXPECT_EQ(s.scans_per_candidate(), (std::vector<std::uint64_t>{3, 2, 1}));
}

TEST(Sequencer, CandidatesWithTheSameIdAreToldApartByWhatFollows) {
    // M3L23 and M3L45 share the ID (270 us) and the timing of their first 27 patterns.
    const auto a = seq("M3L23"), b = seq("M3L45");
    auto edges = edges_of(a, 0, 2);
    const timestamp_us t1 = 2 * a.duration_us;
    const auto more = edges_of(b, t1, 2);
    edges.insert(edges.end(), more.begin(), more.end());
    Sequencer s({b, a});
    const auto slots = run(s, edges);
    const std::vector<PatternSlot> first(slots.begin(), slots.begin() + static_cast<long>(2 * a.patterns.size()));
    const std::vector<PatternSlot> second(slots.begin() + static_cast<long>(first.size()), slots.end());
    expect_scans(first, a, 0, 2, 1, 0);
    expect_scans(second, b, t1, 2, 0, 2);
    EXPECT_EQ(s.counts().undecided, 0u);
}

TEST(Sequencer, EdgesSharingAMicrosecondArePairedWhateverTheirOrder) {
    const auto m2 = seq("M2L1");
    auto edges = edges_of(m2, 0, 3);
    // Put each rising edge before the falling edge of the same microsecond.
    for (std::size_t i = 1; i + 1 < edges.size(); ++i) {
        if (edges[i].t == edges[i + 1].t && edges[i].p == 0 && edges[i + 1].p == 1) std::swap(edges[i], edges[i + 1]);
    }
    Sequencer s({m2});
    expect_scans(run(s, edges), m2, 0, 3);
    EXPECT_EQ(s.counts().missed + s.counts().extra, 0u);
}

TEST(Sequencer, RandomTriggerStreamsNeverBreakItsPromises) {
    // Garbage in (random widths, random gaps, lost and doubled edges, scans cut short): no crash, and slots still come
    // in time order, never before what was resolved, each as long as its pattern's period.
    const auto a = seq("M3L23"), b = seq("M3L45"), c = seq("M1");
    std::mt19937 rng(7);
    for (int trial = 0; trial < 50; ++trial) {
        std::vector<EventExtTrigger> edges;
        timestamp_us t = 0;
        while (edges.size() < 2000) {
            const int kind = static_cast<int>(rng() % 10);
            if (kind < 6) {  // a piece of a real scan, possibly cut short
                const auto& s = kind < 2 ? a : kind < 4 ? b : c;
                auto scan = edges_of(s, t, 1);
                scan.resize(scan.size() - rng() % std::min<std::size_t>(scan.size(), 8));
                for (auto& e : scan) {
                    if (rng() % 50 == 0) continue;  // a lost edge
                    edges.push_back(e);
                    if (rng() % 80 == 0) edges.push_back(e);  // a doubled one
                }
                t = edges.back().t + 1 + static_cast<timestamp_us>(rng() % 300);
            } else {  // a random pulse
                const auto width = static_cast<timestamp_us>(rng() % 400);
                edges.push_back({1, t, 0});
                edges.push_back({0, t + width, 0});
                t += width + static_cast<timestamp_us>(rng() % 500);
            }
        }
        Sequencer s({a, b, c});
        std::vector<PatternSlot> got;
        timestamp_us resolved = std::numeric_limits<timestamp_us>::min();
        for (const auto& e : edges) {
            s.push(e);
            for (const auto& slot : s.slots()) {
                ASSERT_GE(slot.start, resolved);
                const auto& pattern = s.candidates()[static_cast<std::size_t>(slot.sequence)]
                                          .patterns[static_cast<std::size_t>(slot.pattern)];
                ASSERT_EQ(slot.end - slot.start, pattern.period_us);
                got.push_back(slot);
            }
            s.slots().clear();
            resolved = s.resolved_until();
        }
        s.finish();
        got.insert(got.end(), s.slots().begin(), s.slots().end());
        for (std::size_t i = 1; i < got.size(); ++i) {
            ASSERT_LE(got[i - 1].start, got[i].start) << "trial " << trial << " slot " << i;
            ASSERT_GE(got[i].scan, got[i - 1].scan);
        }
        EXPECT_GT(s.counts().scans, 0u);
    }
}

TEST(Sequencer, OtherChannelsAndNoCandidates) {
    const auto m1 = seq("M1");
    auto edges = edges_of(m1, 0, 1);
    for (auto& e : edges) e.id = 1;
    Sequencer s({m1});
    EXPECT_TRUE(run(s, edges).empty());
    EXPECT_EQ(s.counts().other_channels, edges.size());
    EXPECT_THROW(Sequencer({}), std::invalid_argument);
}

}  // namespace
}  // namespace ergbd::trigger
