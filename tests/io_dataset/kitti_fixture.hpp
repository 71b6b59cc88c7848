#pragma once
// Writes a small synthetic KITTI raw drive folder with known contents (and lets tests break it).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

namespace slict::io::testing {

struct KittiFixture {
  std::filesystem::path root;   // <tmp>/<name>
  std::filesystem::path date;   // root/2011_09_26
  std::filesystem::path drive;  // date/2011_09_26_drive_0001_sync
  size_t frames = 3;

  static constexpr int kRings = 2;
  static constexpr double kRange = 10.0;  // m, every point
  /// Points per ring of frame k.
  static size_t points_per_ring(size_t k) { return 10 + k; }
  /// Azimuth (rad, [0, 2 pi)) of point j of a ring with n points: a ccw run from just left of ahead.
  static double azimuth(size_t j, size_t n) { return 0.01 + (2 * std::numbers::pi - 0.02) * double(j) / double(n - 1); }
  static double elevation(int ring) { return ring == 0 ? 0.04 : -0.2; }
  /// OXTS value `field` of frame k.
  static double oxts_value(size_t field, size_t k) { return double(field) + 0.5 * double(k) + 0.125; }
  static std::string timestamp_line(size_t k) {
    char buf[64];
    const size_t ns = size_t{349659964} + k * 100000000;  // frame k is 0.1 s after frame k - 1
    std::snprintf(buf, sizeof(buf), "2011-09-26 13:04:%02zu.%09zu", 32 + ns / 1000000000, ns % 1000000000);
    return buf;
  }

  static KittiFixture write(const std::string& name, size_t frames = 3) {
    KittiFixture f;
    f.frames = frames;
    f.root = std::filesystem::path(SLICT_TEST_TMP_DIR) / name;
    std::filesystem::remove_all(f.root);
    f.date = f.root / "2011_09_26";
    f.drive = f.date / "2011_09_26_drive_0001_sync";
    std::filesystem::create_directories(f.drive / "velodyne_points" / "data");
    std::filesystem::create_directories(f.drive / "oxts" / "data");
    text(f.date / "calib_imu_to_velo.txt",
         "calib_time: 25-May-2012 16:47:16\nR: 0 -1 0 1 0 0 0 0 1\nT: 0.5 -0.25 1.0\n");
    std::string stamps;
    for (size_t k = 0; k < frames; ++k) stamps += timestamp_line(k) + "\n";
    text(f.drive / "velodyne_points" / "timestamps.txt", stamps);
    text(f.drive / "oxts" / "timestamps.txt", stamps);
    for (size_t k = 0; k < frames; ++k) {
      write_scan(f.scan_file(k), k);
      std::string line;
      for (size_t i = 0; i < 30; ++i) {
        char buf[32];
        std::snprintf(buf, sizeof(buf), "%s%.17g", i == 0 ? "" : " ", oxts_value(i, k));
        line += buf;
      }
      text(f.oxts_file(k), line + "\n");
    }
    return f;
  }

  std::filesystem::path scan_file(size_t k) const { return drive / "velodyne_points" / "data" / name(k, ".bin"); }
  std::filesystem::path oxts_file(size_t k) const { return drive / "oxts" / "data" / name(k, ".txt"); }

  static std::string name(size_t k, const char* ext) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%010zu%s", k, ext);
    return buf;
  }
  static void text(const std::filesystem::path& p, const std::string& s) {
    std::ofstream out(p, std::ios::binary);
    out << s;
  }
  static void write_scan(const std::filesystem::path& p, size_t k) {
    std::vector<float> v;
    for (int ring = 0; ring < kRings; ++ring) {
      const size_t n = points_per_ring(k);
      for (size_t j = 0; j < n; ++j) {
        const double a = azimuth(j, n), e = elevation(ring);
        v.push_back(static_cast<float>(kRange * std::cos(e) * std::cos(a)));
        v.push_back(static_cast<float>(kRange * std::cos(e) * std::sin(a)));
        v.push_back(static_cast<float>(kRange * std::sin(e)));
        v.push_back(static_cast<float>(0.01 * double(j)));
      }
    }
    std::ofstream out(p, std::ios::binary);
    out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(float)));
  }
};

}  // namespace slict::io::testing
