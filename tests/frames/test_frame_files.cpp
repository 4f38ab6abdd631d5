// A frame's files: the ones the list names, each holding what it says.

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "ergbd/frames/frame_files.hpp"
#include "ergbd/io/errors.hpp"
#include "test_support.hpp"

namespace ergbd::frames {
namespace {

class FrameFiles : public test::ScratchDir {
protected:
    // 4 x 3 pixels: depth at two, one of them coloured.
    static Frame small_frame() {
        Frame f;
        f.depth = cv::Mat(3, 4, CV_32F, cv::Scalar(0));
        f.points = cv::Mat(3, 4, CV_32FC3, cv::Scalar::all(0));
        f.colour = cv::Mat(3, 4, CV_32FC3, cv::Scalar::all(-1));
        f.temporal = cv::Mat(3, 4, CV_32F, cv::Scalar(-1));
        f.depth.at<float>(1, 2) = 700.4f;
        f.points.at<cv::Vec3f>(1, 2) = {10.5f, -3.25f, 700.4f};
        f.colour.at<cv::Vec3f>(1, 2) = {1.0f, 0.0f, 0.0f};  // linear red: sRGB 255, 0, 0
        f.depth.at<float>(2, 0) = 1234.6f;
        f.points.at<cv::Vec3f>(2, 0) = {-100, 50, 1234.6f};
        f.temporal.at<float>(1, 2) = 0.5f;
        return f;
    }
};

TEST_F(FrameFiles, AreTheListedOnesInTheListsOrder) {
    const auto files = write_frame(small_frame(), dir_, "scan_00007_");
    ASSERT_EQ(files.size(), kFrameFiles.size());
    for (std::size_t k = 0; k < files.size(); ++k) {
        EXPECT_EQ(files[k], dir_ / ("scan_00007_" + std::string(kFrameFiles[k].name)));
        EXPECT_TRUE(std::filesystem::exists(files[k])) << files[k];
    }
    std::size_t written = 0;
    for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir_)) ++written;
    EXPECT_EQ(written, kFrameFiles.size());
    EXPECT_EQ(frame_file_names(), "depth.png, depth.tiff, depth_preview.png, colour.png, temporal.png, cloud.ply");
}

TEST_F(FrameFiles, DepthIsSixteenBitMillimetresRoundedAndFloatMillimetresExactly) {
    write_frame(small_frame(), dir_);
    const cv::Mat png = cv::imread(path("depth.png").string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(png.type(), CV_16U);
    EXPECT_EQ(png.at<std::uint16_t>(1, 2), 700);
    EXPECT_EQ(png.at<std::uint16_t>(2, 0), 1235);
    EXPECT_EQ(cv::countNonZero(png), 2);
    const cv::Mat tiff = cv::imread(path("depth.tiff").string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(tiff.type(), CV_32F);
    EXPECT_EQ(tiff.at<float>(1, 2), 700.4f);
    const cv::Mat colour = cv::imread(path("colour.png").string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(colour.at<cv::Vec3b>(1, 2), cv::Vec3b(0, 0, 255));  // BGR
    EXPECT_EQ(colour.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));    // none: black
}

TEST_F(FrameFiles, TheCloudHoldsEveryPixelWithDepthAndGreyWhereThereIsNoColour) {
    write_frame(small_frame(), dir_);
    std::ifstream in(path("cloud.ply"), std::ios::binary);
    std::string line, header;
    while (std::getline(in, line) && line != "end_header") header += line + "\n";
    EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
    EXPECT_NE(header.find("element vertex 2\n"), std::string::npos) << header;
    struct Vertex {
        float x, y, z;
        std::uint8_t r, g, b;
    };
    std::array<Vertex, 2> v{};
    for (Vertex& p : v) {
        in.read(reinterpret_cast<char*>(&p.x), 12);
        in.read(reinterpret_cast<char*>(&p.r), 3);
    }
    ASSERT_TRUE(in);
    EXPECT_EQ(in.peek(), EOF);
    EXPECT_EQ(v[0].x, 10.5f);  // raster order: (2, 1) before (0, 2)
    EXPECT_EQ(v[0].y, -3.25f);
    EXPECT_EQ(v[0].z, 700.4f);
    EXPECT_EQ(v[0].r, 255);
    EXPECT_EQ(v[0].g, 0);
    EXPECT_EQ(v[1].x, -100.0f);
    EXPECT_EQ(v[1].r, 128);  // no colour: grey
    EXPECT_EQ(v[1].b, 128);
}

TEST_F(FrameFiles, ReadBackTheyGiveTheDepthItsPointsAndTheColour) {
    write_frame(small_frame(), dir_, "scan_00007_");
    rig::Intrinsics camera;
    camera.width = 4;
    camera.height = 3;
    camera.fx = camera.fy = 500;
    camera.cx = 1.5;
    camera.cy = 1;
    const Frame f = read_frame(dir_, "scan_00007_", camera);
    EXPECT_EQ(f.depth.at<float>(1, 2), 700.4f);
    EXPECT_EQ(f.depth.at<float>(2, 0), 1234.6f);
    EXPECT_EQ(cv::countNonZero(f.depth), 2);
    // On the pixel's ray: x = (u - cx) / fx * z.
    EXPECT_NEAR(f.points.at<cv::Vec3f>(1, 2)[0], (2 - 1.5) / 500 * 700.4, 1e-3);
    EXPECT_NEAR(f.points.at<cv::Vec3f>(2, 0)[1], (2 - 1) / 500.0 * 1234.6, 1e-3);
    EXPECT_EQ(f.points.at<cv::Vec3f>(2, 0)[2], 1234.6f);
    EXPECT_EQ(f.colour.at<cv::Vec3f>(1, 2), cv::Vec3f(1, 0, 0));  // linear red, through sRGB 255, 0, 0
    EXPECT_LT(f.colour.at<cv::Vec3f>(0, 0)[0], 0);                // none
    EXPECT_TRUE(f.temporal.empty());                              // only a picture in the files
}

TEST_F(FrameFiles, ReadBackTheyRefuseAnotherCamerasSizeOrAMissingFile) {
    write_frame(small_frame(), dir_);
    rig::Intrinsics camera;
    camera.width = 640;
    camera.height = 480;
    camera.fx = camera.fy = 500;
    const auto message = [&](const std::string& stem) {
        try {
            (void)read_frame(dir_, stem, camera);
        } catch (const FileError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_THAT(message(""), testing::AllOf(testing::HasSubstr("depth.tiff"), testing::HasSubstr("640x480")));
    EXPECT_THAT(message("scan_00001_"),
                testing::AllOf(testing::HasSubstr("scan_00001_depth.tiff"), testing::HasSubstr("cannot read")));
}

}  // namespace
}  // namespace ergbd::frames
