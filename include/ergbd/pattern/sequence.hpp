#pragma once
// A structured-light sequence: the single description of what the projector shows, the trigger timing the decoder
// expects, which projector columns the depth patterns light, and what the simulator projects.
//
//     auto seq = ergbd::pattern::make_sequence(ergbd::pattern::parse_sequence_name("M3L45-dense"));
//     seq.lines[m].first_column;   // the Columns array of the paper
//     seq.duration_us;             // one scan
//     seq.trigger_edges(t0);       // TRIG_OUT_1 as the camera records it
//
// Modes (the paper's figure of sequences): 1 colour only (ID, R, G, B); 2 depth only (ID, D1..Dn); 3 depth then
// colour (ID, D1..Dn, R, G, B); 4 depth and colour (ID, D1..Dn in red, in green, in blue). The ID pattern is
// blank; its exposure names the mode (250, 260, 270, 280 us by default). A variant of a mode other than its plain
// form (lines, normal spread, no gap, solid colour: the paper's sequences but M3D45) follows the ID with a second
// blank pattern, the code, whose exposure names the variant (variant_code(): 300 to 820 us), so that the trigger
// pulses alone name every sequence the project defines (docs/sequences.md).

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ergbd/io/events.hpp"
#include "ergbd/pattern/dmd.hpp"

namespace ergbd::pattern {

/// LEDs as the DLPC350 selects them (bit 0 red, bit 1 green, bit 2 blue).
enum class Led : std::uint8_t { Off = 0, Red = 1, Green = 2, Blue = 4, White = 7 };
std::string_view led_name(Led led);

/// What a pattern shows.
enum class PatternKind {
    Blank,       ///< every mirror off (the ID pattern)
    Solid,       ///< every mirror on
    Lines,       ///< one vertical line of native columns per depth pattern
    Dots,        ///< a grid of dots per depth pattern, shifted from one pattern to the next
    RandomDots,  ///< seeded pseudo-random dots per depth pattern
    DepthUnion,  ///< every line or dot of the depth patterns at once (a colour pattern that matches the depth part)
    /// One of K complementary masks of blocks (colour patterns): every mirror in exactly one, so that each colour
    /// flash lights 1/K of the view and the camera's bus carries its answers (docs/sequences.md, "Colour masks").
    Mask,
};
std::string_view kind_name(PatternKind kind);

enum class Role { Id, Depth, Colour };

/// How much of the DMD the depth lines or dots spread over: the paper's wide, normal and dense categories.
enum class Spread { Wide, Normal, Dense };
std::string_view spread_name(Spread spread);
/// The share of the DMD's width (and, for dots, height) each spread covers.
double spread_fraction(Spread spread);

/// The sequence as a user writes it: by name (parse_sequence_name) or in a YAML file (load_sequence_file).
struct SequenceSpec {
    int mode = 3;
    int count = 23;  ///< n: depth patterns (lines or dot sets); 0 in mode 1
    PatternKind depth_kind = PatternKind::Lines;
    Spread spread = Spread::Normal;
    int line_width = 3;               ///< native DMD columns per line
    std::optional<int> line_gap;      ///< dark columns between consecutive lines (else from the spread)
    std::optional<int> first_column;  ///< of the first line (else the lines are centred)
    /// The columns the lines cover, first to last: sets the first column and the gap (instead of both).
    std::optional<std::pair<int, int>> region;
    int dot_size = 6;              ///< dot side in orthogonal units (6: 13 mirrors, 3 wide and 5 rows)
    std::optional<int> dot_pitch;  ///< between dot positions along a row, orthogonal units (else width / count)
    int random_dots = 300;         ///< dots per random-dot pattern
    std::uint64_t random_seed = 1;
    /// Modes 1 and 3: Solid (the default), DepthUnion or Mask. Modes 2 and 4 have no colour patterns of their own.
    std::optional<PatternKind> colour_kind;
    int masks = 8;               ///< Mask: how many masks; each colour is shown once per mask (R1..RK, G1..GK, B1..BK)
    int mask_block = 24;         ///< Mask: a block's width in native columns (its height is twice that in rows: square)
    Led depth_led = Led::White;  ///< modes 2 and 3
    int exposure_us = 235;       ///< every pattern but the ID
    std::optional<int> id_exposure_us;    ///< else 240 + 10 * mode
    std::optional<int> code_exposure_us;  ///< the code pattern's (0: none); else from the variant
    int gap_us = 0;  ///< dark time after each pattern (0 or more than 230): period = exposure + gap
    /// Dark time after each colour pattern, else gap_us; a masked name sets kMaskDrainGapUs.
    std::optional<int> colour_gap_us;
    /// The LEDs' currents, red, green, blue, as TI's LightCrafter 4500 GUI shows them (0-255); else the device's.
    std::optional<std::array<int, 3>> led_current;
    /// Per-pattern changes, keyed by label ("ID", "D1".., "R", "G", "B"; in mode 4 "D1R", "D1G", "D1B"..).
    struct Override {
        std::optional<int> exposure_us;
        std::optional<int> period_us;
        std::optional<Led> led;
    };
    std::map<std::string, Override> overrides;
    std::string name;  ///< what the user called it (for reports)
};

/// A vertical line of native columns [first_column, first_column + width), in every row.
struct Line {
    int first_column = 0;
    int width = 1;
    /// Its centre in orthogonal coordinates (see Dmd::line_center_x): the projector x the tagger triangulates.
    [[nodiscard]] double center_x() const { return Dmd::line_center_x(first_column, width); }
};

/// A square dot centred on a mirror, in orthogonal coordinates.
struct Dot {
    OrthoPoint center;
    int size = 6;  ///< side, orthogonal units
};

struct Pattern {
    std::string label;  ///< "ID", "D7", "R", ..., unique in the sequence
    Role role = Role::Id;
    PatternKind kind = PatternKind::Blank;
    int depth_index = -1;  ///< which line or dot set (0-based) for Lines, Dots and RandomDots patterns
    Led led = Led::White;
    int exposure_us = 0;
    int period_us = 0;    ///< from its start to the next pattern's start
    int mask_index = -1;  ///< which mask (0-based) for Mask patterns
};

/// One edge of TRIG_OUT_1 (high during each exposure): as the camera's trigger input records it.
struct TriggerEdge {
    timestamp_us t = 0;
    bool rising = true;
    int pattern = 0;  ///< index into Sequence::patterns
};

/// The computed sequence. Built by make_sequence(), which checks it against the DLPC350's limits.
struct Sequence {
    SequenceSpec spec;
    std::string name;
    std::vector<Pattern> patterns;  ///< in projection order, ID first
    /// Per pattern, its 1-bit plane, numbered in order of first use: patterns that show the same mirrors (the
    /// blank ID and code, the solid colours, mode 4's passes of one line) share one. 24 go to a flash image.
    std::vector<int> planes;
    std::vector<Line> lines;             ///< Lines: one per depth pattern (the paper's Columns)
    std::vector<std::vector<Dot>> dots;  ///< Dots, RandomDots: the dots of each depth pattern
    double coverage_percentage = 0;      ///< lit share of the area the depth patterns span, in percent
    timestamp_us duration_us = 0;        ///< one scan
    [[nodiscard]] double scan_rate_hz() const { return 1e6 / static_cast<double>(duration_us); }
    /// Each LED's light relative to its power-up current: an LED's output taken as proportional to its current.
    [[nodiscard]] std::array<double, 3> led_scale() const;
    [[nodiscard]] int plane_count() const;
    /// The 24-bit flash images its planes fill.
    [[nodiscard]] int image_count() const;
    [[nodiscard]] int id_exposure_us() const { return patterns.front().exposure_us; }
    /// The code pattern's exposure after the ID, 0 if it has none.
    [[nodiscard]] int code_exposure_us() const {
        return patterns.size() > 1 && patterns[1].label == "CODE" ? patterns[1].exposure_us : 0;
    }
    /// TRIG_OUT_1 edges of `scans` scans starting at t0: a rising edge at each exposure's start, a falling edge at
    /// its end.
    [[nodiscard]] std::vector<TriggerEdge> trigger_edges(timestamp_us t0 = 0, int scans = 1) const;
    /// The index in `patterns` of the first that shows depth pattern m (line or dot set, 0-based); -1 if none.
    [[nodiscard]] int depth_pattern(int m) const;
    /// Whether native mirror (column, row) is on in pattern p.
    [[nodiscard]] bool mirror_on(int p, int column, int row) const;
    /// The colour mask (0 .. masks - 1) native mirror (column, row) belongs to: blocks of mask_block columns by
    /// 2 x mask_block rows, block (bx, by) in mask (bx + 3 by) mod K, so that neighbouring blocks differ (K > 3).
    [[nodiscard]] int mask_of(int column, int row) const;
};

/// Each pattern's 1-bit plane (Sequence::planes): patterns share one when they show the same mirrors.
std::vector<int> plane_of_patterns(const std::vector<Pattern>& patterns);

/// A sequence the hardware cannot show, or a description that does not parse; the message names the limit and by
/// how much it is missed.
class SequenceError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// "M1", "M2L1", "M3L45", "M3D45", "M4L23", "M3R30" (random dots), optionally "-wide", "-normal" or "-dense", then
/// optionally "-masksK" (colour in K complementary masks, modes 1 and 3), then optionally "-gap": the shortest dark
/// gap (231 us) after every pattern, for dark scenes (docs/sequences.md).
SequenceSpec parse_sequence_name(std::string_view name);
/// A YAML description (see docs/sequences.md). Throws SequenceError naming the file and the key.
SequenceSpec load_sequence_file(const std::filesystem::path& path);
/// A name or a path: names are tried first.
SequenceSpec sequence_spec_from_argument(const std::string& name_or_path);

/// Computes the patterns, lines or dots, coverage, timing; throws SequenceError if the DLPC350 cannot show it.
Sequence make_sequence(const SequenceSpec& spec);

/// The limits make_sequence() enforces, from TI's DLPC350 Programmer's Guide as quoted by TI's own API sources.
struct Dlpc350Limits {
    static constexpr int kMinExposure1BitUs = 235;
    /// Period - exposure is 0 or at least this. TI's API asks for 230 us and its validation warns below; TI's GUI
    /// refuses 230 or less: more than 230 satisfies all three.
    static constexpr int kMinDarkGapUs = 231;
    static constexpr int kMaxLutEntries = 128;         ///< standard pattern mode (one exposure for all)
    static constexpr int kMaxImages = 64;              ///< standard pattern mode
    static constexpr int kMaxVarExpLutEntries = 1824;  ///< variable-exposure mode (every sequence with an ID)
    static constexpr int kMaxVarExpImages = 256;
    static constexpr int kPatternsPerImage = 24;  ///< 1-bit planes in a 24-bit image
    /// Images the controller holds loaded: a sequence of at most this many runs at any speed. With more, each
    /// further image loads from flash while the one before it shows, which takes up to kImageLoadUs (LightCrafter
    /// 4500 User's Guide, DLPU011E 4.1: "48 bit-planes can be preloaded", "at worst case 200 ms to load one buffer
    /// (24 bit-planes)"; TI's DLP SDK checks the same with two buffers).
    static constexpr int kPreloadedImages = 2;
    static constexpr int kImageLoadUs = 200'000;
    static constexpr int kMaxTimeUs = 10'000'000;  ///< the longest exposure or period this library writes
};
/// The dark time a named masked sequence leaves after each colour mask: with the 235 us exposure, 700 us a pattern,
/// in which a Gen3's 50 Mev/s link reads 35,000 events: the ~2 ON events of each of 1/16 of a VGA view's pixels, so
/// that a mask's answers are read out before the next mask flashes (docs/sequences.md, "Colour masks").
inline constexpr int kMaskDrainGapUs = 465;
/// The LED currents as TI's GUI shows them at power-up (its Default.ini holds 151, 120, 125, which the LightCrafter
/// 4500's drivers take as 255 - value).
inline constexpr std::array<int, 3> kDefaultLedCurrent{104, 135, 130};

/// How far apart ID exposures must be from each other and from the pattern exposure for the sequencer to tell them
/// apart from trigger pulse widths (the paper's IDs are 10 us apart).
inline constexpr int kMinIdSeparationUs = 10;
/// The default ID exposure of each mode.
constexpr int default_id_exposure_us(int mode) {
    return 240 + 10 * mode;
}
/// The variant of a mode a sequence is, 0 for the plain form: depth kind (lines 0, dots 1, random dots 2) + 3 x
/// spread (normal 0, wide 1, dense 2) + 9 x dark gap (0, 1) + 18 x colour (solid 0, the depth union 1, masks 2);
/// mode 1 has only the gap and colour digits.
int variant_code(const SequenceSpec& spec);
/// The code pattern's exposure for a variant: 0 for the plain form, else 290 + 10 x code (300 to 820 us: clear of the
/// IDs and the patterns' 235 us by the sequencer's 10).
constexpr int code_exposure_for(int code) {
    return code == 0 ? 0 : 290 + 10 * code;
}

}  // namespace ergbd::pattern
