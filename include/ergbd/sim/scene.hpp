#pragma once
// A scene for the simulator: triangle meshes in the camera frame (mm) with linear-RGB albedos, and the room's
// ambient light. Planes, boxes, spheres and cylinders are tessellated finely enough that the ground truth they give
// is the surface the rays hit.

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace ergbd::sim {

/// How an object moves, about its pivot: either keyframes (translation and rotation interpolated linearly between
/// them, held before the first and after the last), or a constant velocity, acceleration (a thrown ball) and spin.
struct Motion {
    struct Keyframe {
        double t_s = 0;
        Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< mm
        Eigen::Vector3d rotation = Eigen::Vector3d::Zero();     ///< axis times angle, radians
    };
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< mm/s
    Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  ///< mm/s^2 (gravity is +y in the camera frame)
    Eigen::Vector3d spin = Eigen::Vector3d::Zero();          ///< axis times rate, radians/s
    Eigen::Vector3d pivot = Eigen::Vector3d::Zero();         ///< camera frame, mm: what the rotation turns about
    std::vector<Keyframe> keyframes;                         ///< by time; if any, they replace the above

    [[nodiscard]] bool moves() const;
    /// Where a point of the object at time 0 is at time t (seconds).
    [[nodiscard]] Eigen::Affine3d at(double t_s) const;
};

struct Object {
    std::string name;
    std::vector<Eigen::Vector3f> vertices;  ///< camera frame at time 0, mm
    std::vector<Eigen::Vector3i> triangles;
    Eigen::Vector3f albedo{0.8f, 0.8f, 0.8f};  ///< linear RGB reflectance, 0-1
    /// Optional texture: linear RGB reflectance, looked up at per-vertex texture coordinates (0-1, v down); it
    /// replaces `albedo`.
    cv::Mat3f texture{};
    std::vector<Eigen::Vector2f> uv{};
    Motion motion{};

    /// The reflectance where the ray hit triangle `triangle` at barycentric (b1, b2).
    [[nodiscard]] Eigen::Vector3f albedo_at(unsigned triangle, float b1, float b2) const;
};

/// The room's light switched: from t_s on, the ambient is `ambient` (flicker, if any, scales it as before).
struct AmbientChange {
    double t_s = 0;
    double ambient = 0;
};

struct Scene {
    std::string name;
    std::vector<Object> objects;
    /// Ambient irradiance in units of the projector's full white on a surface 600 mm away.
    double ambient = 0.02;
    double flicker_hz = 0;                       ///< mains flicker of the ambient light (100 or 120 Hz), 0 for none
    double flicker_depth = 0;                    ///< its relative amplitude, 0-1: ambient x (1 + depth cos(2 pi f t))
    std::vector<AmbientChange> ambient_changes;  ///< by time (the ambient before the first must be above 0)

    /// Whether anything changes with time (moving objects, flicker or the room's light switched).
    [[nodiscard]] bool dynamic() const;
    [[nodiscard]] bool moves() const;
    /// The scene with every object where it is at time t (seconds).
    [[nodiscard]] Scene at(double t_s) const;
    /// The ambient light at time t against `ambient` (1 without flicker or changes).
    [[nodiscard]] double ambient_factor(double t_s) const;
    /// Whether the ambient light changes with time (flicker or changes).
    [[nodiscard]] bool ambient_varies() const;
};

/// Throws std::invalid_argument, `where` first, unless the ambient changes are in time order, at 0 s or later, not
/// negative, and the ambient before them above 0 (they scale it).
void check_ambient_changes(const Scene& scene, const std::string& where);

/// A triangle mesh from a PLY, OBJ or OFF file (or anything else assimp reads), in the file's units times `scale`,
/// rotated by `rotation` (axis times angle, radians) about its bounding box's centre, which lands at `center`; its
/// texture coordinates are kept. Throws std::runtime_error naming the file.
Object load_mesh(const std::string& name, const std::filesystem::path& path, double scale,
                 const Eigen::Vector3d& center, const Eigen::Vector3d& rotation, const Eigen::Vector3f& albedo);
/// The Stanford bunny that Debian's libcgal-demo ships (extracted at build time), or $ERGBD_BUNNY.
std::filesystem::path bunny_mesh_path();

Object make_plane(const std::string& name, const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double width,
                  double height, const Eigen::Vector3f& albedo);
Object make_box(const std::string& name, const Eigen::Vector3d& center, const Eigen::Vector3d& size,
                const Eigen::Vector3f& albedo);
Object make_sphere(const std::string& name, const Eigen::Vector3d& center, double radius, const Eigen::Vector3f& albedo,
                   int rings = 96);
Object make_cylinder(const std::string& name, const Eigen::Vector3d& base, const Eigen::Vector3d& axis, double radius,
                     double height, const Eigen::Vector3f& albedo, int segments = 128);

/// Built-in scenes: "duck" (the default: the Stanford bunny on a table beside a colour checker, before a wall),
/// "plane" (fronto-parallel at depth_mm), "tilted-plane" (30 degrees about the vertical), "spheres" (three spheres
/// before a back wall), "colorchecker" (the 24 patches on a board at depth_mm), "ball" (a ball thrown across the
/// view on a parabola, before a wall: dynamic).
Scene builtin_scene(const std::string& name, double depth_mm = 600);
std::vector<std::string> builtin_scene_names();
/// A YAML scene file (see docs/simulator.md). Throws std::runtime_error naming the file, line and key.
Scene load_scene(const std::filesystem::path& path);
/// A built-in name, or a file.
Scene scene_from_argument(const std::string& name_or_path, double depth_mm = 600);

}  // namespace ergbd::sim
