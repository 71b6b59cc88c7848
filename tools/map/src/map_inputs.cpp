#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>

#include "map_tool.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/io/balm_poses.hpp"
#include "slict/io/kitti_raw.hpp"
#include "slict/mapping/pcd_ply.hpp"

namespace slict::map_tool {

Result<std::vector<Pose>> read_poses(const std::string& path) {
  std::vector<StampedPose> stamped;
  if (path.size() >= 4 && path.substr(path.size() - 4) == ".csv") {
    SLICT_ASSIGN_OR_RETURN(stamped, io::read_balm_poses(path));
  } else {
    SLICT_ASSIGN_OR_RETURN(const TrajectoryFormat format, detect_trajectory_format(path));
    SLICT_ASSIGN_OR_RETURN(stamped, read_trajectory(path, format));
  }
  std::vector<Pose> poses;
  for (const auto& s : stamped) poses.push_back(s.pose);
  return poses;
}

namespace {

/// Scan files of a folder (*.pcd, *.ply) in natural order of the number in their names.
Result<std::vector<std::string>> scan_files(const std::string& dir) {
  std::error_code ec;
  std::vector<std::pair<long long, std::string>> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".pcd" && ext != ".ply") continue;
    const std::string stem = e.path().stem().string();
    const size_t d = stem.find_first_of("0123456789");
    long long number = -1;
    if (d != std::string::npos) std::from_chars(stem.data() + d, stem.data() + stem.size(), number);
    files.emplace_back(number, e.path().string());
  }
  if (ec) return make_error(ErrorCode::kNotFound, dir + ": " + ec.message());
  std::sort(files.begin(), files.end());
  std::vector<std::string> out;
  for (auto& f : files) out.push_back(std::move(f.second));
  return out;
}

size_t range_end(const Request& r, size_t available) {
  return r.count == 0 ? available : std::min(available, r.first + r.count);
}

Result<std::vector<PosedScan>> load_kitti(const Request& r, const std::vector<Pose>& poses) {
  SLICT_ASSIGN_OR_RETURN(const io::KittiRawDataset ds, io::KittiRawDataset::open(r.kitti));
  if (poses.size() < ds.scan_count()) {
    return make_error(ErrorCode::kInvalidArgument, r.trajectory + ": " + std::to_string(poses.size()) + " poses for " +
                                                       std::to_string(ds.scan_count()) + " scans of " + r.kitti);
  }
  io::KittiScanOptions so;
  so.azimuth_times = false;
  std::vector<PosedScan> scans;
  for (size_t i = r.first; i < range_end(r, ds.scan_count()); ++i) {
    SLICT_ASSIGN_OR_RETURN(io::KittiScan scan, ds.read_scan(i, so));
    scans.push_back({ds.scan_path(i), poses[i], std::make_shared<PointCloud>(std::move(scan.cloud))});
  }
  return scans;
}

Result<std::vector<PosedScan>> load_folder(const Request& r, const std::vector<Pose>& poses) {
  SLICT_ASSIGN_OR_RETURN(const std::vector<std::string> files, scan_files(r.pcd_dir));
  // As BALM: pose k belongs to the k-th file; extra files are not used.
  if (files.size() < poses.size()) {
    return make_error(ErrorCode::kInvalidArgument, r.pcd_dir + ": " + std::to_string(files.size()) +
                                                       " scan files for " + std::to_string(poses.size()) + " poses");
  }
  std::vector<PosedScan> scans;
  for (size_t i = r.first; i < range_end(r, poses.size()); ++i) {
    SLICT_ASSIGN_OR_RETURN(PointCloud cloud, mapping::read_point_cloud(files[i]));
    scans.push_back({files[i], poses[i], std::make_shared<PointCloud>(std::move(cloud))});
  }
  return scans;
}

}  // namespace

Result<std::vector<PosedScan>> load_scans(const Request& r) {
  if (r.trajectory.empty()) return make_error(ErrorCode::kInvalidArgument, "--trajectory is required");
  SLICT_ASSIGN_OR_RETURN(const std::vector<Pose> poses, read_poses(r.trajectory));
  if (!r.kitti.empty() == !r.pcd_dir.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "give exactly one of --kitti and --scans");
  }
  return r.kitti.empty() ? load_folder(r, poses) : load_kitti(r, poses);
}

}  // namespace slict::map_tool
