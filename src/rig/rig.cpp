#include "ergbd/rig/rig.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "ergbd/io/errors.hpp"
#include "ergbd/io/text_file.hpp"
#include "ergbd/pattern/dmd.hpp"

namespace ergbd::rig {

Eigen::Vector2d Intrinsics::distort(const Eigen::Vector2d& xy) const {
    const double x = xy.x();
    const double y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1 + dist[0] * r2 + dist[1] * r2 * r2 + dist[4] * r2 * r2 * r2;
    return {x * radial + 2 * dist[2] * x * y + dist[3] * (r2 + 2 * x * x),
            y * radial + dist[2] * (r2 + 2 * y * y) + 2 * dist[3] * x * y};
}

Eigen::Vector2d Intrinsics::project(const Eigen::Vector3d& p) const {
    const Eigen::Vector2d d = distort({p.x() / p.z(), p.y() / p.z()});
    return {fx * d.x() + cx, fy * d.y() + cy};
}

Eigen::Vector3d Intrinsics::ray(double u, double v) const {
    // Undistortion by Newton's method on distort(xy) = target: three or four steps to machine precision for real
    // lenses' distortion, where the plain fixed-point iteration needs a dozen.
    const Eigen::Vector2d target((u - cx) / fx, (v - cy) / fy);
    const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
    Eigen::Vector2d xy = target;
    for (int i = 0; i < 20; ++i) {
        const double x = xy.x();
        const double y = xy.y();
        const double r2 = x * x + y * y;
        const double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
        const double dradial = k1 + 2 * k2 * r2 + 3 * k3 * r2 * r2;  // d radial / d r2
        const Eigen::Vector2d error = distort(xy) - target;
        const double jxx = radial + 2 * x * x * dradial + 2 * p1 * y + 6 * p2 * x;
        const double jxy = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y;
        const double jyy = radial + 2 * y * y * dradial + 6 * p1 * y + 2 * p2 * x;
        const double det = jxx * jyy - jxy * jxy;
        if (det == 0) break;
        const Eigen::Vector2d step((jyy * error.x() - jxy * error.y()) / det,
                                   (jxx * error.y() - jxy * error.x()) / det);
        xy -= step;
        if (step.squaredNorm() < 1e-26) break;
    }
    return {xy.x(), xy.y(), 1.0};
}

Rig default_rig() {
    Rig rig;
    rig.camera = {640, 480, 800.0, 800.0, 319.5, 239.5, {-0.08, 0.02, 0.0, 0.0, 0.0}};
    const double f_proj = 1.2 * pattern::Dmd::kOrthoWidth;  // throw ratio 1.2: image width = distance / 1.2
    rig.projector = {pattern::Dmd::kOrthoWidth,
                     pattern::Dmd::kOrthoHeight,
                     f_proj,
                     f_proj,
                     (pattern::Dmd::kOrthoWidth - 1) / 2.0,
                     (pattern::Dmd::kOrthoHeight - 1) / 2.0,
                     {0.02, 0.0, 0.0, 0.0, 0.0}};
    // The projector 120 mm to the camera's right, turned left (about y) so that the axes cross 600 mm ahead.
    const Eigen::Vector3d center(120.0, 0.0, 0.0);
    const double yaw = std::atan2(120.0, 600.0);
    const Eigen::Matrix3d to_projector = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
    rig.R = to_projector;
    rig.T = -rig.R * center;
    rig.led_power = {0.85, 1.0, 0.75};
    rig.sensor_response = {0.9, 1.0, 0.65};  // a monochrome CMOS pixel: less blue than red or green
    return rig;
}

namespace {

cv::Mat to_cv(const Intrinsics& k) {
    return (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
}

// The numbers of a node written either as an OpenCV matrix or as a plain sequence (a rig's are a few: a matrix
// that declares more is refused before OpenCV allocates what it declares).
std::vector<double> numbers(const cv::FileNode& node, const std::string& file, double most = 64) {
    std::vector<double> v;
    if (node.empty()) return v;
    if (node.isSeq()) {
        node >> v;
        return v;
    }
    if (!node.isMap()) return v;
    const double rows = node["rows"].real(), cols = node["cols"].real();
    if (!(rows >= 0 && cols >= 0 && rows * cols <= most)) {
        throw std::runtime_error(fmt::format("{}: '{}': a matrix of {} x {}: expected at most {} numbers", file,
                                             node.name(), rows, cols, most));
    }
    cv::Mat m;
    node >> m;
    m.convertTo(m, CV_64F);
    return {m.begin<double>(), m.end<double>()};
}

// `rows_first`: the size is [height, width], as ESL's img_shape and proj_shape are (numpy's shape).
void read_intrinsics(const cv::FileStorage& fs, const char* K_key, const char* kc_key, const char* size_key,
                     bool rows_first, Intrinsics& k, const std::string& file) {
    const std::vector<double> K = numbers(fs[K_key], file);
    const std::vector<double> size = numbers(fs[size_key], file);
    const std::vector<double> kc = numbers(fs[kc_key], file);
    if (K.size() != 9) throw std::runtime_error(fmt::format("{}: '{}' is missing or not 3x3", file, K_key));
    if (size.size() != 2) {
        throw std::runtime_error(fmt::format("{}: '{}' is missing (expected [{}])", file, size_key,
                                             rows_first ? "height, width" : "width, height"));
    }
    k.fx = K[0];
    k.fy = K[4];
    k.cx = K[2];
    k.cy = K[5];
    // Checked before the conversion: a double out of int's range does not convert.
    for (const double side : size) {
        if (!(side >= 1 && side <= 100'000 && side == std::floor(side))) {
            throw std::runtime_error(
                fmt::format("{}: '{}' holds {}: expected whole numbers of pixels, 1 to 100000", file, size_key, side));
        }
    }
    k.width = static_cast<int>(size[rows_first ? 1 : 0]);
    k.height = static_cast<int>(size[rows_first ? 0 : 1]);
    k.dist = {};
    for (std::size_t i = 0; i < std::min<std::size_t>(5, kc.size()); ++i) k.dist[i] = kc[i];
}

void check_intrinsics(const Intrinsics& k, const char* which, const std::string& file) {
    const bool finite = std::isfinite(k.cx) && std::isfinite(k.cy) &&
                        std::all_of(k.dist.begin(), k.dist.end(), [](double d) { return std::isfinite(d); });
    if (k.width < 1 || k.height < 1 || k.width > 100'000 || k.height > 100'000) {
        throw std::runtime_error(fmt::format("{}: the {}'s size {} x {}: expected 1 to 100000 pixels a side", file,
                                             which, k.width, k.height));
    }
    if (!(k.fx > 0 && k.fy > 0 && std::isfinite(k.fx) && std::isfinite(k.fy)) || !finite) {
        throw std::runtime_error(
            fmt::format("{}: the {}'s intrinsics: expected positive focal lengths and finite numbers (fx {}, fy {})",
                        file, which, k.fx, k.fy));
    }
}

// What the rest of the library assumes of a rig: sizes and focal lengths that make sense, a rotation, a baseline.
void check_rig(const Rig& rig, const std::string& file) {
    check_intrinsics(rig.camera, "camera", file);
    check_intrinsics(rig.projector, "projector", file);
    const double orthogonality = (rig.R.transpose() * rig.R - Eigen::Matrix3d::Identity()).norm();
    if (!(orthogonality < 1e-6) || !(rig.R.determinant() > 0)) {
        throw std::runtime_error(fmt::format("{}: 'R' is not a rotation (|R^T R - I| = {:.3g})", file, orthogonality));
    }
    if (!rig.T.allFinite() || !(rig.T.norm() > 0)) {
        throw std::runtime_error(
            fmt::format("{}: 'T' must be finite and not zero (the camera and the projector "
                        "cannot be at one place)",
                        file));
    }
}

}  // namespace

void save_rig(const Rig& rig, const std::filesystem::path& path) {
    // Made in memory, written whole (io/text_file.hpp): a failed run leaves no rig that looks done.
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "units"
       << "mm";
    fs << "cam_size" << std::vector<int>{rig.camera.width, rig.camera.height};
    fs << "cam_K" << to_cv(rig.camera);
    fs << "cam_kc" << cv::Mat(1, 5, CV_64F, const_cast<double*>(rig.camera.dist.data())).clone();
    fs << "cam_pixel_pitch_um" << rig.camera_pixel_pitch_um;
    fs << "proj_size" << std::vector<int>{rig.projector.width, rig.projector.height};
    fs << "proj_units"
       << "DMD orthogonal units (half a mirror column, 5.4 um); 1824 x 1140";
    fs << "proj_K" << to_cv(rig.projector);
    fs << "proj_kc" << cv::Mat(1, 5, CV_64F, const_cast<double*>(rig.projector.dist.data())).clone();
    cv::Mat R(3, 3, CV_64F);
    cv::Mat T(3, 1, CV_64F);
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) R.at<double>(r, c) = rig.R(r, c);
        T.at<double>(r) = rig.T(r);
    }
    fs << "R" << R << "T" << T;
    fs << "led_power_rgb" << std::vector<double>(rig.led_power.begin(), rig.led_power.end());
    fs << "sensor_response_rgb" << std::vector<double>(rig.sensor_response.begin(), rig.sensor_response.end());
    fs << "colour_gain_rgb" << std::vector<double>(rig.colour.gain.begin(), rig.colour.gain.end());
    if (rig.colour.matrix) {
        cv::Mat m(3, colour::kFeatures, CV_64F);
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < colour::kFeatures; ++c) {
                m.at<double>(r, c) = (*rig.colour.matrix)[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
            }
        }
        fs << "colour_matrix" << m;
    }
    if (rig.colour.reference_irradiance > 0) fs << "colour_reference_irradiance" << rig.colour.reference_irradiance;
    if (rig.camera_biases) {
        fs << "camera_biases"
           << "{";
        for (const auto& [name, value] : bias_values(*rig.camera_biases)) fs << std::string(name) << value;
        fs << "}";
    }
    write_text_file(path, fs.releaseAndGetString());
}

Rig load_rig(const std::filesystem::path& path) {
    const std::string file = path.string();
    cv::FileStorage fs;
    try {
        fs.open(file, cv::FileStorage::READ);
    } catch (const cv::Exception& e) {
        throw std::runtime_error(fmt::format("{}: not a rig file: {}", file, e.err));
    }
    if (!fs.isOpened()) throw FileError(fmt::format("{}: cannot open the rig file", file));
    Rig rig;
    // ESL's calib.yaml has the same keys but the sizes as img_shape and proj_shape, [rows, cols], and T in
    // centimetres with no units key.
    const bool esl = fs["cam_size"].empty() && !fs["img_shape"].empty();
    read_intrinsics(fs, "cam_K", "cam_kc", esl ? "img_shape" : "cam_size", esl, rig.camera, file);
    read_intrinsics(fs, "proj_K", "proj_kc", esl ? "proj_shape" : "proj_size", esl, rig.projector, file);
    const std::vector<double> R = numbers(fs["R"], file);
    const std::vector<double> T = numbers(fs["T"], file);
    if (R.size() != 9 || T.size() != 3)
        throw std::runtime_error(fmt::format("{}: 'R' (3x3) and 'T' (3) are needed", file));
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) rig.R(r, c) = R[static_cast<std::size_t>(3 * r + c)];
        rig.T(r) = T[static_cast<std::size_t>(r)];
    }
    std::string units;
    fs["units"] >> units;
    if (units == "cm" || (units.empty() && esl)) {
        rig.T *= 10.0;
    } else if (!units.empty() && units != "mm") {
        throw std::runtime_error(fmt::format("{}: units '{}': expected mm or cm", file, units));
    }
    if (!fs["cam_pixel_pitch_um"].empty()) fs["cam_pixel_pitch_um"] >> rig.camera_pixel_pitch_um;
    if (const auto v = numbers(fs["led_power_rgb"], file); v.size() == 3) rig.led_power = {v[0], v[1], v[2]};
    if (const auto v = numbers(fs["sensor_response_rgb"], file); v.size() == 3)
        rig.sensor_response = {v[0], v[1], v[2]};
    if (const auto v = numbers(fs["colour_gain_rgb"], file); v.size() == 3) rig.colour.gain = {v[0], v[1], v[2]};
    if (!fs["colour_matrix"].empty()) {
        const auto v = numbers(fs["colour_matrix"], file, 3 * colour::kFeatures);
        if (v.size() != 3 * colour::kFeatures ||
            !std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); })) {
            // 3 x 74: the response before the delays were read on knots (colour::features), which this one cannot read.
            constexpr std::size_t kBeforeKnots = 3 * 74;
            throw std::runtime_error(fmt::format(
                "{}: 'colour_matrix' holds {} numbers: expected 3 x {} finite ones (as ergbd calibrate-color writes){}",
                file, v.size(), colour::kFeatures,
                v.size() == kBeforeKnots ? "; 3 x 74 is a response fitted before the delays were read on knots: fit "
                                           "the colour again with ergbd calibrate-color"
                                         : ""));
        }
        std::array<colour::Features, 3> m{};
        for (std::size_t i = 0; i < v.size(); ++i) m[i / colour::kFeatures][i % colour::kFeatures] = v[i];
        rig.colour.matrix = m;
    }
    if (!fs["colour_reference_irradiance"].empty()) {
        fs["colour_reference_irradiance"] >> rig.colour.reference_irradiance;
        if (!std::isfinite(rig.colour.reference_irradiance) || rig.colour.reference_irradiance < 0) {
            throw std::runtime_error(fmt::format(
                "{}: 'colour_reference_irradiance' {}: expected 0 or more (as ergbd calibrate-color writes)", file,
                rig.colour.reference_irradiance));
        }
    }
    if (const cv::FileNode n = fs["camera_biases"]; !n.empty()) {
        CameraBiases biases;
        if (!n.isMap()) throw std::runtime_error(fmt::format("{}: 'camera_biases': expected a map of biases", file));
        for (const cv::FileNode& bias : n) {
            if (!bias.isInt() || !set_bias(biases, bias.name(), static_cast<int>(bias))) {
                std::string names;
                for (const auto& [name, value] : bias_values(biases))
                    names += fmt::format("{}{}", names.empty() ? "" : ", ", name);
                throw std::runtime_error(
                    fmt::format("{}: 'camera_biases': '{}': expected one of {} with a whole number of mV", file,
                                bias.name(), names));
            }
        }
        try {
            biases.check();
        } catch (const std::invalid_argument& e) {
            throw std::runtime_error(fmt::format("{}: 'camera_biases': {}", file, e.what()));
        }
        rig.camera_biases = biases;
    }
    check_rig(rig, file);
    return rig;
}

}  // namespace ergbd::rig

namespace ergbd::rig {

Intrinsics load_camera_info(const std::filesystem::path& path) {
    const std::string file = path.string();
    YAML::Node doc;
    if (std::filesystem::is_directory(path)) {  // yaml-cpp 0.7 would read it as empty and leak
        throw FileError(fmt::format("{}: is a folder, not a camera_info file", file));
    }
    try {
        doc = YAML::LoadFile(file);
    } catch (const YAML::BadFile&) {
        throw FileError(fmt::format("{}: cannot open the camera_info file", file));
    } catch (const YAML::Exception& e) {
        throw std::runtime_error(fmt::format("{}: line {}: not YAML: {}", file, e.mark.line + 1, e.msg));
    }
    const auto numbers_of = [&](const char* key, std::size_t n) {
        const YAML::Node node = doc[key] ? doc[key]["data"] : YAML::Node();
        std::vector<double> v;
        try {
            if (node && node.IsSequence()) v = node.as<std::vector<double>>();
        } catch (const YAML::Exception&) {
            v.clear();
        }
        if (v.size() < n) {
            throw std::runtime_error(fmt::format("{}: '{}' needs a data list of {} numbers", file, key, n));
        }
        return v;
    };
    const auto integer = [&](const char* key) {
        try {
            if (doc[key]) return doc[key].as<int>();
        } catch (const YAML::Exception&) {
        }
        throw std::runtime_error(fmt::format("{}: '{}' is missing or not an integer", file, key));
    };
    Intrinsics k;
    k.width = integer("image_width");
    k.height = integer("image_height");
    const std::vector<double> K = numbers_of("camera_matrix", 9);
    k.fx = K[0];
    k.fy = K[4];
    k.cx = K[2];
    k.cy = K[5];
    const std::string model = doc["distortion_model"] ? doc["distortion_model"].as<std::string>() : "plumb_bob";
    if (model != "plumb_bob") {
        throw std::runtime_error(
            fmt::format("{}: distortion_model '{}': expected plumb_bob (OpenCV's k1, k2, p1, p2, k3)", file, model));
    }
    if (doc["distortion_coefficients"]) {
        const YAML::Node d = doc["distortion_coefficients"]["data"];
        const std::vector<double> kc = d && d.IsSequence() ? d.as<std::vector<double>>() : std::vector<double>{};
        if (kc.size() != 5 && !kc.empty()) {
            throw std::runtime_error(
                fmt::format("{}: 'distortion_coefficients' has {} numbers: expected 5 (plumb_bob)", file, kc.size()));
        }
        for (std::size_t i = 0; i < kc.size(); ++i) k.dist[i] = kc[i];
    }
    if (k.width <= 0 || k.height <= 0 || !(k.fx > 0) || !(k.fy > 0)) {
        throw std::runtime_error(fmt::format("{}: expected a positive image size and focal lengths", file));
    }
    return k;
}

}  // namespace ergbd::rig
