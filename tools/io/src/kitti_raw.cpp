// KITTI raw drive folders: timestamps, calibration, file lists (kitti_raw.hpp documents the layout and
// the scan conventions).
#include "slict/io/kitti_raw.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>

#include <Eigen/SVD>

#include "kitti_text.hpp"

namespace slict::io {
namespace fs = std::filesystem;
namespace {

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool is_drive_dir(const fs::path& p) { return is_dir(p / "velodyne_points") || is_dir(p / "oxts"); }

std::vector<fs::path> subdirs(const fs::path& p) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(p, ec), end; !ec && it != end; it.increment(ec)) {
    if (is_dir(it->path())) out.push_back(it->path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// Drive folders at `p`, below it, or two levels below it.
std::vector<fs::path> find_drives(const fs::path& p) {
  if (is_drive_dir(p)) return {p};
  std::vector<fs::path> drives;
  for (const fs::path& d : subdirs(p)) {
    if (is_drive_dir(d)) {
      drives.push_back(d);
      continue;
    }
    for (const fs::path& e : subdirs(d)) {
      if (is_drive_dir(e)) drives.push_back(e);
    }
  }
  return drives;
}

Result<fs::path> resolve_drive(const std::string& path) {
  if (!is_dir(path)) return make_error(ErrorCode::kNotFound, path + ": not a folder");
  const std::vector<fs::path> drives = find_drives(fs::path(path));
  if (drives.empty()) {
    return make_error(ErrorCode::kNotFound,
                      path + ": no KITTI raw drive (a folder with velodyne_points/ and oxts/) here or two levels below");
  }
  if (drives.size() > 1) {
    std::string list;
    for (const fs::path& d : drives) list += "\n  " + d.string();
    return make_error(ErrorCode::kInvalidArgument, path + ": several KITTI raw drives; pass one of them:" + list);
  }
  return fs::weakly_canonical(drives.front());
}

/// Data files NNNNNNNNNN<ext> numbered 0..n-1 without gaps; returns n.
Result<size_t> count_numbered_files(const fs::path& dir, const std::string& ext) {
  if (!is_dir(dir)) return make_error(ErrorCode::kNotFound, dir.string() + ": folder missing");
  std::vector<size_t> numbers;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() != 10 + ext.size() || name.compare(10, ext.size(), ext) != 0) continue;
    if (!std::all_of(name.begin(), name.begin() + 10, [](char c) { return c >= '0' && c <= '9'; })) continue;
    numbers.push_back(std::stoul(name.substr(0, 10)));
  }
  if (ec) return make_error(ErrorCode::kIo, dir.string() + ": " + ec.message());
  std::sort(numbers.begin(), numbers.end());
  for (size_t i = 0; i < numbers.size(); ++i) {
    if (numbers[i] != i) {
      return make_error(ErrorCode::kNotFound, (dir / kitti_file_name(i, ext)).string() + ": missing (the files go on to " +
                                                  kitti_file_name(numbers.back(), ext) + ")");
    }
  }
  return numbers.size();
}

Status check_count(const fs::path& dir, const std::string& ext, size_t stamps) {
  SLICT_ASSIGN_OR_RETURN(const size_t files, count_numbered_files(dir / "data", ext));
  if (files != stamps) {
    return make_error(ErrorCode::kCorrupt, (dir / "timestamps.txt").string() + " has " + std::to_string(stamps) +
                                               " timestamps but " + (dir / "data").string() + " has " +
                                               std::to_string(files) + " " + ext + " files");
  }
  return ok_status();
}

Result<Pose> nearest_rotation_pose(const std::array<double, 9>& R, const std::array<double, 3>& T,
                                   const std::string& path) {
  Eigen::Matrix3d M;
  M << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
  const double error = (M.transpose() * M - Eigen::Matrix3d::Identity()).norm();
  if (!(error < 1e-3) || !(M.determinant() > 0)) {
    return make_error(ErrorCode::kCorrupt, path + ": R is not a rotation (|R^T R - I| = " + std::to_string(error) +
                                               ", det " + std::to_string(M.determinant()) + ")");
  }
  if (!std::isfinite(T[0]) || !std::isfinite(T[1]) || !std::isfinite(T[2])) {
    return make_error(ErrorCode::kCorrupt, path + ": T is not finite");
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d rotation = svd.matrixU() * D * svd.matrixV().transpose();
  return Pose(rotation, Eigen::Vector3d(T[0], T[1], T[2]));
}

}  // namespace

Result<KittiRawDataset> KittiRawDataset::open(const std::string& path) {
  SLICT_ASSIGN_OR_RETURN(const fs::path drive, resolve_drive(path));
  KittiRawDataset ds;
  ds.drive_dir_ = drive.string();
  ds.date_dir_ = drive.parent_path().string();
  const fs::path velo = drive / "velodyne_points", oxts = drive / "oxts";
  SLICT_ASSIGN_OR_RETURN(ds.scan_times_, read_kitti_timestamps((velo / "timestamps.txt").string()));
  SLICT_ASSIGN_OR_RETURN(ds.oxts_times_, read_kitti_timestamps((oxts / "timestamps.txt").string()));
  SLICT_RETURN_IF_ERROR(check_count(velo, ".bin", ds.scan_times_.size()));
  SLICT_RETURN_IF_ERROR(check_count(oxts, ".txt", ds.oxts_times_.size()));
  if (ds.scan_times_.size() != ds.oxts_times_.size()) {
    return make_error(ErrorCode::kCorrupt, ds.drive_dir_ + ": " + std::to_string(ds.scan_times_.size()) +
                                               " Velodyne scans but " + std::to_string(ds.oxts_times_.size()) +
                                               " OXTS records; the sync product pairs frame i of both");
  }
  const std::string calib_path = (drive.parent_path() / "calib_imu_to_velo.txt").string();
  SLICT_ASSIGN_OR_RETURN(ds.calibration_, read_kitti_calibration(calib_path));
  SLICT_ASSIGN_OR_RETURN(ds.calibration_.T_velo_imu,
                         nearest_rotation_pose(ds.calibration_.R, ds.calibration_.T, calib_path));
  return ds;
}

std::string KittiRawDataset::drive_name() const { return fs::path(drive_dir_).filename().string(); }

std::string KittiRawDataset::scan_path(size_t index) const {
  return (fs::path(drive_dir_) / "velodyne_points" / "data" / kitti_file_name(index, ".bin")).string();
}

std::string KittiRawDataset::oxts_path(size_t index) const {
  return (fs::path(drive_dir_) / "oxts" / "data" / kitti_file_name(index, ".txt")).string();
}

Result<uint64_t> KittiRawDataset::scan_point_count(size_t index) const {
  if (index >= scan_count()) {
    return make_error(ErrorCode::kInvalidArgument, "scan " + std::to_string(index) + " of " + std::to_string(scan_count()));
  }
  std::error_code ec;
  const uintmax_t size = fs::file_size(scan_path(index), ec);
  if (ec) return make_error(ErrorCode::kIo, scan_path(index) + ": " + ec.message());
  if (size % 16 != 0) {
    return make_error(ErrorCode::kCorrupt, scan_path(index) + ": size " + std::to_string(size) +
                                               " bytes is not a multiple of 16 (x y z reflectance float32)");
  }
  return static_cast<uint64_t>(size / 16);
}

Result<OxtsRecord> KittiRawDataset::read_oxts(size_t index) const {
  if (index >= oxts_count()) {
    return make_error(ErrorCode::kInvalidArgument, "OXTS record " + std::to_string(index) + " of " +
                                                       std::to_string(oxts_count()));
  }
  SLICT_ASSIGN_OR_RETURN(OxtsRecord record, read_oxts_file(oxts_path(index)));
  record.stamp = oxts_times_[index];
  return record;
}

bool is_kitti_raw_path(const std::string& path) { return is_dir(path) && !find_drives(fs::path(path)).empty(); }

ImuSample OxtsRecord::imu_sample(Duration time_offset) const {
  ImuSample s;
  s.stamp = stamp + time_offset;
  s.accel = Eigen::Vector3d(values[kAx], values[kAy], values[kAz]);
  s.gyro = Eigen::Vector3d(values[kWx], values[kWy], values[kWz]);
  return s;
}

const std::array<const char*, OxtsRecord::kCount>& oxts_field_names() {
  static const std::array<const char*, OxtsRecord::kCount> names = {
      "lat", "lon", "alt", "roll", "pitch", "yaw", "vn", "ve", "vf", "vl", "vu", "ax", "ay", "az", "af",
      "al", "au", "wx", "wy", "wz", "wf", "wl", "wu", "pos_accuracy", "vel_accuracy", "navstat", "numsats",
      "posmode", "velmode", "orimode"};
  return names;
}

}  // namespace slict::io
