#include "ergbd/sim/view.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <opencv2/core/utility.hpp>

#include "ergbd/pattern/dmd.hpp"

namespace ergbd::sim {
namespace {

constexpr double kReferenceDistanceMm = 600;

// Owns an Embree device and scene built from the scene's meshes (geometry ID = object index). `still_only`: the
// objects that do not move, alone. The moving ones can be moved (their vertices rewritten, their trees refitted).
class RayScene {
public:
    explicit RayScene(const Scene& scene, bool still_only = false) : scene_(scene) {
        device_ = rtcNewDevice(nullptr);
        if (device_ == nullptr) throw std::runtime_error("Embree could not start");
        scene_handle_ = rtcNewScene(device_);
        if (scene.moves() && !still_only) rtcSetSceneFlags(scene_handle_, RTC_SCENE_FLAG_DYNAMIC);
        for (std::size_t id = 0; id < scene.objects.size(); ++id) {
            const Object& o = scene.objects[id];
            const bool moving = o.motion.moves();
            if (still_only && moving) continue;
            RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
            auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                  3 * sizeof(float), o.vertices.size()));
            for (std::size_t i = 0; i < o.vertices.size(); ++i) {
                for (int k = 0; k < 3; ++k) v[3 * i + static_cast<std::size_t>(k)] = o.vertices[i][k];
            }
            auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                     3 * sizeof(unsigned), o.triangles.size()));
            for (std::size_t i = 0; i < o.triangles.size(); ++i) {
                for (int k = 0; k < 3; ++k)
                    t[3 * i + static_cast<std::size_t>(k)] = static_cast<unsigned>(o.triangles[i][k]);
            }
            if (moving) rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_REFIT);  // a rigid motion keeps its tree good
            rtcCommitGeometry(g);
            rtcAttachGeometryByID(scene_handle_, g, static_cast<unsigned>(id));
            if (moving) {
                moving_.push_back({id, g, v});  // kept: its vertices are rewritten at every move
            } else {
                rtcReleaseGeometry(g);
            }
        }
        rtcCommitScene(scene_handle_);
    }
    ~RayScene() {
        for (const Moving& m : moving_) rtcReleaseGeometry(m.geometry);
        rtcReleaseScene(scene_handle_);
        rtcReleaseDevice(device_);
    }
    RayScene(const RayScene&) = delete;
    RayScene& operator=(const RayScene&) = delete;

    /// Every moving object where it is at time t (seconds), as Scene::at() puts it.
    void move_to(double t_s) {
        for (const Moving& m : moving_) {
            const Object& o = scene_.objects[m.object];
            const Eigen::Affine3f pose = o.motion.at(t_s).cast<float>();
            for (std::size_t i = 0; i < o.vertices.size(); ++i) {
                const Eigen::Vector3f p = pose * o.vertices[i];
                for (int k = 0; k < 3; ++k) m.vertices[3 * i + static_cast<std::size_t>(k)] = p[k];
            }
            rtcUpdateGeometryBuffer(m.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
            rtcCommitGeometry(m.geometry);
        }
        rtcCommitScene(scene_handle_);
    }

    struct Hit {
        bool hit = false;
        float t = 0;
        unsigned object = 0;
        unsigned triangle = 0;
        float b1 = 0;  // barycentric coordinates of the hit on the triangle
        float b2 = 0;
        Eigen::Vector3f normal;  // unnormalised geometric normal
    };
    Hit intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir) const {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRayHit rh{};
        rh.ray.org_x = origin.x();
        rh.ray.org_y = origin.y();
        rh.ray.org_z = origin.z();
        rh.ray.dir_x = dir.x();
        rh.ray.dir_y = dir.y();
        rh.ray.dir_z = dir.z();
        rh.ray.tnear = 0;
        rh.ray.tfar = std::numeric_limits<float>::infinity();
        rh.ray.mask = 0xFFFFFFFF;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene_handle_, &context, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return {};
        return {true,
                rh.ray.tfar,
                rh.hit.geomID,
                rh.hit.primID,
                rh.hit.u,
                rh.hit.v,
                {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z}};
    }
    bool occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float distance) const {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRay ray{};
        ray.org_x = origin.x();
        ray.org_y = origin.y();
        ray.org_z = origin.z();
        ray.dir_x = dir.x();
        ray.dir_y = dir.y();
        ray.dir_z = dir.z();
        ray.tnear = 1e-3f * distance;  // leave the surface the ray starts on
        ray.tfar = distance * (1 - 1e-4f);
        ray.mask = 0xFFFFFFFF;
        rtcOccluded1(scene_handle_, &context, &ray);
        return ray.tfar < 0;  // Embree sets tfar to -inf on a hit
    }

private:
    struct Moving {
        std::size_t object;
        RTCGeometry geometry;
        float* vertices;
    };
    const Scene& scene_;
    RTCDevice device_ = nullptr;
    RTCScene scene_handle_ = nullptr;
    std::vector<Moving> moving_;
};

// A pixel's rays, as unit directions: its S x S sub-pixel rays, then its centre's (the ground truth's).
void pixel_rays(const rig::Rig& rig, int x, int y, int S, Eigen::Vector3f* out) {
    for (int sy = 0; sy < S; ++sy) {
        for (int sx = 0; sx < S; ++sx) {
            *out++ = rig.camera.ray(x - 0.5 + (sx + 0.5) / S, y - 0.5 + (sy + 0.5) / S).cast<float>().normalized();
        }
    }
    *out = rig.camera.ray(x, y).cast<float>().normalized();
}

CameraView empty_view(const rig::Rig& rig, int samples_per_side) {
    if (samples_per_side < 1 || samples_per_side > 8) {
        throw std::invalid_argument(fmt::format("samples_per_side {}: expected 1 to 8", samples_per_side));
    }
    CameraView view;
    view.width = rig.camera.width;
    view.height = rig.camera.height;
    view.samples_per_side = samples_per_side;
    view.samples.resize(static_cast<std::size_t>(view.width) * view.height * view.samples_per_pixel());
    view.depth = cv::Mat1f(view.height, view.width, 0.0f);
    view.albedo = cv::Mat3f(view.height, view.width, cv::Vec3f(0, 0, 0));
    view.projector_x = cv::Mat1f(view.height, view.width, std::numeric_limits<float>::quiet_NaN());
    view.projector_y = view.projector_x.clone();
    return view;
}

// Follows one pixel's rays (pixel_rays()) into `view`: where each lands and how the projector sees that point.
void trace_pixel(const RayScene& rays, const Scene& scene, const rig::Rig& rig, int x, int y,
                 const Eigen::Vector3f* dirs, CameraView& view) {
    const Eigen::Vector3f projector_center = rig.projector_center().cast<float>();
    auto trace = [&](const Eigen::Vector3f& dir, Sample& sample, float* depth, cv::Vec3f* albedo, float* px,
                     float* py) {
        sample = Sample{};
        const RayScene::Hit hit = rays.intersect(Eigen::Vector3f::Zero(), dir);
        if (!hit.hit) return;
        const Eigen::Vector3f point = dir * hit.t;
        const Eigen::Vector3f a = scene.objects[hit.object].albedo_at(hit.triangle, hit.b1, hit.b2);
        sample.albedo = {a.x(), a.y(), a.z()};
        if (depth != nullptr) {
            *depth = point.z();
            *albedo = cv::Vec3f(a.x(), a.y(), a.z());
        }
        const Eigen::Vector3f to_projector = projector_center - point;
        const float distance = to_projector.norm();
        const Eigen::Vector3f l = to_projector / distance;
        Eigen::Vector3f n = hit.normal.normalized();
        if (n.dot(dir) > 0) n = -n;  // face the camera
        const float cos_incidence = n.dot(l);
        if (cos_incidence <= 0 || rays.occluded(point, l, distance)) return;
        const Eigen::Vector3d in_projector = rig.R * point.cast<double>() + rig.T;
        if (in_projector.z() <= 0) return;
        const Eigen::Vector2d p = rig.projector.project(in_projector);
        const auto [column, row] = pattern::Dmd::mirror_at(p.x(), p.y());
        if (!pattern::Dmd::contains(column, row)) return;
        sample.mirror = row * pattern::Dmd::kColumns + column;
        sample.shade = static_cast<float>(cos_incidence * std::pow(kReferenceDistanceMm / distance, 2));
        if (px != nullptr) {
            *px = static_cast<float>(p.x());
            *py = static_cast<float>(p.y());
        }
    };
    const int spp = view.samples_per_pixel();
    Sample* pixel = &view.samples[(static_cast<std::size_t>(y) * view.width + x) * static_cast<std::size_t>(spp)];
    // One sample a pixel is its centre's ray: traced once.
    const int samples = spp == 1 && dirs[0] == dirs[1] ? 0 : spp;
    for (int k = 0; k < samples; ++k) trace(dirs[k], pixel[k], nullptr, nullptr, nullptr, nullptr);
    view.depth(y, x) = 0;
    view.albedo(y, x) = cv::Vec3f(0, 0, 0);
    view.projector_x(y, x) = view.projector_y(y, x) = std::numeric_limits<float>::quiet_NaN();
    Sample centre;
    trace(dirs[spp], centre, &view.depth(y, x), &view.albedo(y, x), &view.projector_x(y, x), &view.projector_y(y, x));
    if (samples == 0) pixel[0] = centre;
}

}  // namespace

CameraView render_view(const Scene& scene, const rig::Rig& rig, int samples_per_side) {
    CameraView view = empty_view(rig, samples_per_side);
    const RayScene rays(scene);
    const int S = samples_per_side;
    // Rows on OpenCV's threads: each pixel's rays write only that pixel (Embree's queries are thread-safe).
    cv::parallel_for_(cv::Range(0, view.height), [&](const cv::Range& rows) {
        std::vector<Eigen::Vector3f> dirs(static_cast<std::size_t>(S * S + 1));
        for (int y = rows.start; y < rows.end; ++y) {
            for (int x = 0; x < view.width; ++x) {
                pixel_rays(rig, x, y, S, dirs.data());
                trace_pixel(rays, scene, rig, x, y, dirs.data(), view);
            }
        }
    });
    return view;
}

// The pixels are grouped in tiles; a tile's rays, and the still surfaces they land on as the projector sees them,
// are each bounded by a cone. A moving object's bounding sphere outside both cones cannot change the tile.
struct MovingView::Impl {
    static constexpr int kTile = 8;
    struct Cone {
        Eigen::Vector3f axis = Eigen::Vector3f::UnitZ();
        float half_angle = -1;  // radians; negative: nothing to bound
        float far = 0;          // the farthest point's distance from the apex (the shadow cone's)
    };
    struct Sphere {
        std::size_t object;
        Eigen::Vector3f centre;  // at time 0
        float radius;
    };

    Scene scene;
    rig::Rig rig;
    RayScene rays;
    CameraView view;
    int tiles_x = 0, tiles_y = 0;
    std::vector<Eigen::Vector3f> dirs;  // per pixel, pixel_rays()
    std::vector<Cone> seen, shadowed;   // per tile: its rays from the camera; its still surfaces from the projector
    std::vector<Sphere> spheres;
    double last_t = 0;
    bool first = true;

    Impl(const Scene& s, const rig::Rig& r, int samples_per_side)
        : scene(s), rig(r), rays(scene), view(empty_view(rig, samples_per_side)) {
        const int per_pixel = view.samples_per_pixel() + 1;
        const auto n = static_cast<std::size_t>(view.width) * static_cast<std::size_t>(view.height);
        dirs.resize(n * static_cast<std::size_t>(per_pixel));
        cv::parallel_for_(cv::Range(0, view.height), [&](const cv::Range& rows) {
            for (int y = rows.start; y < rows.end; ++y) {
                for (int x = 0; x < view.width; ++x)
                    pixel_rays(rig, x, y, view.samples_per_side, &dirs[pixel(x, y) * per_pixel]);
            }
        });
        tiles_x = (view.width + kTile - 1) / kTile;
        tiles_y = (view.height + kTile - 1) / kTile;
        seen.resize(static_cast<std::size_t>(tiles_x * tiles_y));
        shadowed.resize(seen.size());
        const RayScene still(scene, true);
        const Eigen::Vector3f projector = rig.projector_center().cast<float>();
        cv::parallel_for_(cv::Range(0, tiles_x * tiles_y), [&](const cv::Range& range) {
            std::vector<Eigen::Vector3f> from_camera, from_projector;
            for (int tile = range.start; tile < range.end; ++tile) {
                from_camera.clear();
                from_projector.clear();
                for_each_pixel(tile, [&](int x, int y) {
                    for (int k = 0; k < per_pixel; ++k) {
                        const Eigen::Vector3f& d = dirs[pixel(x, y) * per_pixel + static_cast<std::size_t>(k)];
                        from_camera.push_back(d);
                        const RayScene::Hit hit = still.intersect(Eigen::Vector3f::Zero(), d);
                        if (hit.hit) from_projector.push_back(d * hit.t - projector);
                    }
                });
                seen[static_cast<std::size_t>(tile)] = bound(from_camera);
                shadowed[static_cast<std::size_t>(tile)] = bound(from_projector);
            }
        });
        for (std::size_t id = 0; id < scene.objects.size(); ++id) {
            const Object& o = scene.objects[id];
            if (!o.motion.moves() || o.vertices.empty()) continue;
            Eigen::AlignedBox3f box;
            for (const auto& v : o.vertices) box.extend(v);
            float radius = 0;
            for (const auto& v : o.vertices) radius = std::max(radius, (v - box.center()).norm());
            spheres.push_back({id, box.center(), radius * 1.001f + 1e-3f});
        }
    }

    [[nodiscard]] std::size_t pixel(int x, int y) const {
        return static_cast<std::size_t>(y) * static_cast<std::size_t>(view.width) + static_cast<std::size_t>(x);
    }

    template <typename F>
    void for_each_pixel(int tile, F&& f) const {
        const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
        for (int y = y0; y < std::min(y0 + kTile, view.height); ++y) {
            for (int x = x0; x < std::min(x0 + kTile, view.width); ++x) f(x, y);
        }
    }

    // The narrowest cone about the mean direction that holds every vector (and their farthest length).
    static Cone bound(const std::vector<Eigen::Vector3f>& vectors) {
        Cone cone;
        if (vectors.empty()) return cone;
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        for (const auto& v : vectors) sum += v.normalized();
        cone.axis = sum.normalized();
        cone.half_angle = 0;
        for (const auto& v : vectors) {
            cone.half_angle =
                std::max(cone.half_angle, std::acos(std::clamp(cone.axis.dot(v.normalized()), -1.0f, 1.0f)));
            cone.far = std::max(cone.far, v.norm());
        }
        return cone;
    }

    // Whether a sphere seen from `apex` can meet the cone's rays (shadow: and lie before its farthest point).
    static bool meets(const Cone& cone, const Eigen::Vector3f& apex, const Eigen::Vector3f& centre, float radius,
                      bool shadow) {
        if (cone.half_angle < 0) return false;
        const Eigen::Vector3f to = centre - apex;
        const float distance = to.norm();
        if (distance <= radius) return true;
        if (shadow && cone.far < distance - radius) return false;
        const float angle = std::acos(std::clamp(cone.axis.dot(to / distance), -1.0f, 1.0f));
        return angle <= cone.half_angle + std::asin(radius / distance) + 1e-4f;
    }

    void mark(double t_s, std::vector<std::uint8_t>& tiles) const {
        const Eigen::Vector3f projector = rig.projector_center().cast<float>();
        for (const Sphere& s : spheres) {
            const Eigen::Vector3f c = scene.objects[s.object].motion.at(t_s).cast<float>() * s.centre;
            for (std::size_t t = 0; t < tiles.size(); ++t) {
                if (!tiles[t] && (meets(seen[t], Eigen::Vector3f::Zero(), c, s.radius, false) ||
                                  meets(shadowed[t], projector, c, s.radius, true))) {
                    tiles[t] = 1;
                }
            }
        }
    }

    const CameraView& at(double t_s, std::vector<std::uint32_t>& changed) {
        changed.clear();
        std::vector<std::uint8_t> tiles(seen.size(), first ? 1 : 0);
        if (!first) {
            mark(last_t, tiles);
            mark(t_s, tiles);
        }
        for (std::size_t t = 0; t < tiles.size(); ++t) {
            if (tiles[t])
                for_each_pixel(static_cast<int>(t),
                               [&](int x, int y) { changed.push_back(static_cast<std::uint32_t>(pixel(x, y))); });
        }
        rays.move_to(t_s);
        const auto per_pixel = static_cast<std::size_t>(view.samples_per_pixel() + 1);
        cv::parallel_for_(cv::Range(0, static_cast<int>(changed.size())), [&](const cv::Range& range) {
            for (int k = range.start; k < range.end; ++k) {
                const std::uint32_t i = changed[static_cast<std::size_t>(k)];
                const int x = static_cast<int>(i % static_cast<std::uint32_t>(view.width));
                const int y = static_cast<int>(i / static_cast<std::uint32_t>(view.width));
                trace_pixel(rays, scene, rig, x, y, &dirs[i * per_pixel], view);
            }
        });
        std::sort(changed.begin(), changed.end());
        last_t = t_s;
        first = false;
        return view;
    }
};

MovingView::MovingView(const Scene& scene, const rig::Rig& rig, int samples_per_side)
    : impl_(std::make_unique<Impl>(scene, rig, samples_per_side)) {}

MovingView::~MovingView() = default;

const CameraView& MovingView::at(double t_s, std::vector<std::uint32_t>& changed) {
    return impl_->at(t_s, changed);
}

const CameraView& MovingView::view() const {
    return impl_->view;
}

namespace {

// How the sensor weighs each LED, normalised so that white light on a white surface counts 1; and the ambient light,
// as white as the projector's.
struct LightWeights {
    std::array<float, 3> led{};
    std::array<float, 3> ambient{};
};

LightWeights light_weights(const rig::Rig& rig, const Scene& scene, pattern::Led led,
                           const LedScale& scale = {1, 1, 1}) {
    double total = 0;
    for (int c = 0; c < 3; ++c)
        total += rig.led_power[static_cast<std::size_t>(c)] * rig.sensor_response[static_cast<std::size_t>(c)];
    LightWeights w;
    for (int c = 0; c < 3; ++c) {
        const auto k = static_cast<std::size_t>(c);
        const bool on = (static_cast<unsigned>(led) >> c) & 1u;
        const double white = rig.led_power[k] * rig.sensor_response[k] / total;
        w.led[k] = on ? static_cast<float>(white * scale[k]) : 0.0f;
        w.ambient[k] = static_cast<float>(scene.ambient * white);
    }
    return w;
}

}  // namespace

std::vector<float> pattern_irradiance(const CameraView& view, const rig::Rig& rig, const Scene& scene,
                                      const cv::Mat1b& native, pattern::Led led, const LedScale& scale) {
    CV_Assert(native.isContinuous() && native.rows == pattern::Dmd::kRows && native.cols == pattern::Dmd::kColumns);
    const LightWeights w = light_weights(rig, scene, led, scale);
    const int spp = view.samples_per_pixel();
    const float per_sample = 1.0f / static_cast<float>(spp);
    const unsigned char* mirrors = native.ptr<unsigned char>(0);
    std::vector<float> irradiance(static_cast<std::size_t>(view.width) * view.height);
    for (std::size_t p = 0; p < irradiance.size(); ++p) {
        const Sample* s = &view.samples[p * static_cast<std::size_t>(spp)];
        float sum = 0;
        for (int k = 0; k < spp; ++k) {
            const Sample& q = s[k];
            const auto& a = q.albedo;
            float lit = 0;
            if (q.mirror >= 0 && mirrors[q.mirror] != 0) {
                lit = q.shade * (w.led[0] * a[0] + w.led[1] * a[1] + w.led[2] * a[2]);
            }
            sum += lit + w.ambient[0] * a[0] + w.ambient[1] * a[1] + w.ambient[2] * a[2];
        }
        irradiance[p] = sum * per_sample;
    }
    return irradiance;
}

PatternLights::PatternLights(const CameraView& view, const rig::Rig& rig, const Scene& scene, int states)
    : view_(view),
      rig_(rig),
      scene_(scene),
      states_(states),
      words_(static_cast<std::size_t>(states + 63) / 64),
      on_(words_ * pattern::Dmd::kRows * pattern::Dmd::kColumns, 0),
      led_weight_(static_cast<std::size_t>(states)),
      ambient_weight_(light_weights(rig, scene, pattern::Led::Off).ambient) {}

void PatternLights::set_state(int s, const cv::Mat1b& native, pattern::Led led, const LedScale& scale) {
    CV_Assert(native.isContinuous() && native.rows == pattern::Dmd::kRows && native.cols == pattern::Dmd::kColumns);
    CV_Assert(s >= 0 && s < states_);
    led_weight_[static_cast<std::size_t>(s)] = light_weights(rig_, scene_, led, scale).led;
    const unsigned char* mirrors = native.ptr<unsigned char>(0);
    const std::uint64_t bit = std::uint64_t{1} << (s % 64);
    const auto word = static_cast<std::size_t>(s / 64);
    const std::size_t mirror_count = native.total();
    for (std::size_t m = 0; m < mirror_count; ++m) {
        if (mirrors[m] != 0) on_[m * words_ + word] |= bit;
    }
}

void PatternLights::pixel(std::size_t pixel, float* out) const {
    const int spp = view_.samples_per_pixel();
    const float per_sample = 1.0f / static_cast<float>(spp);
    const auto n = static_cast<std::size_t>(states_);
    std::fill(out, out + n, 0.0f);
    // The same operations in the same order as pattern_irradiance(), state by state: the same floats.
    const Sample* s = &view_.samples[pixel * static_cast<std::size_t>(spp)];
    for (int k = 0; k < spp; ++k) {
        const Sample& q = s[k];
        const auto& a = q.albedo;
        const float a0 = ambient_weight_[0] * a[0];
        const float a1 = ambient_weight_[1] * a[1];
        const float a2 = ambient_weight_[2] * a[2];
        const std::uint64_t* on = q.mirror >= 0 ? &on_[static_cast<std::size_t>(q.mirror) * words_] : nullptr;
        for (std::size_t st = 0; st < n; ++st) {
            float lit = 0;
            if (on != nullptr && ((on[st / 64] >> (st % 64)) & 1u) != 0) {
                const auto& w = led_weight_[st];
                lit = q.shade * (w[0] * a[0] + w[1] * a[1] + w[2] * a[2]);
            }
            out[st] += lit + a0 + a1 + a2;  // in pattern_irradiance()'s order
        }
    }
    for (std::size_t st = 0; st < n; ++st) out[st] *= per_sample;
}

}  // namespace ergbd::sim
