// open_bag(): picks the reader by content (magic bytes), never by file name.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "ros2_bag_folder.hpp"
#include "slict/io/bag_formats.hpp"
#include "slict/io/message_reader.hpp"

namespace slict::io {
namespace {

constexpr std::string_view kRosbag1Magic = "#ROSBAG V2.0\n";
constexpr std::string_view kMcapMagic = "\x89MCAP0\r\n";
constexpr std::string_view kSqliteMagic{"SQLite format 3\0", 16};

bool starts_with(const std::string& head, std::string_view magic) {
  return head.size() >= magic.size() && std::memcmp(head.data(), magic.data(), magic.size()) == 0;
}

/// The first bytes, printable ones as they are and others as \xNN, for an error message.
std::string describe(const std::string& head) {
  static const char* kHex = "0123456789abcdef";
  std::string out;
  for (const char c : head) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f && c != '\\') {
      out += c;
    } else {
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 0xf];
    }
  }
  return out;
}

}  // namespace

Result<std::unique_ptr<MessageReader>> open_bag(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return detail::open_ros2_bag_folder(path);
  const std::filesystem::path as_path(path);
  if (as_path.filename() == "metadata.yaml") {  // a ROS 2 bag folder named by its metadata file
    return detail::open_ros2_bag_folder(as_path.has_parent_path() ? as_path.parent_path().string() : ".");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return make_error(std::filesystem::exists(path, ec) ? ErrorCode::kIo : ErrorCode::kNotFound,
                      path + ": cannot open");
  }
  std::string head(16, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  if (starts_with(head, kRosbag1Magic)) return open_rosbag1(path);
  if (starts_with(head, kMcapMagic)) return open_mcap(path);
  if (starts_with(head, kSqliteMagic)) return open_db3(path);
  return make_error(ErrorCode::kUnsupported,
                    path + ": not a bag slict reads (ROS 1 bag, MCAP, ROS 2 .db3 or bag folder); it starts with \"" +
                        describe(head) + "\"" + (head.empty() ? " (empty file)" : ""));
}

}  // namespace slict::io
