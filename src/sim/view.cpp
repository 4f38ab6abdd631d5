#include "ergbd/sim/view.hpp"

#include <cmath>
#include <stdexcept>

#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <opencv2/core/utility.hpp>

#include "ergbd/pattern/dmd.hpp"

namespace ergbd::sim {
namespace {

constexpr double kReferenceDistanceMm = 600;

// Owns an Embree device and scene built from the scene's meshes (geometry ID = object index).
class RayScene {
public:
    explicit RayScene(const Scene& scene) {
        device_ = rtcNewDevice(nullptr);
        if (device_ == nullptr) throw std::runtime_error("Embree could not start");
        scene_ = rtcNewScene(device_);
        for (const Object& o : scene.objects) {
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
            rtcCommitGeometry(g);
            rtcAttachGeometry(scene_, g);
            rtcReleaseGeometry(g);
        }
        rtcCommitScene(scene_);
    }
    ~RayScene() {
        rtcReleaseScene(scene_);
        rtcReleaseDevice(device_);
    }
    RayScene(const RayScene&) = delete;
    RayScene& operator=(const RayScene&) = delete;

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
        rtcIntersect1(scene_, &context, &rh);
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
        rtcOccluded1(scene_, &context, &ray);
        return ray.tfar < 0;  // Embree sets tfar to -inf on a hit
    }

private:
    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
};

}  // namespace

CameraView render_view(const Scene& scene, const rig::Rig& rig, int samples_per_side) {
    if (samples_per_side < 1 || samples_per_side > 8) {
        throw std::invalid_argument(fmt::format("samples_per_side {}: expected 1 to 8", samples_per_side));
    }
    const RayScene rays(scene);
    CameraView view;
    view.width = rig.camera.width;
    view.height = rig.camera.height;
    view.samples_per_side = samples_per_side;
    const int S = samples_per_side;
    view.samples.resize(static_cast<std::size_t>(view.width) * view.height * S * S);
    view.depth = cv::Mat1f(view.height, view.width, 0.0f);
    view.albedo = cv::Mat3f(view.height, view.width, cv::Vec3f(0, 0, 0));
    view.projector_x = cv::Mat1f(view.height, view.width, std::numeric_limits<float>::quiet_NaN());
    view.projector_y = view.projector_x.clone();
    const Eigen::Vector3f projector_center = rig.projector_center().cast<float>();
    const Eigen::Matrix3d R = rig.R;
    const Eigen::Vector3d T = rig.T;

    // Follows one camera ray: where it lands and how the projector sees that point.
    auto trace = [&](double u, double v, Sample& sample, float* depth, cv::Vec3f* albedo, float* px, float* py) {
        const Eigen::Vector3f dir = rig.camera.ray(u, v).cast<float>().normalized();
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
        const Eigen::Vector3d in_projector = R * point.cast<double>() + T;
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

    // Rows on OpenCV's threads: each pixel's rays write only that pixel (Embree's queries are thread-safe).
    cv::parallel_for_(cv::Range(0, view.height), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
            for (int x = 0; x < view.width; ++x) {
                Sample* pixel = &view.samples[(static_cast<std::size_t>(y) * view.width + x) * S * S];
                for (int sy = 0; sy < S; ++sy) {
                    for (int sx = 0; sx < S; ++sx) {
                        trace(x - 0.5 + (sx + 0.5) / S, y - 0.5 + (sy + 0.5) / S, pixel[sy * S + sx], nullptr, nullptr,
                              nullptr, nullptr);
                    }
                }
                Sample centre;
                trace(x, y, centre, &view.depth(y, x), &view.albedo(y, x), &view.projector_x(y, x),
                      &view.projector_y(y, x));
            }
        }
    });
    return view;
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
