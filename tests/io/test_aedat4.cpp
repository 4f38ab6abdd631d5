// AEDAT 4.0: the real DVXplorer recording against what its own header and FileDataTable state, read by a second,
// minimal walk written here; files built by tests/aedat4_builder.hpp in every compression, decoded to exactly what
// was written; batches, trigger order, and bad input.

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>
#include <lz4frame.h>

#include "aedat4_builder.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/reader.hpp"
#include "ergbd/io/writer.hpp"
#include "test_support.hpp"

namespace ergbd {
namespace {

namespace a4 = test::aedat4;

// --- A second reader, as small as it can be: LZ4 only, no checks, for the real file's facts. ---

std::uint32_t u32(const std::uint8_t* p) {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}
std::int64_t i64(const std::uint8_t* p) {
    std::int64_t v;
    std::memcpy(&v, p, 8);
    return v;
}

std::vector<std::uint8_t> lz4_frame(std::span<const std::uint8_t> in) {
    LZ4F_dctx* ctx = nullptr;
    LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION);
    std::vector<std::uint8_t> out(std::size_t{1} << 24);
    std::size_t dst = out.size();
    std::size_t src = in.size();
    const std::size_t r = LZ4F_decompress(ctx, out.data(), &dst, in.data(), &src, nullptr);
    LZ4F_freeDecompressionContext(ctx);
    EXPECT_EQ(r, 0u) << "an LZ4 frame not decoded in one call";
    out.resize(dst);
    return out;
}

// A table's field: the address of its value, or nullptr if absent (flatbuffers: the table's first 4 bytes give the
// vtable's distance back; the vtable holds its size, the table's size, then a 16-bit offset per field).
const std::uint8_t* field(const std::uint8_t* table, int index) {
    const std::uint8_t* vtable = table - static_cast<std::int32_t>(u32(table));
    std::uint16_t vsize;
    std::memcpy(&vsize, vtable, 2);
    const int at = 4 + 2 * index;
    if (at >= vsize) return nullptr;
    std::uint16_t off;
    std::memcpy(&off, vtable + at, 2);
    return off != 0 ? table + off : nullptr;
}
const std::uint8_t* deref(const std::uint8_t* p) {
    return p + u32(p);
}
const std::uint8_t* size_prefixed_root(const std::vector<std::uint8_t>& fb) {
    return deref(fb.data() + 4);
}

struct WalkedPacket {
    std::int32_t stream;
    std::uint64_t elements;  // the length of the flatbuffer's first field's vector
};

struct Walked {
    Geometry geometry;
    std::int64_t data_table = -1;
    std::vector<WalkedPacket> packets;
    std::vector<a4::PacketEntry> table;
};

Walked walk(const std::vector<std::uint8_t>& file) {
    Walked w;
    const std::uint32_t header_size = u32(file.data() + 14);
    const std::vector<std::uint8_t> header(file.begin() + 14, file.begin() + 18 + header_size);
    const std::uint8_t* io = size_prefixed_root(header);
    w.data_table = i64(field(io, 1));
    const std::uint8_t* info = deref(field(io, 2));
    const std::string xml(reinterpret_cast<const char*>(info + 4), u32(info));
    auto size = [&](const std::string& key) {
        const std::size_t at = xml.find("key=\"" + key + "\"");
        const std::size_t v = xml.find('>', at) + 1;
        return std::stoi(xml.substr(v, xml.find('<', v) - v));
    };
    w.geometry = {size("sizeX"), size("sizeY")};
    for (std::size_t at = 18 + header_size; at < static_cast<std::size_t>(w.data_table);) {
        const auto stream = static_cast<std::int32_t>(u32(file.data() + at));
        const std::uint32_t n = u32(file.data() + at + 4);
        const std::vector<std::uint8_t> fb = lz4_frame({file.data() + at + 8, n});
        w.packets.push_back({stream, u32(deref(field(size_prefixed_root(fb), 0)))});
        at += 8 + n;
    }
    const std::vector<std::uint8_t> table =
        lz4_frame({file.data() + w.data_table, file.size() - static_cast<std::size_t>(w.data_table)});
    const std::uint8_t* vec = deref(field(size_prefixed_root(table), 0));
    for (std::uint32_t i = 0; i < u32(vec); ++i) {
        const std::uint8_t* d = deref(vec + 4 + 4 * i);
        a4::PacketEntry e;
        e.byte_offset = i64(field(d, 0));
        e.stream = static_cast<std::int32_t>(u32(field(d, 1)));
        e.size = static_cast<std::int32_t>(u32(field(d, 1) + 4));
        e.elements = i64(field(d, 2));
        e.first_t = i64(field(d, 3));
        e.last_t = i64(field(d, 4));
        w.table.push_back(e);
    }
    return w;
}

std::uint64_t count_of(const ReaderStats& s, const std::string& name) {
    for (const auto& [n, count] : s.words_by_type) {
        if (n == name) return count;
    }
    return 0;
}

TEST(Aedat4Real, TheDvxplorerFileDecodesToWhatItsHeaderAndDataTableState) {
    const auto bytes = test::read_bytes(test::real_data("dvxplorer_tonic.aedat4"));
    ASSERT_EQ(std::string(bytes.begin(), bytes.begin() + 14), "#!AER-DAT4.0\r\n");
    const Walked w = walk(bytes);
    ASSERT_EQ(w.geometry, (Geometry{320, 240}));

    auto reader = open_reader(test::real_data("dvxplorer_tonic.aedat4"));
    const Recording r = read_all(*reader);
    EXPECT_EQ(r.info.format, EventFormat::Aedat4);
    EXPECT_EQ(r.info.geometry, w.geometry);
    EXPECT_TRUE(r.triggers.empty());  // its trigger stream holds no packet

    // The data table indexes every packet the walk found, in file order, with the same element counts.
    ASSERT_EQ(w.table.size(), w.packets.size());
    std::uint64_t events = 0;
    std::uint64_t imu_packets = 0;
    std::vector<const a4::PacketEntry*> event_packets;
    for (std::size_t i = 0; i < w.table.size(); ++i) {
        EXPECT_EQ(w.table[i].stream, w.packets[i].stream);
        EXPECT_EQ(static_cast<std::uint64_t>(w.table[i].elements), w.packets[i].elements);
        if (w.table[i].stream == 0) {
            events += w.packets[i].elements;
            event_packets.push_back(&w.table[i]);
        }
        imu_packets += w.table[i].stream == 2 ? 1 : 0;
    }
    EXPECT_EQ(w.table.front().byte_offset, static_cast<std::int64_t>(r.info.data_offset + 8));
    ASSERT_EQ(r.cd.size(), events);
    EXPECT_GT(events, 100'000u);

    // Each event inside the sensor and inside its packet's time range; both polarities.
    std::size_t next = 0;
    for (const a4::PacketEntry* p : event_packets) {
        for (std::int64_t k = 0; k < p->elements; ++k, ++next) {
            const EventCD& e = r.cd[next];
            ASSERT_TRUE(w.geometry.contains(e.x, e.y)) << "event " << next;
            ASSERT_GE(e.t, p->first_t) << "event " << next;
            ASSERT_LE(e.t, p->last_t) << "event " << next;
        }
        EXPECT_EQ(r.cd[next - static_cast<std::size_t>(p->elements)].t, p->first_t);
        EXPECT_EQ(r.cd[next - 1].t, p->last_t);
    }
    const auto on = std::count_if(r.cd.begin(), r.cd.end(), [](const EventCD& e) { return e.p == 1; });
    EXPECT_GT(on, 0);
    EXPECT_LT(static_cast<std::size_t>(on), r.cd.size());
    EXPECT_TRUE(std::all_of(r.cd.begin(), r.cd.end(), [](const EventCD& e) { return e.p == 0 || e.p == 1; }));

    const ReaderStats s = reader->stats();
    EXPECT_EQ(count_of(s, "EVTS packets (stream 0)"), event_packets.size());
    EXPECT_EQ(count_of(s, "IMUS packets (stream 2, skipped)"), imu_packets);
    EXPECT_EQ(s.records, events);
    EXPECT_EQ(reader->bytes_consumed(), static_cast<std::uint64_t>(w.data_table));
}

TEST(Aedat4Real, ConvertsToCsvAndBackToTheSameEvents) {
    const Recording direct = read_all(test::real_data("dvxplorer_tonic.aedat4"));
    const auto csv = std::filesystem::temp_directory_path() / "ergbd_test_aedat4_real.csv";
    {
        auto writer = open_writer(csv, EventFormat::Csv, {.geometry = direct.info.geometry});
        writer->write(direct.cd, direct.triggers);
        writer->close();
    }
    const Recording back = read_all(csv);
    std::filesystem::remove(csv);
    EXPECT_EQ(back.info.geometry, direct.info.geometry);
    ASSERT_EQ(back.cd.size(), direct.cd.size());
    EXPECT_TRUE(std::equal(back.cd.begin(), back.cd.end(), direct.cd.begin()));
}

// --- Files built here. ---

std::vector<EventCD> events_from(timestamp_us t0, std::size_t n, Geometry g, unsigned seed) {
    std::vector<EventCD> out;
    for (std::size_t i = 0; i < n; ++i) {
        const unsigned h = static_cast<unsigned>(i) * 2654435761u + seed;
        out.push_back({static_cast<std::uint16_t>(h % static_cast<unsigned>(g.width)),
                       static_cast<std::uint16_t>((h >> 11) % static_cast<unsigned>(g.height)),
                       static_cast<std::int16_t>((h >> 7) & 1), t0 + static_cast<timestamp_us>(i / 3)});
    }
    return out;
}

constexpr Geometry kVga{640, 480};
const std::vector<a4::Stream> kStreams{
    {0, "EVTS", "events", kVga}, {1, "FRME", "frames", kVga}, {2, "IMUS", "imu", {}}, {3, "TRIG", "triggers", {}}};

// Two packets of `n` events, three a microsecond from t 1000 and from t 1200; triggers in packets before, between
// and after them (some later than the events that follow them in the file, some earlier than the events before
// them); an IMU and a frame packet to step over.
struct Scene {
    std::vector<EventCD> cd;
    std::vector<EventExtTrigger> edges;
    std::vector<std::uint8_t> bytes;
};

Scene scene(a4::Compression c, bool with_table = true, std::size_t n = 600) {
    Scene s;
    const auto first = events_from(1000, n, kVga, 1);
    const auto second = events_from(1200, n, kVga, 2);
    const std::vector<a4::Trigger> early{{990, 1}, {995, 0}, {1005, 2}};  // rising, TIMESTAMP_RESET, falling
    const std::vector<a4::Trigger> late{{1150, 1}, {1160, 6}, {1170, 3}, {1180, 2}, {1250, 1}};
    const std::vector<a4::Trigger> last{{1390, 2}, {1500, 1}};  // the second after every event
    a4::FileBuilder b(c, kStreams);
    b.triggers(3, early).events(0, first).packet(2, a4::opaque_packet("IMUS"));
    b.events(0, second).triggers(3, late).packet(1, a4::opaque_packet("FRME")).triggers(3, last);
    s.cd = first;
    s.cd.insert(s.cd.end(), second.begin(), second.end());
    s.edges = {{1, 990, 0}, {0, 1005, 0}, {1, 1150, 0}, {0, 1180, 0}, {1, 1250, 0}, {0, 1390, 0}, {1, 1500, 0}};
    s.bytes = b.bytes(with_table);
    return s;
}

class Aedat4Compressions : public ::testing::TestWithParam<a4::Compression> {};

TEST_P(Aedat4Compressions, DecodeToExactlyWhatWasWritten) {
    for (const bool with_table : {true, false}) {
        const Scene s = scene(GetParam(), with_table);
        auto reader = open_memory_reader(s.bytes, "built.aedat4");
        const Recording r = read_all(*reader);
        EXPECT_EQ(r.info.format, EventFormat::Aedat4);
        EXPECT_EQ(r.info.geometry, kVga);
        EXPECT_EQ(r.cd, s.cd);
        EXPECT_EQ(r.triggers, s.edges);
        const ReaderStats st = reader->stats();
        EXPECT_EQ(count_of(st, "EVTS packets (stream 0)"), 2u);
        EXPECT_EQ(count_of(st, "TRIG packets (stream 3, skipped)"), 3u);  // skipped by the events' cursor
        EXPECT_EQ(count_of(st, "IMUS packets (stream 2, skipped)"), 1u);
        EXPECT_EQ(count_of(st, "FRME packets (stream 1, skipped)"), 1u);
        EXPECT_EQ(count_of(st, "EXTERNAL_SIGNAL_RISING_EDGE triggers"), 4u);
        EXPECT_EQ(count_of(st, "EXTERNAL_SIGNAL_FALLING_EDGE triggers"), 3u);
        EXPECT_EQ(count_of(st, "EXTERNAL_SIGNAL_PULSE triggers (counted)"), 1u);
        EXPECT_EQ(count_of(st, "APS_FRAME_START triggers (counted)"), 1u);
        EXPECT_EQ(count_of(st, "TIMESTAMP_RESET triggers (counted)"), 1u);
        EXPECT_EQ(st.records, 1200u + 10u);
        EXPECT_EQ(st.truncated_tail_bytes, 0u);
    }
}

std::string compression_name(const ::testing::TestParamInfo<a4::Compression>& p) {
    static const char* const kNames[] = {"None", "Lz4", "Lz4High", "Zstd", "ZstdHigh"};
    return kNames[static_cast<int>(p.param)];
}

INSTANTIATE_TEST_SUITE_P(All, Aedat4Compressions,
                         ::testing::Values(a4::Compression::None, a4::Compression::Lz4, a4::Compression::Lz4High,
                                           a4::Compression::Zstd, a4::Compression::ZstdHigh),
                         compression_name);

TEST(Aedat4, ABatchsTriggersFallInTheTimeSpanOfItsEventsWhateverThePacketOrder) {
    const Scene s = scene(a4::Compression::Lz4);
    for (const std::size_t max : {1ul, 7ul, 100ul, 599ul, 600ul, 601ul, 5000ul}) {
        auto reader = open_memory_reader(s.bytes);
        EventBatch batch;
        std::vector<EventCD> cd;
        std::vector<EventExtTrigger> edges;
        timestamp_us handed_out = std::numeric_limits<timestamp_us>::min();
        while (reader->read(batch, max)) {
            ASSERT_LE(batch.cd.size(), max);
            for (const auto& e : batch.triggers) {
                EXPECT_GT(e.t, handed_out) << "a trigger after CD events later than it (max " << max << ")";
                if (!batch.cd.empty()) {
                    EXPECT_LE(e.t, batch.cd.back().t) << "max " << max;
                }
            }
            if (!batch.cd.empty()) handed_out = batch.cd.back().t;
            cd.insert(cd.end(), batch.cd.begin(), batch.cd.end());
            edges.insert(edges.end(), batch.triggers.begin(), batch.triggers.end());
        }
        EXPECT_EQ(cd, s.cd) << "max " << max;
        EXPECT_EQ(edges, s.edges) << "max " << max;
    }
}

TEST(Aedat4, APacketLargerThanABatchIsHandedOutAcrossReads) {
    const auto events = events_from(5000, 10'000, kVga, 3);
    const auto bytes = a4::FileBuilder(a4::Compression::Zstd, {kStreams[0]}).events(0, events).bytes();
    auto reader = open_memory_reader(std::make_shared<const std::vector<std::uint8_t>>(bytes));
    EventBatch batch;
    std::vector<EventCD> all;
    std::size_t batches = 0;
    while (reader->read(batch, 1000)) {
        EXPECT_EQ(batch.cd.size(), 1000u);
        all.insert(all.end(), batch.cd.begin(), batch.cd.end());
        ++batches;
    }
    EXPECT_EQ(batches, 10u);
    EXPECT_EQ(all, events);
}

class Aedat4BadInput : public test::ScratchDir {
protected:
    struct Outcome {
        std::vector<EventCD> cd;
        std::vector<EventExtTrigger> triggers;
        std::optional<InputError> error;
        ReaderStats stats;
    };
    // Reads a file (so that both cursors read it from disk) until the end or the problem.
    Outcome read_file(const std::vector<std::uint8_t>& bytes, std::size_t max = kDefaultBatchEvents) {
        test::write_bytes(path("bad.aedat4"), bytes);
        Outcome o;
        std::unique_ptr<EventReader> reader;
        try {
            reader = open_reader(path("bad.aedat4"));
            EventBatch batch;
            while (reader->read(batch, max)) {
                o.cd.insert(o.cd.end(), batch.cd.begin(), batch.cd.end());
                o.triggers.insert(o.triggers.end(), batch.triggers.begin(), batch.triggers.end());
            }
        } catch (const InputError& e) {
            o.error = e;
        }
        if (reader) o.stats = reader->stats();
        return o;
    }
    static std::string message(const Outcome& o) { return o.error ? o.error->what() : "(no error)"; }
};

TEST_F(Aedat4BadInput, ATruncatedFileKeepsThePacketsBeforeTheCut) {
    const auto first = events_from(0, 300, kVga, 4);
    const auto second = events_from(300, 300, kVga, 5);
    a4::FileBuilder b(a4::Compression::Lz4, {kStreams[0], kStreams[3]});
    b.events(0, first).triggers(3, std::vector<a4::Trigger>{{50, 1}, {90, 2}}).events(0, second);
    const auto whole = b.bytes(false);
    std::size_t at = b.first_packet();
    std::vector<std::size_t> starts;
    while (at < whole.size()) {
        starts.push_back(at);
        at += 8 + u32(whole.data() + at + 4);
    }
    ASSERT_EQ(starts.size(), 3u);
    for (const std::size_t cut : {starts[2] + 3, starts[2] + 8 + 10}) {
        const Outcome o = read_file({whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(cut)});
        ASSERT_TRUE(o.error) << cut;
        EXPECT_EQ(o.error->byte_offset(), starts[2]) << message(o);
        EXPECT_NE(message(o).find("truncated"), std::string::npos) << message(o);
        EXPECT_NE(message(o).find("bad.aedat4"), std::string::npos) << message(o);
        EXPECT_EQ(o.cd, first);
        EXPECT_EQ(o.triggers, (std::vector<EventExtTrigger>{{1, 50, 0}, {0, 90, 0}}));
        EXPECT_EQ(o.stats.truncated_tail_bytes, cut - starts[2]);
    }
    // With a FileDataTable: a file cut before it says so.
    const auto with_table = b.bytes(true);
    const Outcome o = read_file({with_table.begin(), with_table.begin() + static_cast<std::ptrdiff_t>(starts[2])});
    ASSERT_TRUE(o.error);
    EXPECT_EQ(o.error->byte_offset(), starts[2]);
    EXPECT_NE(message(o).find("before the FileDataTable"), std::string::npos) << message(o);
}

TEST_F(Aedat4BadInput, ACorruptFlatbufferIsAnInputErrorAtItsPacket) {
    const auto events = events_from(0, 50, kVga, 6);
    a4::FileBuilder b(a4::Compression::None, {kStreams[0]});
    b.events(0, events).events(0, events);
    const auto good = b.bytes();
    const std::size_t second = b.first_packet() + 8 + u32(good.data() + b.first_packet() + 4);
    const std::size_t body = second + 8;
    const std::uint8_t* root = good.data() + body + 4 + u32(good.data() + body + 4);
    const std::size_t vector_field = static_cast<std::size_t>(field(root, 0) - good.data());
    const std::size_t vector_at = static_cast<std::size_t>(deref(field(root, 0)) - good.data());
    struct Corruption {
        const char* what;
        std::size_t at;
        std::uint32_t value;
        const char* says;
    };
    for (const Corruption& c : {Corruption{"vector length", vector_at, 1'000'000u, "does not verify"},
                                Corruption{"vector offset", vector_field, 0x7FFFFFF0u, "does not verify"},
                                Corruption{"root offset", body + 4, 0xFFFFFFF0u, "does not verify"},
                                Corruption{"size prefix", body, 7u, "size prefix"},
                                Corruption{"identifier", body + 8, 0x53554D49u /* "IMUS" */, "'IMUS'"},
                                Corruption{"stream id", second, 9u, "stream 9"}}) {
        auto bad = good;
        std::memcpy(bad.data() + c.at, &c.value, 4);
        const Outcome o = read_file(bad);
        ASSERT_TRUE(o.error) << c.what;
        EXPECT_EQ(o.error->byte_offset(), c.what == std::string("stream id") ? second : body) << message(o);
        EXPECT_NE(message(o).find(c.says), std::string::npos) << c.what << ": " << message(o);
        EXPECT_EQ(o.cd, events) << c.what;  // the first packet's events come first
    }
}

TEST_F(Aedat4BadInput, ACorruptFrameOrHeaderIsAnInputErrorWithItsOffset) {
    for (const auto c : {a4::Compression::Lz4, a4::Compression::Zstd}) {
        a4::FileBuilder b(c, {kStreams[0]});
        b.events(0, events_from(0, 500, kVga, 7));
        const auto good = b.bytes(false);
        const std::size_t body = b.first_packet() + 8;
        auto bad = good;
        bad[body] ^= 0xFF;  // the frame's magic number
        Outcome o = read_file(bad);
        ASSERT_TRUE(o.error);
        EXPECT_EQ(o.error->byte_offset(), body) << message(o);
        EXPECT_NE(message(o).find(c == a4::Compression::Lz4 ? "LZ4 frame is corrupt" : "Zstandard frame is corrupt"),
                  std::string::npos)
            << message(o);
        // The frame cut short, the packet's size saying so.
        bad = {good.begin(), good.end() - 5};
        const std::uint32_t size = u32(good.data() + body - 4) - 5;
        std::memcpy(bad.data() + body - 4, &size, 4);
        o = read_file(bad);
        ASSERT_TRUE(o.error);
        EXPECT_EQ(o.error->byte_offset(), body) << message(o);
        EXPECT_NE(message(o).find("ends early"), std::string::npos) << message(o);
    }
    a4::FileBuilder b(a4::Compression::None, {kStreams[0]});
    auto bad = b.events(0, events_from(0, 5, kVga, 8)).bytes();
    bad[18] = 0xFF;  // the IOHeader's root offset
    const Outcome header = read_file(bad);
    ASSERT_TRUE(header.error);
    EXPECT_EQ(header.error->byte_offset(), 18u);
    EXPECT_NE(message(header).find("IOHeader"), std::string::npos) << message(header);
    bad = b.bytes();
    bad[17] = 0x7F;  // the IOHeader's size: 2 GB
    EXPECT_EQ(read_file(bad).error->byte_offset(), 14u);
}

TEST_F(Aedat4BadInput, EventsOutsideTheSensorOrWithAnotherPolarityAreRefused) {
    auto events = events_from(0, 100, kVga, 9);
    events[60].x = 640;
    Outcome o = read_file(a4::FileBuilder(a4::Compression::Lz4, {kStreams[0]}).events(0, events).bytes(), 16);
    ASSERT_TRUE(o.error);
    EXPECT_NE(message(o).find("x=640"), std::string::npos) << message(o);
    EXPECT_NE(message(o).find("640x480"), std::string::npos) << message(o);
    EXPECT_EQ(o.cd, std::vector<EventCD>(events.begin(), events.begin() + 60));
    events[60].x = 1;
    events[30].p = 2;
    o = read_file(a4::FileBuilder(a4::Compression::None, {kStreams[0]}).events(0, events).bytes());
    ASSERT_TRUE(o.error);
    EXPECT_NE(message(o).find("polarity byte 2"), std::string::npos) << message(o);
    EXPECT_EQ(o.cd.size(), 30u);
}

TEST_F(Aedat4BadInput, InfoNodesThatDoNotNameTheStreamsAreRefused) {
    a4::FileBuilder unnamed(a4::Compression::None, {});
    Outcome o = read_file(unnamed.packet(0, a4::event_packet({})).bytes());
    ASSERT_TRUE(o.error);
    EXPECT_NE(message(o).find("does not name"), std::string::npos) << message(o);
    a4::FileBuilder huge(a4::Compression::None, {{0, "EVTS", "events", {40000, 10}}});
    o = read_file(huge.bytes());
    ASSERT_TRUE(o.error);
    EXPECT_EQ(o.error->byte_offset(), 18u);
    EXPECT_NE(message(o).find("sizeX '40000'"), std::string::npos) << message(o);
}

TEST_F(Aedat4BadInput, OtherAedatVersionsAndFilesWithoutTheVersionLineAreRefusedByName) {
    test::write_bytes(path("old.aedat"), test::bytes_of("#!AER-DAT2.0\r\n# This is a raw AE data file\r\n"));
    try {
        (void)open_reader(path("old.aedat"));
        FAIL() << "AEDAT 2.0 accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("AER-DAT2.0"), std::string::npos) << e.what();
    }
    test::write_bytes(path("not.aedat4"), test::bytes_of("% evt 3.0\n"));
    try {
        (void)open_reader(path("not.aedat4"));
    } catch (const InputError& e) {
        ADD_FAILURE() << "the content decides, not the extension: " << e.what();
    }
    test::write_bytes(path("junk.aedat4"), test::bytes_of("junk junk junk junk"));
    try {
        (void)open_reader(path("junk.aedat4"));
        FAIL() << "junk accepted";
    } catch (const InputError& e) {
        EXPECT_EQ(e.byte_offset(), 0u);
        EXPECT_NE(std::string(e.what()).find("version line"), std::string::npos) << e.what();
    }
}

TEST(Aedat4, IsReadOnlyAndNamed) {
    EXPECT_EQ(format_name(EventFormat::Aedat4), "aedat4");
    EXPECT_EQ(format_description(EventFormat::Aedat4), "AEDAT 4.0");
    EXPECT_EQ(parse_format_name("AEDAT4"), EventFormat::Aedat4);
    EXPECT_EQ(format_from_extension("x.aedat4"), EventFormat::Aedat4);
    try {
        (void)open_writer(std::filesystem::temp_directory_path() / "ergbd_never.aedat4", EventFormat::Aedat4, {});
        FAIL() << "an AEDAT 4 writer";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("read-only"), std::string::npos) << e.what();
    }
}

// fuzz/seeds/decoders/triggers.aedat4 is scene(Lz4, true, 30): 60 events, the seven edges, every packet type
// (ERGBD_WRITE_AEDAT4_SEED=1 writes it again).
TEST(Aedat4, TheFuzzSeedIsTheSceneAsBuiltHere) {
    const Scene s = scene(a4::Compression::Lz4, true, 30);
    const auto seed = std::filesystem::path(ERGBD_SOURCE_DIR) / "fuzz/seeds/decoders/triggers.aedat4";
    if (std::getenv("ERGBD_WRITE_AEDAT4_SEED") != nullptr) test::write_bytes(seed, s.bytes);
    const Recording r = read_all(seed);
    EXPECT_EQ(r.cd, s.cd);
    EXPECT_EQ(r.triggers, s.edges);
}

}  // namespace
}  // namespace ergbd
