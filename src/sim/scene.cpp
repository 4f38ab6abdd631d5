#include "ergbd/sim/scene.hpp"

#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <opencv2/imgcodecs.hpp>

#include "ergbd/colour/colorchecker.hpp"
#include "ergbd/colour/srgb.hpp"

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

Eigen::Quaterniond quaternion(const Eigen::Vector3d& axis_angle) {
    const double angle = axis_angle.norm();
    if (angle == 0) return Eigen::Quaterniond::Identity();
    return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis_angle / angle));
}

}  // namespace

bool Motion::moves() const {
    return !keyframes.empty() || !velocity.isZero() || !acceleration.isZero() || !spin.isZero();
}

Eigen::Affine3d Motion::at(double t_s) const {
    Eigen::Vector3d translation = velocity * t_s + 0.5 * acceleration * t_s * t_s;
    Eigen::Quaterniond rotation = quaternion(spin * t_s);
    if (!keyframes.empty()) {
        std::size_t k = 0;
        while (k + 1 < keyframes.size() && keyframes[k + 1].t_s <= t_s) ++k;
        const Keyframe& a = keyframes[k];
        const Keyframe& b = k + 1 < keyframes.size() ? keyframes[k + 1] : a;
        const double w = b.t_s > a.t_s ? std::clamp((t_s - a.t_s) / (b.t_s - a.t_s), 0.0, 1.0) : 0.0;
        translation = a.translation + w * (b.translation - a.translation);
        rotation = quaternion(a.rotation).slerp(w, quaternion(b.rotation));
    }
    return Eigen::Translation3d(pivot + translation) * rotation * Eigen::Translation3d(-pivot);
}

Eigen::Vector3f Object::albedo_at(unsigned triangle, float b1, float b2) const {
    if (texture.empty() || uv.size() != vertices.size()) return albedo;
    const Eigen::Vector3i& t = triangles[triangle];
    const Eigen::Vector2f p = (1 - b1 - b2) * uv[static_cast<std::size_t>(t[0])] +
                              b1 * uv[static_cast<std::size_t>(t[1])] + b2 * uv[static_cast<std::size_t>(t[2])];
    // Bilinear, clamped at the edges.
    const float x =
        std::clamp(p.x() * static_cast<float>(texture.cols) - 0.5f, 0.0f, static_cast<float>(texture.cols - 1));
    const float y =
        std::clamp(p.y() * static_cast<float>(texture.rows) - 0.5f, 0.0f, static_cast<float>(texture.rows - 1));
    const int x0 = static_cast<int>(x);
    const int y0 = static_cast<int>(y);
    const int x1 = std::min(x0 + 1, texture.cols - 1);
    const int y1 = std::min(y0 + 1, texture.rows - 1);
    const float fx = x - static_cast<float>(x0);
    const float fy = y - static_cast<float>(y0);
    const cv::Vec3f c = (texture(y0, x0) * (1 - fx) + texture(y0, x1) * fx) * (1 - fy) +
                        (texture(y1, x0) * (1 - fx) + texture(y1, x1) * fx) * fy;
    return {c[0], c[1], c[2]};
}

bool Scene::moves() const {
    return std::any_of(objects.begin(), objects.end(), [](const Object& o) { return o.motion.moves(); });
}

bool Scene::dynamic() const {
    return moves() || ambient_varies();
}

bool Scene::ambient_varies() const {
    return (flicker_hz > 0 && flicker_depth > 0) || !ambient_changes.empty();
}

Scene Scene::at(double t_s) const {
    Scene out = *this;
    for (Object& o : out.objects) {
        if (!o.motion.moves()) continue;
        const Eigen::Affine3f pose = o.motion.at(t_s).cast<float>();
        for (Eigen::Vector3f& v : o.vertices) v = pose * v;
    }
    return out;
}

double Scene::ambient_factor(double t_s) const {
    double level = 1.0;
    for (const AmbientChange& c : ambient_changes) {
        if (c.t_s <= t_s) level = c.ambient / ambient;
    }
    if (flicker_hz <= 0) return level;
    return level * (1.0 + flicker_depth * std::cos(2 * std::numbers::pi * flicker_hz * t_s));
}

void check_ambient_changes(const Scene& scene, const std::string& where) {
    double t = 0;
    for (const AmbientChange& c : scene.ambient_changes) {
        if (!(c.t_s >= t) || !(c.ambient >= 0) || !std::isfinite(c.ambient)) {
            throw std::invalid_argument(
                fmt::format("{}: expected changes in time order from 0 s, each ambient 0 or more (got {} at {} s)",
                            where, c.ambient, c.t_s));
        }
        t = c.t_s;
    }
    if (!scene.ambient_changes.empty() && !(scene.ambient > 0)) {
        throw std::invalid_argument(
            fmt::format("{}: the ambient before the changes is {}: expected above 0", where, scene.ambient));
    }
}

Object make_plane(const std::string& name, const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double width,
                  double height, const Eigen::Vector3f& albedo) {
    Object o{name, {}, {}, albedo};
    const auto [u, v] = basis(normal.normalized());
    const Eigen::Vector3d hu = u * (width / 2);
    const Eigen::Vector3d hv = v * (height / 2);
    add_quad(o, center - hu - hv, center + hu - hv, center + hu + hv, center - hu + hv);
    // Texture coordinates that show an image the right way round from the side the normal faces: u to the right
    // and v down as seen from there, camera frame y being down.
    const Eigen::Vector3d n = normal.normalized();
    const Eigen::Vector3d side = std::abs(n.y()) < 0.9 ? Eigen::Vector3d(0, -1, 0) : Eigen::Vector3d(0, 0, 1);
    const Eigen::Vector3d right = side.cross(n).normalized();
    const Eigen::Vector3d down = right.cross(n);
    for (const Eigen::Vector3f& p : o.vertices) {
        const Eigen::Vector3d d = p.cast<double>() - center;
        o.uv.emplace_back(static_cast<float>(d.dot(right) / width + 0.5),
                          static_cast<float>(d.dot(down) / height + 0.5));
    }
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

Object load_mesh(const std::string& name, const std::filesystem::path& path, double scale,
                 const Eigen::Vector3d& center, const Eigen::Vector3d& rotation, const Eigen::Vector3f& albedo) {
    Assimp::Importer importer;
    const aiScene* mesh_scene = importer.ReadFile(
        path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices);
    if (mesh_scene == nullptr || mesh_scene->mNumMeshes == 0) {
        throw std::runtime_error(fmt::format("{}: cannot read the mesh: {}", path.string(),
                                             mesh_scene == nullptr ? importer.GetErrorString() : "no mesh in it"));
    }
    Object o;
    o.name = name;
    o.albedo = albedo;
    bool has_uv = true;
    for (unsigned m = 0; m < mesh_scene->mNumMeshes; ++m) {
        const aiMesh* mesh = mesh_scene->mMeshes[m];
        const int base = static_cast<int>(o.vertices.size());
        has_uv = has_uv && mesh->HasTextureCoords(0);
        for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
            const aiVector3D& v = mesh->mVertices[i];
            o.vertices.emplace_back(v.x, v.y, v.z);
            if (mesh->HasTextureCoords(0)) {
                // Files put v up; our textures have it down.
                o.uv.emplace_back(mesh->mTextureCoords[0][i].x, 1.0f - mesh->mTextureCoords[0][i].y);
            }
        }
        for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices != 3) continue;  // points and lines
            o.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]),
                                     base + static_cast<int>(face.mIndices[1]),
                                     base + static_cast<int>(face.mIndices[2]));
        }
    }
    if (!has_uv) o.uv.clear();
    if (o.triangles.empty()) throw std::runtime_error(fmt::format("{}: the mesh has no triangles", path.string()));
    Eigen::AlignedBox3f box;
    for (const auto& v : o.vertices) box.extend(v);
    const Eigen::Vector3f middle = box.center();
    const Eigen::Matrix3f turn = quaternion(rotation).toRotationMatrix().cast<float>();
    for (auto& v : o.vertices) v = turn * ((v - middle) * static_cast<float>(scale)) + center.cast<float>();
    return o;
}

std::filesystem::path bunny_mesh_path() {
    if (const char* env = std::getenv("ERGBD_BUNNY"); env != nullptr && *env != '\0') return env;
    return ERGBD_BUNNY_PATH;
}

std::vector<std::string> builtin_scene_names() {
    return {"duck", "plane", "tilted-plane", "spheres", "colorchecker", "ball"};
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
        const auto& patches = colour::colorchecker_srgb();
        for (int i = 0; i < 24; ++i) {
            const double x = (i % 6 - 2.5) * 40.0;
            const double y = (i / 6 - 1.5) * 40.0;
            scene.objects.push_back(make_plane(fmt::format("patch {}", i + 1), {x, y, depth_mm}, toward_camera, 34, 34,
                                               colour::srgb_to_linear(patches[static_cast<std::size_t>(i)])));
        }
    } else if (name == "duck") {
        // A table top 90 mm below the optical axis, a wall behind, the bunny (150 mm tall) on the table left of
        // centre and a small colour checker (20 mm patches) standing on it to the right.
        const double table_y = 90;
        scene.objects.push_back(make_plane("wall", {0, 0, depth_mm + 300}, toward_camera, 5 * depth_mm, 4 * depth_mm,
                                           {0.55f, 0.55f, 0.5f}));
        scene.objects.push_back(
            make_plane("table", {0, table_y, depth_mm}, {0, -1, 0}, 4 * depth_mm, 600, {0.42f, 0.3f, 0.2f}));
        // The bunny's file has y up: turn it half a turn about x, so that it stands in the camera frame (y down),
        // and a little about the vertical to show its side.
        const Eigen::AngleAxisd turn(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
        const Eigen::Vector3d upright = turn.angle() * turn.axis();
        Object bunny =
            load_mesh("bunny", bunny_mesh_path(), 1.0, Eigen::Vector3d::Zero(), upright, {0.8f, 0.78f, 0.72f});
        Eigen::AlignedBox3f box;
        for (const auto& v : bunny.vertices) box.extend(v);
        const float s = 150.0f / box.sizes().y();
        const Eigen::Vector3f foot(-70.0f, static_cast<float>(table_y), static_cast<float>(depth_mm));
        for (auto& v : bunny.vertices) {
            v = (v - Eigen::Vector3f(box.center().x(), box.max().y(), box.center().z())) * s + foot;
        }
        scene.objects.push_back(std::move(bunny));
        const double chart_bottom = table_y - 5;
        scene.objects.push_back(make_plane("chart", {120, chart_bottom - 45, depth_mm - 20}, toward_camera, 140, 96,
                                           {0.03f, 0.03f, 0.03f}));
        const auto& patches = colour::colorchecker_srgb();
        for (int i = 0; i < 24; ++i) {
            const double x = 120 + (i % 6 - 2.5) * 22.0;
            const double y = chart_bottom - 45 + (i / 6 - 1.5) * 22.0;
            scene.objects.push_back(make_plane(fmt::format("patch {}", i + 1), {x, y, depth_mm - 21}, toward_camera, 19,
                                               19, colour::srgb_to_linear(patches[static_cast<std::size_t>(i)])));
        }
    } else if (name == "ball") {
        // A 40 mm ball thrown from the left across the view before a wall: up at 1.5 m/s, right at 1.2 m/s, falling
        // at g, so that it crosses about 130 mm in 0.1 s at its top.
        scene.objects.push_back(
            make_plane("wall", {0, 0, depth_mm + 200}, toward_camera, 5 * depth_mm, 4 * depth_mm, grey));
        Object ball = make_sphere("ball", {-90, 20, depth_mm}, 40, {0.75f, 0.35f, 0.1f});
        ball.motion.velocity = {1200, -1500, 0};
        ball.motion.acceleration = {0, 9810, 0};
        ball.motion.pivot = {-90, 20, depth_mm};
        ball.motion.spin = {0, 0, 6};
        scene.objects.push_back(std::move(ball));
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

// Rotations in files are [x, y, z] degrees, turned about x, then y, then z; inside, axis times angle in radians.
Eigen::Vector3d rotation_deg(const YAML::Node& n, const std::string& where) {
    const Eigen::Vector3d deg = vec3(n, where) * (std::numbers::pi / 180);
    const Eigen::AngleAxisd r(Eigen::AngleAxisd(deg.z(), Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(deg.y(), Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(deg.x(), Eigen::Vector3d::UnitX()));
    return r.angle() * r.axis();
}

cv::Mat3f load_texture(const std::filesystem::path& path) {
    const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (bgr.empty()) throw std::runtime_error(fmt::format("{}: cannot read the texture image", path.string()));
    cv::Mat3f linear(bgr.rows, bgr.cols);
    for (int y = 0; y < bgr.rows; ++y) {
        for (int x = 0; x < bgr.cols; ++x) {
            const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
            const Eigen::Vector3f l = colour::srgb_to_linear({c[2], c[1], c[0]});
            linear(y, x) = cv::Vec3f(l.x(), l.y(), l.z());
        }
    }
    return linear;
}

Motion load_motion(const YAML::Node& n, const Object& object, const std::string& where) {
    Motion m;
    Eigen::AlignedBox3f box;
    for (const auto& v : object.vertices) box.extend(v);
    m.pivot = n["pivot"] ? vec3(n["pivot"], where + ": pivot") : box.center().cast<double>();
    if (n["velocity"]) m.velocity = vec3(n["velocity"], where + ": velocity");
    if (n["acceleration"]) m.acceleration = vec3(n["acceleration"], where + ": acceleration");
    if (n["spin_deg_per_s"]) m.spin = vec3(n["spin_deg_per_s"], where + ": spin_deg_per_s") * (std::numbers::pi / 180);
    if (const YAML::Node keys = n["keyframes"]) {
        if (!keys.IsSequence()) throw std::runtime_error(fmt::format("{}: keyframes: expected a list", where));
        for (const auto& k : keys) {
            Motion::Keyframe f;
            if (!k["t"]) throw std::runtime_error(fmt::format("{}: keyframe: expected its time 't' (s)", where));
            f.t_s = k["t"].as<double>();
            if (!m.keyframes.empty() && !(f.t_s > m.keyframes.back().t_s)) {
                throw std::runtime_error(
                    fmt::format("{}: keyframe at {} s: expected after {} s", where, f.t_s, m.keyframes.back().t_s));
            }
            if (k["translation"]) f.translation = vec3(k["translation"], where + ": translation");
            if (k["rotation_deg"]) f.rotation = rotation_deg(k["rotation_deg"], where + ": rotation_deg");
            m.keyframes.push_back(f);
        }
    }
    return m;
}

}  // namespace

Scene load_scene(const std::filesystem::path& path) {
    const std::string file = path.string();
    YAML::Node root;
    if (std::filesystem::is_directory(path)) {  // yaml-cpp 0.7 would read it as empty and leak
        throw std::runtime_error(fmt::format("{}: is a folder, not a scene file", file));
    }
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
        if (const YAML::Node changes = root["ambient_changes"]) {
            for (const auto& c : changes) {
                scene.ambient_changes.push_back({c["t_s"].as<double>(), c["ambient"].as<double>()});
            }
            try {
                check_ambient_changes(scene,
                                      fmt::format("{}: line {}: ambient_changes", file, changes.Mark().line + 1));
            } catch (const std::invalid_argument& e) {
                throw std::runtime_error(e.what());
            }
        }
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
            } else if (type == "mesh") {
                if (!o["file"]) throw std::runtime_error(fmt::format("{}: mesh: expected its 'file'", where));
                scene.objects.push_back(load_mesh(
                    name, path.parent_path() / o["file"].as<std::string>(), o["scale"] ? o["scale"].as<double>() : 1.0,
                    o["center"] ? vec3(o["center"], where + ": center") : Eigen::Vector3d::Zero(),
                    o["rotation_deg"] ? rotation_deg(o["rotation_deg"], where + ": rotation_deg")
                                      : Eigen::Vector3d::Zero(),
                    albedo));
            } else {
                throw std::runtime_error(
                    fmt::format("{}: object type '{}': expected plane, box, sphere, cylinder or mesh", where, type));
            }
            Object& added = scene.objects.back();
            if (o["texture"]) {
                if (added.uv.empty()) {
                    throw std::runtime_error(fmt::format("{}: texture: this object has no texture coordinates", where));
                }
                added.texture = load_texture(path.parent_path() / o["texture"].as<std::string>());
            }
            if (o["motion"]) added.motion = load_motion(o["motion"], added, where + ": motion");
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
