// ROS 2 bag folders: metadata.yaml (rosbag2_bagfile_information) names the storage and its files.
#include "ros2_bag_folder.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <system_error>

#include "slict/io/bag_formats.hpp"

namespace slict::io::detail {
namespace {

namespace fs = std::filesystem;

std::string storage_of(const fs::path& file) {
  const std::string ext = file.extension().string();
  return ext == ".db3" ? "sqlite3" : ext == ".mcap" ? "mcap" : "";
}

Result<Ros2BagFolder> from_metadata(const fs::path& dir, const fs::path& metadata) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(metadata.string());
  } catch (const YAML::Exception& e) {
    return make_error(ErrorCode::kCorrupt, metadata.string() + ": " + e.what());
  }
  Ros2BagFolder folder;
  try {
    const YAML::Node info = root["rosbag2_bagfile_information"];
    if (!info || !info["relative_file_paths"] || !info["relative_file_paths"].IsSequence()) {
      return make_error(ErrorCode::kCorrupt,
                        metadata.string() + ": no rosbag2_bagfile_information.relative_file_paths list");
    }
    if (info["storage_identifier"]) folder.storage = info["storage_identifier"].as<std::string>();
    for (const YAML::Node& entry : info["relative_file_paths"]) {
      // Older rosbag2 wrote paths that start with the folder's own name.
      const fs::path rel(entry.as<std::string>());
      fs::path file = dir / rel;
      std::error_code ec;
      if (!fs::is_regular_file(file, ec)) file = dir / rel.filename();
      if (!fs::is_regular_file(file, ec)) {
        return make_error(ErrorCode::kNotFound, metadata.string() + " lists " + rel.string() +
                                                    ", which is not in " + dir.string());
      }
      folder.files.push_back(file.string());
    }
  } catch (const YAML::Exception& e) {
    return make_error(ErrorCode::kCorrupt, metadata.string() + ": " + e.what());
  }
  if (folder.files.empty()) return make_error(ErrorCode::kNotFound, metadata.string() + " lists no storage file");
  if (folder.storage.empty()) folder.storage = storage_of(folder.files.front());
  return folder;
}

Result<Ros2BagFolder> from_listing(const fs::path& dir) {
  Ros2BagFolder folder;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    const std::string storage = storage_of(entry.path());
    if (storage.empty() || !entry.is_regular_file(ec)) continue;
    if (!folder.storage.empty() && folder.storage != storage) {
      return make_error(ErrorCode::kUnsupported, dir.string() + " holds both .db3 and .mcap files and no metadata.yaml");
    }
    folder.storage = storage;
    folder.files.push_back(entry.path().string());
  }
  if (ec) return make_error(ErrorCode::kIo, dir.string() + ": cannot list: " + ec.message());
  if (folder.files.empty()) {
    return make_error(ErrorCode::kNotFound, dir.string() + ": no metadata.yaml, .db3 or .mcap file (not a ROS 2 bag folder)");
  }
  std::sort(folder.files.begin(), folder.files.end());
  return folder;
}

/// Several storage files of one split bag, read one after the other (rosbag2 splits in recording order).
class SplitBagReader final : public MessageReader {
 public:
  explicit SplitBagReader(std::vector<std::unique_ptr<MessageReader>> parts) : parts_(std::move(parts)) {
    for (size_t i = 0; i < parts_.size(); ++i) {
      const MessageReader& part = *parts_[i];
      if (i == 0 || part.start_time() < start_) start_ = part.start_time();
      if (i == 0 || part.end_time() > end_) end_ = part.end_time();
      if (i > 0 && part.start_time() < parts_[i - 1]->end_time()) {
        warnings_.push_back("split bag: file " + std::to_string(i) + " starts before file " + std::to_string(i - 1) +
                            " ends; messages are delivered file by file");
      }
      for (const std::string& w : part.warnings()) warnings_.push_back("file " + std::to_string(i) + ": " + w);
      for (const TopicInfo& t : part.topics()) merge_topic(t);
    }
  }
  const std::vector<TopicInfo>& topics() const override { return topics_; }
  Time start_time() const override { return start_; }
  Time end_time() const override { return end_; }
  std::string format_name() const override {
    return parts_.front()->format_name() + ", " + std::to_string(parts_.size()) + " files";
  }
  const std::vector<std::string>& warnings() const override { return warnings_; }

  Status read(const std::vector<std::string>& topics, const std::function<Status(const Message&)>& fn) override {
    for (const auto& part : parts_) {
      SLICT_RETURN_IF_ERROR(part->read(topics, [&](const Message& m) {
        return fn(Message{find(*m.topic), m.log_time, m.data});
      }));
    }
    return ok_status();
  }

 private:
  void merge_topic(const TopicInfo& t) {
    for (TopicInfo& mine : topics_) {
      if (mine.name == t.name && mine.type == t.type && mine.encoding == t.encoding) {
        mine.message_count += t.message_count;
        return;
      }
    }
    topics_.push_back(t);
  }
  const TopicInfo* find(const TopicInfo& t) const {
    for (const TopicInfo& mine : topics_) {
      if (mine.name == t.name && mine.type == t.type && mine.encoding == t.encoding) return &mine;
    }
    return &t;
  }

  std::vector<std::unique_ptr<MessageReader>> parts_;
  std::vector<TopicInfo> topics_;
  Time start_;
  Time end_;
  std::vector<std::string> warnings_;
};

}  // namespace

Result<Ros2BagFolder> resolve_ros2_bag_folder(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return make_error(ErrorCode::kNotFound, dir + ": not a folder");
  const fs::path metadata = fs::path(dir) / "metadata.yaml";
  if (fs::is_regular_file(metadata, ec)) return from_metadata(dir, metadata);
  return from_listing(dir);
}

Result<std::unique_ptr<MessageReader>> open_ros2_bag_folder(const std::string& dir) {
  SLICT_ASSIGN_OR_RETURN(Ros2BagFolder folder, resolve_ros2_bag_folder(dir));
  if (folder.storage != "sqlite3" && folder.storage != "mcap") {
    return make_error(ErrorCode::kUnsupported, dir + ": storage \"" + folder.storage + "\" (slict reads sqlite3 and mcap)");
  }
  std::vector<std::unique_ptr<MessageReader>> parts;
  for (const std::string& file : folder.files) {
    SLICT_ASSIGN_OR_RETURN(auto part, folder.storage == "mcap" ? open_mcap(file) : open_db3(file));
    parts.push_back(std::move(part));
  }
  if (parts.size() == 1) return std::move(parts.front());
  return std::unique_ptr<MessageReader>(std::make_unique<SplitBagReader>(std::move(parts)));
}

}  // namespace slict::io::detail
