#pragma once
// Private to slict_io: a ROS 2 bag folder (rosbag2): metadata.yaml beside one or more storage files
// (.db3 for sqlite3, .mcap), read as one bag.
#include <memory>
#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/io/message_reader.hpp"

namespace slict::io::detail {

struct Ros2BagFolder {
  std::string storage;             // "sqlite3" or "mcap"
  std::vector<std::string> files;  // full paths, in recording order
};

/// Finds the storage files: metadata.yaml's relative_file_paths when it is there, else the folder's
/// .db3 / .mcap files in name order.
Result<Ros2BagFolder> resolve_ros2_bag_folder(const std::string& dir);

/// Opens every file of the folder; several files (a split bag) are read one after the other.
Result<std::unique_ptr<MessageReader>> open_ros2_bag_folder(const std::string& dir);

}  // namespace slict::io::detail
