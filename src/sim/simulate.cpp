#include "ergbd/sim/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <tuple>

#include <fmt/format.h>
#include <opencv2/core/utility.hpp>

#include "ergbd/pattern/render.hpp"
#include "ergbd/sim/view.hpp"

namespace ergbd::sim {
namespace {

void check_options(const SimulationOptions& o, const rig::Rig& rig) {
    if (!(o.duration_s > 0) || o.duration_s > 24 * 3600.0) {
        throw std::invalid_argument(fmt::format("duration {} s: expected more than 0 and at most a day", o.duration_s));
    }
    if (o.samples_per_side < 1 || o.samples_per_side > 8) {
        throw std::invalid_argument(fmt::format("samples per side {}: expected 1 to 8", o.samples_per_side));
    }
    if (!(o.trigger_jitter_us >= 0) || o.trigger_jitter_us > 1000) {
        throw std::invalid_argument(fmt::format("trigger jitter {} us: expected 0 to 1000", o.trigger_jitter_us));
    }
    if (!(o.render_step_us >= 10) || o.render_step_us > 1e6) {
        throw std::invalid_argument(fmt::format("render step {} us: expected 10 us to 1 s", o.render_step_us));
    }
    if (o.samples_per_side_dynamic < 1 || o.samples_per_side_dynamic > 8) {
        throw std::invalid_argument(
            fmt::format("samples per side (dynamic) {}: expected 1 to 8", o.samples_per_side_dynamic));
    }
    if (o.first_scan_us < 0) {
        throw std::invalid_argument(fmt::format("first scan at {} us: expected 0 or later", o.first_scan_us));
    }
    if (rig.camera.width < 1 || rig.camera.height < 1 || rig.camera.width > 65535 || rig.camera.height > 65535) {
        throw std::invalid_argument(
            fmt::format("camera {}x{}: expected 1 to 65535 pixels a side", rig.camera.width, rig.camera.height));
    }
    o.sensor.check();
}

}  // namespace

GroundTruth deep_copy(const GroundTruth& gt) {
    return {gt.depth.clone(),   gt.albedo.clone(),        gt.projector_x.clone(), gt.projector_y.clone(),
            gt.visible.clone(), gt.depth_pattern.clone(), gt.white_light.clone()};
}

struct Simulator::Impl {
    // What the projector shows: a state is a pattern lit (with its LED and current), numbered over every sequence
    // the projector holds with each distinct one once; the last state (dark) is every LED off.
    struct Interval {
        timestamp_us offset = 0;  // from the scan's start
        int state = 0;
        int pattern = -1;  // of the sequence; -1 for the dark after an exposure
    };
    // A sequence the projector holds: its scan as intervals of states and, for a still scene, its periodic light
    // schedule and the depth patterns the truth expects under it.
    struct Program {
        const pattern::Sequence* seq = nullptr;  // in Impl::sequences
        std::vector<Interval> timeline;
        std::vector<int> state_of;  // per pattern
        LightSchedule schedule;
        cv::Mat1w depth_pattern;
    };
    // Scans of one program back to back from `start`, the first numbered `first_scan` (every scan counted).
    struct Run {
        int program = 0;
        int first_scan = 0;
        timestamp_us start = 0;
    };
    struct Switch {
        int program = 0;
        timestamp_us at = 0, dark = 0;
    };

    const std::vector<pattern::Sequence> sequences;
    std::vector<Program> programs;               // per sequence
    std::vector<Run> runs;                       // the current one last
    std::optional<Switch> pending;               // asked for, not yet reached
    timestamp_us dark_from = 0, dark_until = 0;  // the last switch's stop: the projector dark over [from, until)
    bool schedule_due = false;                   // a still scene's new sequence, installed when its run starts
    SimulationOptions options;
    Scene scene;
    rig::Rig rig;
    int width = 0;
    timestamp_us end = 0;
    GroundTruth truth;
    std::vector<cv::Mat1b> natives;  // moving scenes, until their lights are set up: per state, the DMD image
    std::vector<pattern::Led> leds;  // per state
    std::vector<LedScale> scales;    // per state
    int dark = 0;
    LightSchedule dark_schedule;  // a still scene's light while the projector is stopped

    // Moving scenes: the view of the current render step and its light in every state (state-major, row-major),
    // both updated where a moving object can have changed them; the ground truth of the scan simulated last, and
    // the pixels changed since it was made.
    bool moving = false;
    std::optional<MovingView> moving_view;
    std::optional<PatternLights> step_lights;
    double step_view_us = -1;
    std::vector<std::vector<float>> step_irradiance;
    std::vector<std::uint32_t> changed;
    std::vector<std::uint8_t> truth_stale;
    GroundTruth scan_truth;
    int scan_truth_index = -1;

    PixelArray pixels;
    Readout bus;
    Random trigger_rng;

    // Where the simulation is: scan -1 is the stretch before the first ID; the scan whose trigger edges are queued.
    int scan = -1;
    int scan_started = -1;
    bool trigger_high = false;  // the trigger line, after the edges returned so far
    timestamp_us t = 0;
    int scans_started = 0;
    timestamp_us last_trigger = std::numeric_limits<timestamp_us>::min();

    std::vector<PendingEvent> fired;  // still on its way to the bus from earlier windows, then this window's
    std::vector<EventCD> read;        // read out, not yet returned (timestamps at or after t)
    std::size_t read_head = 0;
    std::deque<EventExtTrigger> triggers;
    std::uint64_t triggers_emitted = 0;
    std::uint64_t in_flight = 0;
    std::uint64_t held_at_end = 0;

    Impl(const Scene& scene_in, const rig::Rig& rig_in, const std::vector<pattern::Sequence>& sequences_in,
         const SimulationOptions& o)
        : sequences(sequences_in),
          options(o),
          scene(scene_in),
          rig(rig_in),
          width(rig_in.camera.width),
          end(static_cast<timestamp_us>(std::llround(o.duration_s * 1e6))),
          moving(scene_in.moves()),
          pixels(o.sensor, rig_in.camera.width, rig_in.camera.height, o.seed),
          bus(o.sensor, rig_in.camera.width),
          trigger_rng(o.seed ^ 0x7269676765727321ULL) {
        if (sequences.empty()) throw std::invalid_argument("no sequence to project: expected one or more");
        check_ambient_changes(scene, fmt::format("scene {}: ambient changes", scene.name));
        add_states();
        runs.push_back({0, 0, options.first_scan_us});
        if (moving) {
            // Re-rendered step by step where the moving objects pass (and re-lit, with flicker).
            moving_view.emplace(scene, rig, o.samples_per_side_dynamic);
            view_at(0);
            // Each scan's ground truth starts from this one, made again where the view changes.
            scan_truth = make_ground_truth(moving_view->view(), step_irradiance);
            std::fill(truth_stale.begin(), truth_stale.end(), 0);
            truth = deep_copy(scan_truth);
            return;
        }
        const CameraView view = render_view(scene, rig, o.samples_per_side);
        // A still scene: every pixel's light in every state, pixel by pixel, straight into each sequence's periodic
        // schedule and the ground truth.
        PatternLights lights(view, rig, scene, dark + 1);
        for (int state = 0; state <= dark; ++state) {
            const auto k = static_cast<std::size_t>(state);
            lights.set_state(state, natives[k], leds[k], scales[k]);
        }
        natives = {};
        truth = base_truth(view);
        const auto n = static_cast<std::size_t>(view.width) * static_cast<std::size_t>(view.height);
        for (Program& program : programs) {
            program.schedule.origin_us = static_cast<double>(options.first_scan_us);
            program.schedule.period_us = static_cast<double>(program.seq->duration_us);
            program.schedule.start.resize(n);
            program.schedule.first.resize(n + 1);
            program.depth_pattern = cv::Mat1w(view.height, view.width);
        }
        dark_schedule = LightSchedule::constant(n, 0);
        std::vector<float> light(static_cast<std::size_t>(dark) + 1);
        for (std::size_t i = 0; i < n; ++i) {
            lights.pixel(i, light.data());
            dark_schedule.start[i] = light[static_cast<std::size_t>(dark)];
            for (Program& program : programs) {
                program.depth_pattern(static_cast<int>(i)) = depth_pattern_of(program, light.data());
                // A step wherever a pattern switch changes the light; the scan starts where the one before ended.
                LightSchedule& schedule = program.schedule;
                schedule.first[i] = static_cast<std::uint32_t>(schedule.steps.size());
                float value = light[static_cast<std::size_t>(program.timeline.back().state)];
                schedule.start[i] = value;
                for (const Interval& interval : program.timeline) {
                    const float next = light[static_cast<std::size_t>(interval.state)];
                    if (next != value) schedule.steps.push_back({static_cast<double>(interval.offset), next});
                    value = next;
                }
            }
        }
        for (Program& program : programs) {
            program.schedule.first[n] = static_cast<std::uint32_t>(program.schedule.steps.size());
            // Flicker on a still scene: the ambient part of each pixel's light (its light with every mirror off),
            // scaled in the pixel model itself; the steps stay periodic.
            add_flicker(program.schedule);
        }
        add_flicker(dark_schedule);
        truth.depth_pattern = programs.front().depth_pattern;
        pixels.set_schedule(programs.front().schedule, 0.0);
    }

    // The states of every sequence, each distinct one (mirrors, LED, current) once, and the dark state last.
    void add_states() {
        std::vector<std::size_t> hashes;  // per state, of its mirrors: only equal hashes are compared mirror by mirror
        for (const pattern::Sequence& seq : sequences) {
            Program program;
            program.seq = &seq;
            const LedScale scale = seq.led_scale();
            for (int p = 0; p < static_cast<int>(seq.patterns.size()); ++p) {
                cv::Mat1b native = pattern::render_native(seq, p);
                CV_Assert(native.isContinuous());
                const std::size_t hash = std::hash<std::string_view>{}(
                    std::string_view(reinterpret_cast<const char*>(native.data), native.total()));
                const pattern::Led led = seq.patterns[static_cast<std::size_t>(p)].led;
                int state = 0;
                while (state < static_cast<int>(natives.size())) {
                    const auto k = static_cast<std::size_t>(state);
                    if (hashes[k] == hash && leds[k] == led && scales[k] == scale &&
                        cv::countNonZero(natives[k] != native) == 0) {
                        break;
                    }
                    ++state;
                }
                if (state == static_cast<int>(natives.size())) {
                    natives.push_back(std::move(native));
                    hashes.push_back(hash);
                    leds.push_back(led);
                    scales.push_back(scale);
                }
                program.state_of.push_back(state);
            }
            programs.push_back(std::move(program));
        }
        dark = static_cast<int>(natives.size());
        natives.emplace_back(pattern::Dmd::kRows, pattern::Dmd::kColumns, static_cast<unsigned char>(0));
        leds.push_back(pattern::Led::Off);
        scales.push_back({1, 1, 1});
        for (Program& program : programs) {
            timestamp_us offset = 0;
            for (std::size_t p = 0; p < program.seq->patterns.size(); ++p) {
                const pattern::Pattern& pat = program.seq->patterns[p];
                program.timeline.push_back({offset, program.state_of[p], static_cast<int>(p)});
                if (pat.period_us > pat.exposure_us) program.timeline.push_back({offset + pat.exposure_us, dark, -1});
                offset += pat.period_us;
            }
        }
    }

    void add_flicker(LightSchedule& schedule) {
        if (!scene.ambient_varies()) return;
        schedule.ambient = dark_schedule.start;
        schedule.flicker_step_us = flicker_step_us();
        schedule.flicker_factor = [this](double t_us) { return scene.ambient_factor(1e-6 * t_us); };
    }

    [[nodiscard]] const Run& run() const { return runs.back(); }
    [[nodiscard]] const Program& program() const { return programs[static_cast<std::size_t>(run().program)]; }
    [[nodiscard]] const pattern::Sequence& seq() const { return *program().seq; }
    [[nodiscard]] bool stopped(timestamp_us time) const { return time >= dark_from && time < dark_until; }

    // What the projector shows at time t. It runs continuously: before the first scan, the scans before it.
    [[nodiscard]] int state_at(timestamp_us time) const {
        if (stopped(time)) return dark;
        const timestamp_us duration = seq().duration_us;
        const timestamp_us offset = ((time - run().start) % duration + duration) % duration;
        const std::vector<Interval>& timeline = program().timeline;
        int state = timeline.front().state;
        for (const Interval& interval : timeline) {
            if (interval.offset <= offset) state = interval.state;
        }
        return state;
    }

    // A dynamic scene's light over [t0, t1): constant between pattern switches, render steps (moving objects,
    // rendered at each step's middle) and flicker steps (a twentieth of its period).
    [[nodiscard]] LightSchedule window_schedule(timestamp_us t0, timestamp_us t1) {
        std::vector<timestamp_us> cuts{t0, t1};
        const auto scan_of = [&](timestamp_us time) {  // the run's scan showing at `time`, negative before it
            return static_cast<int>(
                std::floor(static_cast<double>(time - run().start) / static_cast<double>(seq().duration_us)));
        };
        if (!stopped(t0)) {
            for (int k = scan_of(t0); k <= scan_of(t1); ++k) {
                const timestamp_us start = run().start + static_cast<timestamp_us>(k) * seq().duration_us;
                for (const Interval& interval : program().timeline) cuts.push_back(start + interval.offset);
            }
        }
        auto add_steps = [&](double step) {
            for (auto c = static_cast<timestamp_us>(std::ceil(static_cast<double>(t0) / step) * step); c < t1;
                 c = static_cast<timestamp_us>(std::llround(static_cast<double>(c) + step))) {
                cuts.push_back(c);
            }
        };
        if (moving) add_steps(options.render_step_us);
        if (flicker_on()) add_steps(flicker_step_us());
        for (const AmbientChange& change : scene.ambient_changes) cuts.push_back(std::llround(change.t_s * 1e6));
        std::erase_if(cuts, [&](timestamp_us c) { return c < t0 || c > t1; });
        std::sort(cuts.begin(), cuts.end());
        cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());

        const std::size_t n = step_irradiance.front().size();
        LightSchedule schedule;
        schedule.origin_us = static_cast<double>(t0);
        std::vector<std::pair<std::uint32_t, LightSchedule::Step>> changes;  // (pixel, step), in time order
        std::vector<float> value;
        for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
            const timestamp_us a = cuts[c];
            const int state = state_at(a);
            const double step = options.render_step_us;
            view_at((std::floor(static_cast<double>(a) / step) + 0.5) * step);
            const std::vector<float>* light = &step_irradiance[static_cast<std::size_t>(state)];
            const std::vector<float>* ambient = &step_irradiance[static_cast<std::size_t>(dark)];
            // Flicker scales the ambient part of the light.
            const double m =
                scene.ambient_varies() ? scene.ambient_factor(1e-6 * 0.5 * static_cast<double>(a + cuts[c + 1])) : 1.0;
            std::vector<float> next(*light);
            if (m != 1.0) {
                for (std::size_t i = 0; i < n; ++i) next[i] += static_cast<float>((m - 1.0) * (*ambient)[i]);
            }
            if (c == 0) {
                schedule.start = next;
            } else {
                for (std::size_t i = 0; i < n; ++i) {
                    if (next[i] != value[i]) {
                        changes.push_back({static_cast<std::uint32_t>(i), {static_cast<double>(a - t0), next[i]}});
                    }
                }
            }
            value.swap(next);
        }
        // Group the changes by pixel, keeping their time order.
        schedule.first.assign(n + 1, 0);
        for (const auto& [pixel, step] : changes) ++schedule.first[pixel + 1];
        for (std::size_t i = 0; i < n; ++i) schedule.first[i + 1] += schedule.first[i];
        schedule.steps.resize(changes.size());
        std::vector<std::uint32_t> at(schedule.first.begin(), schedule.first.end() - 1);
        for (const auto& [pixel, step] : changes) schedule.steps[at[pixel]++] = step;
        return schedule;
    }

    [[nodiscard]] bool flicker_on() const { return scene.flicker_hz > 0 && scene.flicker_depth > 0; }
    // Flicker is followed in steps of a twentieth of its period; the room's light switched, to 100 us.
    [[nodiscard]] double flicker_step_us() const {
        return flicker_on() ? std::max(1.0, 1e6 / (20 * scene.flicker_hz)) : 100.0;
    }

    // The moving view at a render step's time, and every state's light where it changed.
    void view_at(double time_us) {
        if (step_view_us == time_us) return;
        const CameraView& view = moving_view->at(1e-6 * time_us, changed);
        step_view_us = time_us;
        const auto states = static_cast<std::size_t>(dark) + 1;
        if (!step_lights) {
            step_lights.emplace(view, rig, scene, dark + 1);
            for (int state = 0; state <= dark; ++state) {
                const auto k = static_cast<std::size_t>(state);
                step_lights->set_state(state, natives[k], leds[k], scales[k]);
            }
            natives = {};  // in the mirrors' bits now
            const auto n = static_cast<std::size_t>(view.width) * static_cast<std::size_t>(view.height);
            step_irradiance.assign(states, std::vector<float>(n));
            truth_stale.assign(n, 1);
        }
        cv::parallel_for_(cv::Range(0, static_cast<int>(changed.size())), [&](const cv::Range& range) {
            std::vector<float> light(states);
            for (int k = range.start; k < range.end; ++k) {
                const std::uint32_t i = changed[static_cast<std::size_t>(k)];
                step_lights->pixel(i, light.data());
                for (std::size_t s = 0; s < states; ++s) step_irradiance[s][i] = light[s];
            }
        });
        for (const std::uint32_t i : changed) truth_stale[i] = 1;
    }

    // One pixel's ground truth but its depth pattern, from the view.
    void truth_pixel(const CameraView& view, std::size_t i, GroundTruth& gt) const {
        const int x = static_cast<int>(i % static_cast<std::size_t>(view.width));
        const int y = static_cast<int>(i / static_cast<std::size_t>(view.width));
        gt.depth(y, x) = view.depth(y, x);
        gt.albedo(y, x) = view.albedo(y, x);
        gt.projector_x(y, x) = view.projector_x(y, x);
        gt.projector_y(y, x) = view.projector_y(y, x);
        gt.visible(y, x) = gt.depth(y, x) > 0 && !std::isnan(gt.projector_x(y, x)) ? 255 : 0;
        const int spp = view.samples_per_pixel();
        const auto ambient = static_cast<float>(scene.ambient);
        cv::Vec3f sum(0, 0, 0);
        for (int k = 0; k < spp; ++k) {
            const Sample& s = view.samples[i * static_cast<std::size_t>(spp) + static_cast<std::size_t>(k)];
            const float white = (s.mirror >= 0 ? s.shade : 0.0f) + ambient;
            sum += cv::Vec3f(s.albedo[0], s.albedo[1], s.albedo[2]) * white;
        }
        gt.white_light(y, x) = sum / static_cast<float>(spp);
    }

    // Everything of the ground truth but the depth pattern, from the view.
    [[nodiscard]] GroundTruth base_truth(const CameraView& view) const {
        GroundTruth gt;
        gt.depth = cv::Mat1f(view.height, view.width);
        gt.albedo = cv::Mat3f(view.height, view.width);
        gt.projector_x = cv::Mat1f(view.height, view.width);
        gt.projector_y = cv::Mat1f(view.height, view.width);
        gt.visible = cv::Mat1b(view.height, view.width);
        gt.depth_pattern = cv::Mat1w(view.height, view.width, static_cast<unsigned short>(0));
        gt.white_light = cv::Mat3f(view.height, view.width);
        const auto n = static_cast<std::size_t>(view.width) * static_cast<std::size_t>(view.height);
        for (std::size_t i = 0; i < n; ++i) truth_pixel(view, i, gt);
        return gt;
    }

    // The 1-based index of the depth pattern that lights a pixel most, among those that make a pixel of nominal
    // thresholds fire; 0 for none. The pixel is followed through the periodic sequence (two scans, from rest): its
    // filtered log light relaxes towards each interval's light with the photoreceptor's time constant (slow in dim
    // light, and still high a few milliseconds after a bright colour pattern), its reference follows the light down
    // (an OFF threshold below it, half of one on average), and a depth pattern counts if the filtered value rises one
    // ON threshold above the reference within its exposure. `light` holds the pixel's light in every state.
    [[nodiscard]] unsigned short depth_pattern_of(const Program& program, const float* light) const {
        const std::vector<Interval>& timeline = program.timeline;
        const SensorModel& m = options.sensor;
        const double d = m.dark_irradiance;
        // Each interval's target and its decay over the interval, the same in both passes. A pixel's light takes
        // few values and the intervals few lengths (most patterns leave it dark): each pair is computed once.
        thread_local std::vector<std::pair<double, double>> relax;
        thread_local std::vector<std::tuple<float, double, std::pair<double, double>>> known;
        relax.resize(timeline.size());
        known.clear();
        for (std::size_t k = 0; k < timeline.size(); ++k) {
            const float value = light[timeline[k].state];
            const timestamp_us next = k + 1 < timeline.size() ? timeline[k + 1].offset : program.seq->duration_us;
            const double duration = static_cast<double>(next - timeline[k].offset);
            const auto same = [&](const auto& e) { return std::get<0>(e) == value && std::get<1>(e) == duration; };
            if (const auto it = std::find_if(known.begin(), known.end(), same); it != known.end()) {
                relax[k] = std::get<2>(*it);
                continue;
            }
            const double tau = m.tau_us * (1.0 + d) / (static_cast<double>(value) + d);
            relax[k] = {std::log(static_cast<double>(value) + d), tau > 0 ? std::exp(-duration / tau) : 0.0};
            if (known.size() < 16) known.emplace_back(value, duration, relax[k]);
        }
        double filtered = std::log(static_cast<double>(light[dark]) + d), reference = filtered, best = 0;
        unsigned short index = 0;
        for (int pass = 0; pass < 2; ++pass) {
            for (std::size_t k = 0; k < timeline.size(); ++k) {
                const Interval& interval = timeline[k];
                const auto [target, decay] = relax[k];
                const double after = target + (filtered - target) * decay;
                if (after > reference + m.threshold_on) {
                    const auto& pat = program.seq->patterns[static_cast<std::size_t>(std::max(interval.pattern, 0))];
                    if (pass == 1 && interval.pattern >= 0 && pat.role == pattern::Role::Depth &&
                        light[interval.state] > best) {
                        best = light[interval.state];
                        index = static_cast<unsigned short>(pat.depth_index + 1);
                    }
                    reference = after - m.threshold_on / 2;
                } else if (after < reference - m.threshold_off) {
                    reference = after + m.threshold_off / 2;
                }
                filtered = after;
            }
        }
        return index;
    }

    // The ground truth of a view whose every state's light is known (state-major).
    [[nodiscard]] GroundTruth make_ground_truth(const CameraView& view,
                                                const std::vector<std::vector<float>>& light) const {
        GroundTruth gt = base_truth(view);
        std::vector<float> pixel(light.size());
        for (std::size_t i = 0; i < light.front().size(); ++i) {
            for (std::size_t s = 0; s < light.size(); ++s) pixel[s] = light[s][i];
            gt.depth_pattern(static_cast<int>(i)) = depth_pattern_of(program(), pixel.data());
        }
        return gt;
    }

    // When scan k starts: in the run it belongs to (the first run's before its first scan).
    [[nodiscard]] timestamp_us scan_start(int k) const {
        auto r = runs.rbegin();
        while (r + 1 != runs.rend() && r->first_scan > k) ++r;
        const timestamp_us duration = programs[static_cast<std::size_t>(r->program)].seq->duration_us;
        return r->start + static_cast<timestamp_us>(k - r->first_scan) * duration;
    }

    void start_scan(int k) {
        ++scans_started;
        for (const pattern::TriggerEdge& edge : seq().trigger_edges(scan_start(k))) {
            timestamp_us te = edge.t;
            if (options.trigger_jitter_us > 0) {
                te += static_cast<timestamp_us>(std::llround(options.trigger_jitter_us * trigger_rng.gaussian()));
            }
            te = std::max(te, last_trigger);  // jitter never reorders edges (a fall and the next rise may share a us)
            last_trigger = te;
            if (te < end) triggers.push_back({static_cast<std::int16_t>(edge.rising ? 1 : 0), te, 0});
        }
    }

    // The projector stops at t: the scan showing is cut (its trigger edges from t on never happen, and a pulse
    // still high falls now), it stays dark while the LUT is rewritten, and the next sequence's run starts after.
    void stop_for_switch() {
        const Switch sw = *pending;
        pending.reset();
        while (!triggers.empty() && triggers.back().t >= t) triggers.pop_back();
        const bool high = triggers.empty() ? trigger_high : triggers.back().p == 1;
        if (high && t < end) triggers.push_back({0, t, 0});
        last_trigger = std::max(last_trigger, t);
        if (scan_started == scan) ++scan;  // cut short: its remains are no scan
        scan = std::max(scan, 0);
        dark_from = t;
        dark_until = t + sw.dark;
        runs.push_back({sw.program, scan, dark_until});
        if (moving) {
            std::fill(truth_stale.begin(), truth_stale.end(), 1);  // the truth's depth patterns follow the sequence
        } else {
            pixels.set_schedule(dark_schedule);
            truth.depth_pattern = program().depth_pattern;
            schedule_due = true;
        }
    }

    // The next stretch to simulate, [t0, t1): the time before the first scan, then one scan at a time, cut where
    // the projector stops for a switch, and the dark time after a stop.
    enum class Window { Before, Scan, Dark };
    bool next_window(timestamp_us& t0, timestamp_us& t1, Window& window) {
        if (t >= end) return false;
        if (pending && pending->at <= t) stop_for_switch();
        t0 = t;
        if (t < dark_until) {
            window = Window::Dark;
            t1 = dark_until;
        } else if (scan < 0) {
            window = Window::Before;
            t1 = options.first_scan_us;
        } else {
            window = Window::Scan;
            if (schedule_due) {  // a still scene's new sequence, from its first scan
                Program& p = programs[static_cast<std::size_t>(run().program)];
                p.schedule.origin_us = static_cast<double>(run().start);
                pixels.set_schedule(p.schedule);
                schedule_due = false;
            }
            if (scan_started != scan) {
                start_scan(scan);
                scan_started = scan;
            }
            t1 = scan_start(scan + 1);
        }
        const bool cut = pending && pending->at < t1;
        if (cut) t1 = pending->at;
        if (!cut && window != Window::Dark) ++scan;
        t1 = std::min(t1, end);
        t = t1;
        return true;
    }

    bool next(EventBatch& batch) {
        batch.clear();
        timestamp_us t0 = 0;
        timestamp_us t1 = 0;
        Window window = Window::Before;
        do {
            if (!next_window(t0, t1, window)) return false;
        } while (t1 <= t0);  // no time before the first scan, a stop at a window's end
        if (moving) pixels.set_schedule(window_schedule(t0, t1), static_cast<double>(t0));
        if (moving && window == Window::Scan) {
            // The ground truth of the scan this window simulates, at its middle: made again where it changed.
            view_at((std::floor(0.5 * static_cast<double>(t0 + t1) / options.render_step_us) + 0.5) *
                    options.render_step_us);
            const CameraView& view = moving_view->view();
            const auto n = static_cast<int>(truth_stale.size());
            cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
                std::vector<float> light(step_irradiance.size());
                for (int k = range.start; k < range.end; ++k) {
                    const auto i = static_cast<std::size_t>(k);
                    if (!truth_stale[i]) continue;
                    truth_pixel(view, i, scan_truth);
                    for (std::size_t s = 0; s < light.size(); ++s) light[s] = step_irradiance[s][i];
                    scan_truth.depth_pattern(k) = depth_pattern_of(program(), light.data());
                    truth_stale[i] = 0;
                }
            });
            scan_truth_index = scan_started;
        }
        pixels.advance(static_cast<double>(t1), fired);
        // Everything arriving before t1 is known now (latency is never negative), so it goes to the bus; the rest
        // waits for the next window.
        if (read_head > 0 && read_head * 2 >= read.size()) {  // a saturated bus always has a tail left
            read.erase(read.begin(), read.begin() + static_cast<std::ptrdiff_t>(read_head));
            read_head = 0;
        }
        bus.read_window(fired, t0, t1, read);

        while (read_head < read.size() && read[read_head].t < t1) batch.cd.push_back(read[read_head++]);
        while (!triggers.empty() && triggers.front().t < t1) {
            trigger_high = triggers.front().p == 1;
            batch.triggers.push_back(triggers.front());
            triggers.pop_front();
            ++triggers_emitted;
        }
        if (t1 == end) {  // the recording stops: what has not reached the file is lost
            in_flight = fired.size() + (read.size() - read_head);
            held_at_end = read.size() - read_head;
            fired.clear();
            read.clear();
            read_head = 0;
        }
        return true;
    }

    void switch_to(int index, timestamp_us at, timestamp_us dark_us) {
        if (index < 0 || index >= static_cast<int>(programs.size())) {
            throw std::invalid_argument(
                fmt::format("switch to sequence {}: expected 0 to {}", index, programs.size() - 1));
        }
        if (at < t) throw std::invalid_argument(fmt::format("switch at {} us: expected at or after {} us", at, t));
        if (dark_us < 0 || dark_us > 60'000'000) {
            throw std::invalid_argument(fmt::format("switch's dark time {} us: expected 0 to 60 s", dark_us));
        }
        pending = Switch{index, at, dark_us};
    }
};

Simulator::Simulator(const Scene& scene, const rig::Rig& rig, const pattern::Sequence& sequence,
                     const SimulationOptions& options)
    : Simulator(scene, rig, std::vector<pattern::Sequence>{sequence}, options) {}

Simulator::Simulator(const Scene& scene, const rig::Rig& rig, const std::vector<pattern::Sequence>& sequences,
                     const SimulationOptions& options) {
    check_options(options, rig);
    impl_ = std::make_unique<Impl>(scene, rig, sequences, options);
}

Simulator::~Simulator() = default;

bool Simulator::next(EventBatch& batch) {
    return impl_->next(batch);
}

double Simulator::progress() const {
    return static_cast<double>(impl_->t) / static_cast<double>(impl_->end);
}

timestamp_us Simulator::now_us() const {
    return impl_->t;
}

timestamp_us Simulator::end_us() const {
    return impl_->end;
}

SimulationCounts Simulator::counts() const {
    SimulationCounts c;
    c.sensor = impl_->bus.counts();
    c.sensor.generated = impl_->pixels.generated();
    c.sensor.noise = impl_->pixels.noise();
    c.sensor.read_out -= impl_->held_at_end;  // read out after the end: not in the recording
    c.in_flight = impl_->in_flight;
    c.triggers = impl_->triggers_emitted;
    c.scans = impl_->scans_started;
    return c;
}

const GroundTruth& Simulator::ground_truth() const {
    return impl_->truth;
}

const cv::Mat1w& Simulator::depth_pattern(int index) const {
    return impl_->programs.at(static_cast<std::size_t>(index)).depth_pattern;
}

const GroundTruth* Simulator::scan_ground_truth(int& scan) const {
    scan = impl_->scan_truth_index;
    return scan >= 0 ? &impl_->scan_truth : nullptr;
}

const pattern::Sequence& Simulator::sequence() const {
    return impl_->seq();
}

const std::vector<pattern::Sequence>& Simulator::sequences() const {
    return impl_->sequences;
}

void Simulator::switch_to(int index, timestamp_us at_us, timestamp_us dark_us) {
    impl_->switch_to(index, at_us, dark_us);
}

int Simulator::running() const {
    return impl_->run().program;
}

int Simulator::next_scan() const {
    return std::max(impl_->scan, 0);
}

timestamp_us Simulator::scan_start_us(int k) const {
    return impl_->scan_start(k);
}

}  // namespace ergbd::sim
