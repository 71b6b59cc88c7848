// ROS 2 .db3 bags made here with the sqlite3 C API in the table layouts of several distributions: read
// in timestamp order, by file or by bag folder (metadata.yaml, split bags), and every bad file an error.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "bag_test_util.hpp"
#include "db3_test_util.hpp"

namespace slict::io::test {
namespace {

/// The fixture messages as rows, in a shuffled insertion order so row ids do not follow time.
std::vector<Db3Message> fixture_rows(uint32_t seed = 3) {
  std::vector<Db3Message> rows;
  for (const FixtureMessage& m : all_messages()) rows.push_back({m.topic == "/imu" ? 1 : 2, m.log_time, fixture_body(m)});
  std::shuffle(rows.begin(), rows.end(), std::mt19937(seed));
  return rows;
}

class Db3Layouts : public testing::TestWithParam<Db3Layout> {};

TEST_P(Db3Layouts, ReadsInTimestampOrder) {
  const std::string path = scratch_dir("layouts") + "/bag.db3";
  ASSERT_TRUE(make_db3(path, GetParam(), fixture_rows()).ok());
  auto reader = open_db3(path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  EXPECT_EQ((*reader)->format_name(), "ros2 sqlite3");
  EXPECT_TRUE((*reader)->warnings().empty());
  EXPECT_TRUE(holds_fixture(**reader));
  EXPECT_TRUE(holds_fixture(**reader, {"/points"}));
  if (GetParam() == Db3Layout::kJazzy) {
    const TopicInfo* points = find_topic(**reader, "/points");
    ASSERT_NE(points, nullptr);
    EXPECT_EQ(points->definition, "cloud text");
  }
}

INSTANTIATE_TEST_SUITE_P(Distributions, Db3Layouts,
                         testing::Values(Db3Layout::kEloquent, Db3Layout::kHumble, Db3Layout::kJazzy,
                                         Db3Layout::kReordered));

TEST(Db3, EqualTimestampsKeepInsertionOrder) {
  const std::string path = scratch_dir("ties") + "/bag.db3";
  std::vector<Db3Message> rows;
  for (int i = 0; i < 30; ++i) rows.push_back({1, Time::from_ns(100 - i / 10), {0, 1, 0, 0, static_cast<uint8_t>(i)}});
  ASSERT_TRUE(make_db3(path, Db3Layout::kHumble, rows).ok());
  auto reader = open_db3(path);
  ASSERT_TRUE(reader.ok());
  std::vector<int> seen;
  ASSERT_TRUE((*reader)->read({}, [&](const Message& m) {
    seen.push_back(m.data[4]);
    return ok_status();
  }).ok());
  std::vector<int> expected;
  for (int block = 2; block >= 0; --block) {
    for (int i = 0; i < 10; ++i) expected.push_back(block * 10 + i);
  }
  EXPECT_EQ(seen, expected);
}

void write_text(const std::string& path, const std::string& text) {
  write_bytes(path, std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

std::string metadata_yaml(const std::string& storage, const std::vector<std::string>& files) {
  std::string text = "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: " + storage +
                     "\n  relative_file_paths:\n";
  for (const std::string& f : files) text += "    - " + f + "\n";
  return text + "  duration:\n    nanoseconds: 1000\n";
}

TEST(Db3, ReadsABagFolder) {
  const std::string dir = scratch_dir("folder");
  ASSERT_TRUE(make_db3(dir + "/folder_0.db3", Db3Layout::kHumble, fixture_rows()).ok());
  write_text(dir + "/metadata.yaml", metadata_yaml("sqlite3", {"folder_0.db3"}));
  for (auto open : {&open_db3, &open_bag}) {
    auto reader = open(dir);
    ASSERT_TRUE(reader.ok()) << reader.error().to_string();
    EXPECT_TRUE(holds_fixture(**reader));
  }
  auto by_metadata = open_bag(dir + "/metadata.yaml");
  ASSERT_TRUE(by_metadata.ok()) << by_metadata.error().to_string();
  EXPECT_TRUE(holds_fixture(**by_metadata));
  // Older rosbag2 listed paths with the folder's name in front.
  write_text(dir + "/metadata.yaml", metadata_yaml("sqlite3", {"folder/folder_0.db3"}));
  auto reader = open_bag(dir);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  EXPECT_TRUE(holds_fixture(**reader));
  // Without metadata.yaml, the .db3 in the folder.
  std::filesystem::remove(dir + "/metadata.yaml");
  reader = open_bag(dir);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  EXPECT_TRUE(holds_fixture(**reader));
}

TEST(Db3, ReadsASplitBagFileByFile) {
  const std::string dir = scratch_dir("split");
  std::vector<Db3Message> first;
  std::vector<Db3Message> second;
  const Time half = imu_log_time(kImuCount / 2);
  for (Db3Message& row : fixture_rows()) (row.timestamp < half ? first : second).push_back(std::move(row));
  ASSERT_TRUE(make_db3(dir + "/split_0.db3", Db3Layout::kHumble, first).ok());
  ASSERT_TRUE(make_db3(dir + "/split_1.db3", Db3Layout::kHumble, second).ok());
  write_text(dir + "/metadata.yaml", metadata_yaml("sqlite3", {"split_0.db3", "split_1.db3"}));
  auto reader = open_bag(dir);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  EXPECT_TRUE((*reader)->warnings().empty());
  EXPECT_TRUE(holds_fixture(**reader));
}

TEST(Db3, AFolderWithAnMcapFileGoesToTheMcapReader) {
  const std::string dir = scratch_dir("mcap_folder");
  ASSERT_TRUE(write_fixture_mcap(dir + "/bag_0.mcap", Compression::kZstd, 4096, all_messages()).ok());
  write_text(dir + "/metadata.yaml", metadata_yaml("mcap", {"bag_0.mcap"}));
  for (auto open : {&open_db3, &open_bag}) {
    auto reader = open(dir);
    ASSERT_TRUE(reader.ok()) << reader.error().to_string();
    EXPECT_EQ((*reader)->format_name(), "mcap (zstd chunks)");
    EXPECT_TRUE(holds_fixture(**reader));
  }
}

TEST(Db3, FolderErrorsNameWhatIsMissing) {
  const std::string dir = scratch_dir("bad_folder");
  auto r = open_bag(dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("not a ROS 2 bag folder"), std::string::npos);
  write_text(dir + "/metadata.yaml", metadata_yaml("sqlite3", {"gone_0.db3"}));
  r = open_bag(dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("gone_0.db3"), std::string::npos);
  write_text(dir + "/metadata.yaml", "rosbag2_bagfile_information: [unclosed");
  EXPECT_FALSE(open_bag(dir).ok());
}

TEST(Db3, OnlyCdrIsAccepted) {
  const std::string path = scratch_dir("format") + "/bag.db3";
  ASSERT_TRUE(make_db3(path, Db3Layout::kHumble, fixture_rows(), "protobuf").ok());
  auto r = open_db3(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
  EXPECT_NE(r.error().message.find("protobuf"), std::string::npos);
}

TEST(Db3, MessagesOfUnlistedTopicsAreSkippedWithAWarning) {
  const std::string path = scratch_dir("unlisted") + "/bag.db3";
  auto rows = fixture_rows();
  rows.push_back({9, imu_log_time(3), {0, 1, 0, 0}});
  ASSERT_TRUE(make_db3(path, Db3Layout::kHumble, rows).ok());
  auto reader = open_db3(path);
  ASSERT_TRUE(reader.ok());
  ASSERT_EQ((*reader)->warnings().size(), 1u);
  EXPECT_NE((*reader)->warnings()[0].find("topic id 9"), std::string::npos);
  EXPECT_TRUE(holds_fixture(**reader));
}

TEST(Db3, MissingTablesAndColumnsAreErrors) {
  const std::string path = scratch_dir("tables") + "/bag.db3";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_TRUE(exec(db, "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT);"
                       "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, data BLOB);").ok());
  sqlite3_close(db);
  auto r = open_db3(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("timestamp"), std::string::npos) << r.error().message;
  std::filesystem::remove(path);
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_TRUE(exec(db, "CREATE TABLE other(x INTEGER);").ok());
  sqlite3_close(db);
  r = open_db3(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no table \"topics\""), std::string::npos) << r.error().message;
}

TEST(Db3, NotSqliteIsAClearError) {
  const std::string path = scratch_dir("not_sqlite") + "/bag.db3";
  write_text(path, "this is not a database, just text that is long enough");
  auto r = open_db3(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("not an SQLite 3 database"), std::string::npos);
}

TEST(Db3, TruncatedOrCorruptFilesAreErrorsNeverCrashes) {
  const std::string dir = scratch_dir("damaged");
  ASSERT_TRUE(make_db3(dir + "/f.db3", Db3Layout::kHumble, fixture_rows()).ok());
  const std::vector<uint8_t> bytes = read_bytes(dir + "/f.db3");
  auto outcome = [&](std::span<const uint8_t> damaged) -> bool {  // true when open or read failed
    write_bytes(dir + "/d.db3", damaged);
    auto reader = open_db3(dir + "/d.db3");
    if (!reader.ok()) return true;
    return !(*reader)->read({}, [](const Message&) { return ok_status(); }).ok();
  };
  for (size_t n : {size_t{0}, size_t{15}, size_t{100}, size_t{4096}, size_t{5000}, bytes.size() / 2,
                   bytes.size() - 4096, bytes.size() - 1}) {
    EXPECT_TRUE(outcome(std::span(bytes).first(n))) << "truncated at " << n << " of " << bytes.size();
  }
  size_t errors = 0;
  size_t tries = 0;
  for (size_t at = 0; at < bytes.size(); at += 997, ++tries) {
    std::vector<uint8_t> damaged = bytes;
    damaged[at] ^= 0xFF;
    if (outcome(damaged)) ++errors;
  }
  EXPECT_GT(errors, 0u) << tries;
}

TEST(Db3, OpensReadOnlyAndLeavesTheFileUntouched) {
  const std::string dir = scratch_dir("readonly");
  ASSERT_TRUE(make_db3(dir + "/bag.db3", Db3Layout::kHumble, fixture_rows()).ok());
  const std::vector<uint8_t> before = read_bytes(dir + "/bag.db3");
  {
    auto reader = open_db3(dir + "/bag.db3");
    ASSERT_TRUE(reader.ok());
    EXPECT_TRUE(holds_fixture(**reader));
  }
  EXPECT_EQ(read_bytes(dir + "/bag.db3"), before);
  size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);  // no journal or WAL file appeared
}

}  // namespace
}  // namespace slict::io::test
