// ergbd compare: E-RGB-D against ESL (init and full) on simulated scenes or given recordings, as the paper's table.

#include <fstream>
#include <memory>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "ergbd/compare/compare.hpp"
#include "ergbd/image/image_file.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/text_file.hpp"
#include "ergbd/sim/output.hpp"
#include "ergbd/sim/scene.hpp"

namespace ergbd::cli {
namespace {

struct CompareCliOptions {
    std::vector<std::string> scenes{"duck", "spheres", "tilted-plane", "ball"};
    std::vector<std::string> sequences{"M3D45", "M4L23", "M3L45"};
    std::vector<std::string> inputs;
    double depth_mm = 600;
    double scans = 4.3;
    std::uint64_t seed = 1;
    std::string out;
};

void run_compare(const CompareCliOptions& o) {
    const std::filesystem::path out = o.out;
    std::filesystem::create_directories(out);
    // The cases: given folders, or every scene with every sequence, simulated into OUT/sim/.
    std::vector<std::pair<std::string, std::filesystem::path>> cases;
    for (const auto& dir : o.inputs) cases.emplace_back(std::filesystem::path(dir).filename().string(), dir);
    if (o.inputs.empty()) {
        for (const auto& scene_name : o.scenes) {
            const sim::Scene scene = sim::builtin_scene(scene_name, o.depth_mm);
            for (const auto& sequence_name : o.sequences) {
                const pattern::Sequence sequence = pattern::make_sequence(pattern::parse_sequence_name(sequence_name));
                sim::SimulationOptions so;
                so.seed = o.seed;
                so.duration_s = 1e-6 * (static_cast<double>(so.first_scan_us) +
                                        o.scans * static_cast<double>(sequence.duration_us));
                const auto dir = out / "sim" / fmt::format("{}_{}", scene_name, sequence_name);
                fmt::print("simulating {} with {} ({:.1f} ms) into {}\n", scene_name, sequence_name,
                           1e3 * so.duration_s, dir.string());
                std::fflush(stdout);
                sim::simulate_to_directory(scene, rig::default_rig(), sequence, so, dir);
                cases.emplace_back(scene_name, dir);
            }
        }
    }
    std::vector<compare::CaseResult> results;
    for (const auto& [scene, dir] : cases) {
        results.push_back(compare::compare_folder(dir, scene));
        const auto& r = results.back();
        fmt::print("compared {}: E-RGB-D {:.2f} mm {:.1f}% {:.1f} ms | ESL {:.2f} mm {:.1f}% {:.0f} ms\n", dir.string(),
                   r.ergbd.depth.rmse_mm, 100 * r.ergbd.depth.fill_rate, r.ergbd.ms_per_frame, r.esl.depth.rmse_mm,
                   100 * r.esl.depth.fill_rate, r.esl.ms_per_frame);
    }
    write_text_file(out / "comparison.md", compare::table_markdown(results));
    write_text_file(out / "comparison.csv", compare::table_csv(results));
    const auto picture = out / "comparison.png";
    image::write_image(picture, compare::picture_grid(results));
    fmt::print(
        "\nBoth methods use the simulator's true rig (rig.yaml beside each recording), as the paper's comparison"
        " does: the figures are the methods', not a calibration's.\n");
    fmt::print("\n{}\nwrote    {}, {}, {}\n", compare::table_markdown(results), (out / "comparison.md").string(),
               (out / "comparison.csv").string(), picture.string());
}

}  // namespace

void add_compare_command(CLI::App& app) {
    auto o = std::make_shared<CompareCliOptions>();
    CLI::App* cmd = app.add_subcommand("compare", "E-RGB-D against the ESL baseline, as the paper's comparison");
    cmd->footer(
        "Simulates every scene with every sequence (or takes --inputs, folders as 'ergbd simulate' writes), "
        "reconstructs each with E-RGB-D and with ESL (ESL-init, and ESL with its refinement and regularisation, "
        "include/ergbd/esl/esl.hpp), evaluates the last complete scan of each against its ground truth (a moving "
        "scene against that scan's own) and writes OUT/comparison.md and .csv (per scene and sequence: colour RMSE, "
        "depth RMSE, fill rate and time per frame of each method) and OUT/comparison.png (ground truth, colour, the "
        "three depth maps, the error maps). Times are wall time per depth frame, measured in the same run, both "
        "methods on OpenCV's threads (what each does per pixel runs in rows in parallel): E-RGB-D's the median time "
        "between frames of the running stream, decode included; ESL's from its camera "
        "time map to its depth map (the time map's making not counted, as in the paper).\n\n"
        "Examples:\n  ergbd compare --out out/compare\n"
        "  ergbd compare --scenes duck --sequences M3L45 --out out/compare_duck\n"
        "  ergbd compare --inputs out/sim --out out/compare_sim");
    cmd->add_option("--scenes", o->scenes, "Built-in scenes to simulate")->delimiter(',')->capture_default_str();
    cmd->add_option("--sequences", o->sequences, "Sequences to simulate each scene with")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_option("--inputs", o->inputs, "Simulated folders to compare instead of simulating")
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--depth", o->depth_mm, "Distance of the built-in scenes, mm")->capture_default_str();
    cmd->add_option("--scans", o->scans, "Scans to simulate per case (two go to the latency estimate)")
        ->capture_default_str()
        ->check(CLI::Range(3.0, 100.0));
    cmd->add_option("--seed", o->seed, "Seed of the simulations")->capture_default_str();
    cmd->add_option("--out", o->out, "The folder to write (created if needed)")->required();
    cmd->callback([o] { run_compare(*o); });
}

}  // namespace ergbd::cli
