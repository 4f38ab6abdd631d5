#pragma once
// A scene for the simulator: triangle meshes in the camera frame (mm) with linear-RGB albedos, and the room's
// ambient light. Planes, boxes, spheres and cylinders are tessellated finely enough that the ground truth they give
// is the surface the rays hit.

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ergbd::sim {

struct Object {
    std::string name;
    std::vector<Eigen::Vector3f> vertices;  ///< camera frame, mm
    std::vector<Eigen::Vector3i> triangles;
    Eigen::Vector3f albedo{0.8f, 0.8f, 0.8f};  ///< linear RGB reflectance, 0-1
};

struct Scene {
    std::string name;
    std::vector<Object> objects;
    /// Ambient irradiance in units of the projector's full white on a surface 600 mm away.
    double ambient = 0.02;
    double flicker_hz = 0;     ///< mains flicker of the ambient light (100 or 120 Hz), 0 for none
    double flicker_depth = 0;  ///< its relative amplitude, 0-1
};

Object make_plane(const std::string& name, const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double width,
                  double height, const Eigen::Vector3f& albedo);
Object make_box(const std::string& name, const Eigen::Vector3d& center, const Eigen::Vector3d& size,
                const Eigen::Vector3f& albedo);
Object make_sphere(const std::string& name, const Eigen::Vector3d& center, double radius, const Eigen::Vector3f& albedo,
                   int rings = 96);
Object make_cylinder(const std::string& name, const Eigen::Vector3d& base, const Eigen::Vector3d& axis, double radius,
                     double height, const Eigen::Vector3f& albedo, int segments = 128);

/// The 24 patches of the classic X-Rite ColorChecker as published in sRGB (8-bit), row by row.
const std::array<std::array<int, 3>, 24>& colorchecker_srgb();
/// sRGB (8-bit) to linear reflectance, and back.
Eigen::Vector3f srgb_to_linear(const std::array<int, 3>& srgb);
std::array<int, 3> linear_to_srgb(const Eigen::Vector3f& linear);

/// Built-in scenes: "plane" (fronto-parallel at depth_mm), "tilted-plane" (30 degrees about the vertical),
/// "spheres" (three spheres before a back wall), "colorchecker" (the 24 patches on a board at depth_mm).
Scene builtin_scene(const std::string& name, double depth_mm = 600);
std::vector<std::string> builtin_scene_names();
/// A YAML scene file (see docs/simulator.md). Throws std::runtime_error naming the file, line and key.
Scene load_scene(const std::filesystem::path& path);
/// A built-in name, or a file.
Scene scene_from_argument(const std::string& name_or_path, double depth_mm = 600);

}  // namespace ergbd::sim
