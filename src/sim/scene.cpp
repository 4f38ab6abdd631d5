#include "ergbd/sim/scene.hpp"

#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Geometry>

namespace ergbd::sim {
namespace {

// Two unit vectors spanning the plane orthogonal to n, the first as horizontal as possible.
std::pair<Eigen::Vector3d, Eigen::Vector3d> basis(const Eigen::Vector3d& n) {
    const Eigen::Vector3d up = std::abs(n.y()) < 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d u = up.cross(n).normalized();
    return {u, n.cross(u).normalized()};
}

void add_quad(Object& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
              const Eigen::Vector3d& d) {
    const int i = static_cast<int>(o.vertices.size());
    for (const auto& v : {a, b, c, d}) o.vertices.push_back(v.cast<float>());
    o.triangles.emplace_back(i, i + 1, i + 2);
    o.triangles.emplace_back(i, i + 2, i + 3);
}

}  // namespace

Object make_plane(const std::string& name, const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double width,
                  double height, const Eigen::Vector3f& albedo) {
    Object o{name, {}, {}, albedo};
    const auto [u, v] = basis(normal.normalized());
    const Eigen::Vector3d hu = u * (width / 2);
    const Eigen::Vector3d hv = v * (height / 2);
    add_quad(o, center - hu - hv, center + hu - hv, center + hu + hv, center - hu + hv);
    return o;
}

Object make_box(const std::string& name, const Eigen::Vector3d& center, const Eigen::Vector3d& size,
                const Eigen::Vector3f& albedo) {
    Object o{name, {}, {}, albedo};
    const Eigen::Vector3d h = size / 2;
    auto corner = [&](int i) {
        return Eigen::Vector3d(center.x() + ((i & 1) ? h.x() : -h.x()), center.y() + ((i & 2) ? h.y() : -h.y()),
                               center.z() + ((i & 4) ? h.z() : -h.z()));
    };
    const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    for (const auto& f : faces) add_quad(o, corner(f[0]), corner(f[1]), corner(f[2]), corner(f[3]));
    return o;
}

Object make_sphere(const std::string& name, const Eigen::Vector3d& center, double radius, const Eigen::Vector3f& albedo,
                   int rings) {
    Object o{name, {}, {}, albedo};
    const int segments = 2 * rings;
    for (int r = 0; r <= rings; ++r) {
        const double theta = std::numbers::pi * r / rings;
        for (int s = 0; s < segments; ++s) {
            const double phi = 2 * std::numbers::pi * s / segments;
            o.vertices.push_back((center + radius * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::cos(theta),
                                                                    std::sin(theta) * std::sin(phi)))
                                     .cast<float>());
        }
    }
    for (int r = 0; r < rings; ++r) {
        for (int s = 0; s < segments; ++s) {
            const int a = r * segments + s;
            const int b = r * segments + (s + 1) % segments;
            const int c = a + segments;
            const int d = b + segments;
            if (r > 0) o.triangles.emplace_back(a, b, d);
            if (r < rings - 1) o.triangles.emplace_back(a, d, c);
        }
    }
    return o;
}

Object make_cylinder(const std::string& name, const Eigen::Vector3d& base, const Eigen::Vector3d& axis, double radius,
                     double height, const Eigen::Vector3f& albedo, int segments) {
    Object o{name, {}, {}, albedo};
    const Eigen::Vector3d a = axis.normalized();
    const auto [u, v] = basis(a);
    for (int k = 0; k < 2; ++k) {
        for (int s = 0; s < segments; ++s) {
            const double phi = 2 * std::numbers::pi * s / segments;
            o.vertices.push_back(
                (base + a * (k * height) + radius * (std::cos(phi) * u + std::sin(phi) * v)).cast<float>());
        }
    }
    const int top = static_cast<int>(o.vertices.size());
    o.vertices.push_back(base.cast<float>());
    o.vertices.push_back((base + a * height).cast<float>());
    for (int s = 0; s < segments; ++s) {
        const int n = (s + 1) % segments;
        o.triangles.emplace_back(s, n, segments + n);
        o.triangles.emplace_back(s, segments + n, segments + s);
        o.triangles.emplace_back(top, n, s);
        o.triangles.emplace_back(top + 1, segments + s, segments + n);
    }
    return o;
}

const std::array<std::array<int, 3>, 24>& colorchecker_srgb() {
    static const std::array<std::array<int, 3>, 24> kPatches{{
        {115, 82, 68},   {194, 150, 130}, {98, 122, 157},  {87, 108, 67},   {133, 128, 177}, {103, 189, 170},
        {214, 126, 44},  {80, 91, 166},   {193, 90, 99},   {94, 60, 108},   {157, 188, 64},  {224, 163, 46},
        {56, 61, 150},   {70, 148, 73},   {175, 54, 60},   {231, 199, 31},  {187, 86, 149},  {8, 133, 161},
        {243, 243, 242}, {200, 200, 200}, {160, 160, 160}, {122, 122, 121}, {85, 85, 85},    {52, 52, 52},
    }};
    return kPatches;
}

Eigen::Vector3f srgb_to_linear(const std::array<int, 3>& srgb) {
    Eigen::Vector3f out;
    for (int c = 0; c < 3; ++c) {
        const double v = srgb[static_cast<std::size_t>(c)] / 255.0;
        out[c] = static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
    }
    return out;
}

std::array<int, 3> linear_to_srgb(const Eigen::Vector3f& linear) {
    std::array<int, 3> out{};
    for (int c = 0; c < 3; ++c) {
        const double v = std::clamp(static_cast<double>(linear[c]), 0.0, 1.0);
        const double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
        out[static_cast<std::size_t>(c)] = static_cast<int>(std::lround(255 * s));
    }
    return out;
}

std::vector<std::string> builtin_scene_names() {
    return {"plane", "tilted-plane", "spheres", "colorchecker"};
}

Scene builtin_scene(const std::string& name, double depth_mm) {
    Scene scene;
    scene.name = name;
    const Eigen::Vector3f grey(0.7f, 0.7f, 0.7f);
    const Eigen::Vector3d toward_camera(0, 0, -1);
    if (name == "plane") {
        scene.objects.push_back(make_plane("plane", {0, 0, depth_mm}, toward_camera, 4 * depth_mm, 3 * depth_mm, grey));
    } else if (name == "tilted-plane") {
        const Eigen::Vector3d n =
            Eigen::AngleAxisd(30 * std::numbers::pi / 180, Eigen::Vector3d::UnitY()) * toward_camera;
        scene.objects.push_back(make_plane("tilted plane", {0, 0, depth_mm}, n, 4 * depth_mm, 3 * depth_mm, grey));
    } else if (name == "spheres") {
        scene.objects.push_back(
            make_plane("wall", {0, 0, depth_mm + 150}, toward_camera, 5 * depth_mm, 4 * depth_mm, grey));
        scene.objects.push_back(make_sphere("red sphere", {-110, 20, depth_mm - 40}, 55, {0.7f, 0.12f, 0.1f}));
        scene.objects.push_back(make_sphere("green sphere", {0, -30, depth_mm}, 60, {0.15f, 0.6f, 0.2f}));
        scene.objects.push_back(make_sphere("blue sphere", {110, 30, depth_mm + 50}, 65, {0.1f, 0.2f, 0.7f}));
    } else if (name == "colorchecker") {
        // The chart: 4 rows of 6 patches, 40 mm pitch, on a dark board.
        scene.objects.push_back(
            make_plane("board", {0, 0, depth_mm + 1}, toward_camera, 300, 210, {0.03f, 0.03f, 0.03f}));
        const auto& patches = colorchecker_srgb();
        for (int i = 0; i < 24; ++i) {
            const double x = (i % 6 - 2.5) * 40.0;
            const double y = (i / 6 - 1.5) * 40.0;
            scene.objects.push_back(make_plane(fmt::format("patch {}", i + 1), {x, y, depth_mm}, toward_camera, 34, 34,
                                               srgb_to_linear(patches[static_cast<std::size_t>(i)])));
        }
    } else {
        throw std::runtime_error(
            fmt::format("no built-in scene '{}': expected {}", name, fmt::join(builtin_scene_names(), ", ")));
    }
    return scene;
}

namespace {

Eigen::Vector3d vec3(const YAML::Node& n, const std::string& where) {
    if (!n.IsSequence() || n.size() != 3) throw std::runtime_error(fmt::format("{}: expected [x, y, z]", where));
    return {n[0].as<double>(), n[1].as<double>(), n[2].as<double>()};
}

}  // namespace

Scene load_scene(const std::filesystem::path& path) {
    const std::string file = path.string();
    YAML::Node root;
    try {
        root = YAML::LoadFile(file);
    } catch (const YAML::BadFile&) {
        throw std::runtime_error(fmt::format("{}: cannot read the scene file (does it exist?)", file));
    } catch (const YAML::Exception& e) {
        throw std::runtime_error(fmt::format("{}: line {}: {}", file, e.mark.line + 1, e.msg));
    }
    Scene scene;
    scene.name = path.stem().string();
    try {
        if (root["name"]) scene.name = root["name"].as<std::string>();
        if (root["ambient"]) scene.ambient = root["ambient"].as<double>();
        if (root["flicker_hz"]) scene.flicker_hz = root["flicker_hz"].as<double>();
        if (root["flicker_depth"]) scene.flicker_depth = root["flicker_depth"].as<double>();
        const YAML::Node objects = root["objects"];
        if (!objects || !objects.IsSequence())
            throw std::runtime_error(fmt::format("{}: expected a list 'objects'", file));
        for (const auto& o : objects) {
            const std::string where = fmt::format("{}: line {}", file, o.Mark().line + 1);
            const std::string type = o["type"] ? o["type"].as<std::string>() : "";
            const std::string name = o["name"] ? o["name"].as<std::string>() : type;
            const Eigen::Vector3f albedo =
                o["albedo"] ? vec3(o["albedo"], where + ": albedo").cast<float>() : Eigen::Vector3f(0.8f, 0.8f, 0.8f);
            if (type == "plane") {
                const YAML::Node size = o["size"];
                scene.objects.push_back(make_plane(name, vec3(o["center"], where + ": center"),
                                                   vec3(o["normal"], where + ": normal"), size[0].as<double>(),
                                                   size[1].as<double>(), albedo));
            } else if (type == "box") {
                scene.objects.push_back(
                    make_box(name, vec3(o["center"], where + ": center"), vec3(o["size"], where + ": size"), albedo));
            } else if (type == "sphere") {
                scene.objects.push_back(
                    make_sphere(name, vec3(o["center"], where + ": center"), o["radius"].as<double>(), albedo));
            } else if (type == "cylinder") {
                scene.objects.push_back(make_cylinder(name, vec3(o["base"], where + ": base"),
                                                      vec3(o["axis"], where + ": axis"), o["radius"].as<double>(),
                                                      o["height"].as<double>(), albedo));
            } else {
                throw std::runtime_error(
                    fmt::format("{}: object type '{}': expected plane, box, sphere or cylinder", where, type));
            }
        }
    } catch (const YAML::Exception& e) {
        throw std::runtime_error(fmt::format("{}: line {}: {}", file, e.mark.line + 1, e.msg));
    }
    return scene;
}

Scene scene_from_argument(const std::string& name_or_path, double depth_mm) {
    for (const auto& n : builtin_scene_names()) {
        if (n == name_or_path) return builtin_scene(n, depth_mm);
    }
    return load_scene(name_or_path);
}

}  // namespace ergbd::sim
