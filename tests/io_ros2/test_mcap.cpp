// MCAP: slict's writer read back by slict's reader in every compression, log-time order across chunks
// that overlap, the scan fallback without a summary, and damaged files (truncation, flipped bytes, CRCs).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "bag_test_util.hpp"

namespace slict::io::test {
namespace {

struct RecordAt {
  uint8_t opcode;
  size_t offset;
  size_t length;  // content
};

/// Every record of an MCAP file from the Header to the Footer, found by walking the lengths.
std::vector<RecordAt> walk_records(const std::vector<uint8_t>& bytes) {
  std::vector<RecordAt> out;
  for (size_t at = 8; at + 9 <= bytes.size() - 8;) {
    uint64_t length = 0;
    std::memcpy(&length, bytes.data() + at + 1, 8);
    out.push_back({bytes[at], at, static_cast<size_t>(length)});
    at += 9 + static_cast<size_t>(length);
  }
  return out;
}

std::string fixture_path(const std::string& dir, Compression c) {
  return dir + (c == Compression::kNone ? "/none.mcap" : c == Compression::kLz4 ? "/lz4.mcap" : "/zstd.mcap");
}

class McapRoundTrip : public testing::TestWithParam<Compression> {};

TEST_P(McapRoundTrip, SlictWriterToSlictReader) {
  const std::string path = fixture_path(scratch_dir("roundtrip"), GetParam());
  ASSERT_TRUE(write_fixture_mcap(path, GetParam(), 4096, all_messages()).ok());
  auto reader = open_mcap(path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  EXPECT_TRUE((*reader)->warnings().empty());
  const std::string name = GetParam() == Compression::kNone ? "uncompressed" : GetParam() == Compression::kLz4 ? "lz4" : "zstd";
  EXPECT_EQ((*reader)->format_name(), "mcap (" + name + " chunks)");
  EXPECT_TRUE(holds_fixture(**reader));
  EXPECT_TRUE(holds_fixture(**reader, {"/points"}));
  EXPECT_TRUE(holds_fixture(**reader, {"/imu"}));
  const TopicInfo* points = find_topic(**reader, "/points");
  ASSERT_NE(points, nullptr);
  EXPECT_EQ(points->definition, pointcloud2_definition_ros2());
}

TEST_P(McapRoundTrip, ScansWithAWarningWhenTheSummaryIsMissing) {
  const std::string path = fixture_path(scratch_dir("nosummary"), GetParam());
  ASSERT_TRUE(write_fixture_mcap(path, GetParam(), 4096, all_messages()).ok());
  // Footer{summary_start, summary_offset_start, summary_crc} = 0 means "no summary".
  std::vector<uint8_t> bytes = read_bytes(path);
  std::fill(bytes.end() - 8 - 20, bytes.end() - 8, uint8_t{0});
  write_bytes(path, bytes);
  auto reader = open_mcap(path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  ASSERT_EQ((*reader)->warnings().size(), 1u);
  EXPECT_NE((*reader)->warnings()[0].find("scanning"), std::string::npos);
  EXPECT_TRUE(holds_fixture(**reader));
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         testing::Values(Compression::kNone, Compression::kLz4, Compression::kZstd));

TEST(Mcap, DeliversLogTimeOrderWhenChunksOverlap) {
  const std::string dir = scratch_dir("overlap");
  std::vector<FixtureMessage> by_topic = all_messages();
  std::stable_partition(by_topic.begin(), by_topic.end(), [](const FixtureMessage& m) { return m.topic == "/imu"; });
  std::vector<FixtureMessage> shuffled = all_messages();
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(7));
  for (const auto& order : {by_topic, shuffled}) {
    ASSERT_TRUE(write_fixture_mcap(dir + "/o.mcap", Compression::kZstd, 2048, order).ok());
    auto reader = open_mcap(dir + "/o.mcap");
    ASSERT_TRUE(reader.ok()) << reader.error().to_string();
    EXPECT_TRUE(holds_fixture(**reader));
  }
}

TEST(Mcap, TiesInLogTimeKeepFileOrder) {
  const std::string path = scratch_dir("ties") + "/t.mcap";
  auto writer = create_mcap(path, Compression::kLz4, 64);
  ASSERT_TRUE(writer.ok());
  const int topic = *(*writer)->add_topic("/imu", msgs::kImuRos2, imu_definition_ros2());
  for (int i = 0; i < 50; ++i) {
    const uint8_t body[5] = {0, 1, 0, 0, static_cast<uint8_t>(i)};
    ASSERT_TRUE((*writer)->write(topic, Time::from_ns(1000 + (i / 10)), body).ok());
  }
  ASSERT_TRUE((*writer)->close().ok());
  auto reader = open_mcap(path);
  ASSERT_TRUE(reader.ok());
  std::vector<int> seen;
  ASSERT_TRUE((*reader)->read({}, [&](const Message& m) {
    seen.push_back(m.data[4]);
    return ok_status();
  }).ok());
  std::vector<int> expected(50);
  for (int i = 0; i < 50; ++i) expected[static_cast<size_t>(i)] = i;
  EXPECT_EQ(seen, expected);
}

TEST(Mcap, EmptyBagHasTopicsAndNoMessages) {
  const std::string path = scratch_dir("empty") + "/e.mcap";
  auto writer = create_mcap(path, Compression::kZstd);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->add_topic("/imu", msgs::kImuRos2, imu_definition_ros2()).ok());
  ASSERT_TRUE((*writer)->close().ok());
  auto reader = open_mcap(path);
  ASSERT_TRUE(reader.ok()) << reader.error().to_string();
  ASSERT_EQ((*reader)->topics().size(), 1u);
  EXPECT_EQ((*reader)->topics()[0].message_count, 0u);
  int n = 0;
  EXPECT_TRUE((*reader)->read({}, [&](const Message&) { ++n; return ok_status(); }).ok());
  EXPECT_EQ(n, 0);
}

TEST(Mcap, WriterRejectsWhatMcapCannotHold) {
  const std::string dir = scratch_dir("writer_errors");
  EXPECT_EQ(create_mcap(dir + "/b.mcap", Compression::kBz2).error().code, ErrorCode::kUnsupported);
  EXPECT_FALSE(create_mcap(dir + "/missing/x.mcap", Compression::kNone).ok());
  auto writer = create_mcap(dir + "/w.mcap", Compression::kNone);
  ASSERT_TRUE(writer.ok());
  const int topic = *(*writer)->add_topic("/imu", msgs::kImuRos2, imu_definition_ros2());
  const uint8_t body[4] = {0, 1, 0, 0};
  EXPECT_EQ((*writer)->write(topic + 1, Time::from_ns(1), body).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ((*writer)->write(topic, Time::from_ns(-1), body).error().code, ErrorCode::kInvalidArgument);
  ASSERT_TRUE((*writer)->close().ok());
  EXPECT_FALSE((*writer)->write(topic, Time::from_ns(1), body).ok());
}

TEST(Mcap, ErrorCallbackStopsTheRead) {
  const std::string path = scratch_dir("stop") + "/s.mcap";
  ASSERT_TRUE(write_fixture_mcap(path, Compression::kLz4, 4096, all_messages()).ok());
  auto reader = open_mcap(path);
  ASSERT_TRUE(reader.ok());
  int n = 0;
  const Status status = (*reader)->read({}, [&](const Message&) -> Status {
    if (++n == 5) return make_error(ErrorCode::kFailed, "enough");
    return ok_status();
  });
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.error().message.find("enough"), std::string::npos);
  EXPECT_EQ(n, 5);
}

/// Opens and reads everything; the error, if any.
std::optional<Error> open_and_read(const std::string& path) {
  auto reader = open_mcap(path);
  if (!reader.ok()) return reader.error();
  const Status status = (*reader)->read({}, [](const Message&) { return ok_status(); });
  if (!status.ok()) return status.error();
  return std::nullopt;
}

TEST(Mcap, EveryTruncationIsAnError) {
  const std::string dir = scratch_dir("truncated");
  ASSERT_TRUE(write_fixture_mcap(dir + "/f.mcap", Compression::kLz4, 4096, all_messages()).ok());
  const std::vector<uint8_t> bytes = read_bytes(dir + "/f.mcap");
  std::vector<size_t> cuts;
  for (size_t n = 0; n < bytes.size(); n += 331) cuts.push_back(n);
  for (size_t n = bytes.size() - 200; n < bytes.size(); ++n) cuts.push_back(n);
  for (const size_t n : cuts) {
    write_bytes(dir + "/t.mcap", std::span(bytes).first(n));
    const auto error = open_and_read(dir + "/t.mcap");
    ASSERT_TRUE(error.has_value()) << "truncated at " << n << " of " << bytes.size();
    EXPECT_FALSE(error->message.empty());
  }
}

TEST(Mcap, ChunkCrcMismatchIsAnError) {
  const std::string dir = scratch_dir("crc");
  ASSERT_TRUE(write_fixture_mcap(dir + "/f.mcap", Compression::kNone, 4096, all_messages()).ok());
  std::vector<uint8_t> bytes = read_bytes(dir + "/f.mcap");
  const auto records = walk_records(bytes);
  const auto chunk = std::find_if(records.begin(), records.end(), [](const RecordAt& r) { return r.opcode == 0x06; });
  ASSERT_NE(chunk, records.end());
  bytes[chunk->offset + 9 + chunk->length - 3] ^= 0x40;  // inside the last message body of the first chunk
  write_bytes(dir + "/c.mcap", bytes);
  const auto error = open_and_read(dir + "/c.mcap");
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->message.find("CRC"), std::string::npos) << error->message;
}

TEST(Mcap, SummaryCrcMismatchIsAnError) {
  const std::string dir = scratch_dir("summary_crc");
  ASSERT_TRUE(write_fixture_mcap(dir + "/f.mcap", Compression::kZstd, 4096, all_messages()).ok());
  std::vector<uint8_t> bytes = read_bytes(dir + "/f.mcap");
  const auto records = walk_records(bytes);
  const auto stats = std::find_if(records.begin(), records.end(), [](const RecordAt& r) { return r.opcode == 0x0B; });
  ASSERT_NE(stats, records.end());
  bytes[stats->offset + 9] ^= 0x01;  // statistics message_count
  write_bytes(dir + "/c.mcap", bytes);
  const auto error = open_and_read(dir + "/c.mcap");
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->message.find("summary section CRC"), std::string::npos) << error->message;
}

TEST(Mcap, FlippedBytesNeverCrash) {
  const std::string dir = scratch_dir("flipped");
  for (const Compression c : {Compression::kNone, Compression::kLz4, Compression::kZstd}) {
    ASSERT_TRUE(write_fixture_mcap(dir + "/f.mcap", c, 4096, all_messages()).ok());
    const std::vector<uint8_t> bytes = read_bytes(dir + "/f.mcap");
    size_t errors = 0;
    size_t tries = 0;
    for (size_t at = 0; at < bytes.size(); at += 211, ++tries) {
      std::vector<uint8_t> damaged = bytes;
      damaged[at] = static_cast<uint8_t>(damaged[at] ^ 0xA5);
      write_bytes(dir + "/d.mcap", damaged);
      if (open_and_read(dir + "/d.mcap").has_value()) ++errors;
    }
    // CRCs cover chunks and the summary, chunks are checked against their index: only bytes the indexed
    // reader never reads (the data section's copies of Schema/Channel records, MessageIndex records, the
    // Header) can change unnoticed, and they are a small part of the file.
    EXPECT_GT(errors, tries * 2 / 3) << errors << " of " << tries;
  }
}

TEST(Mcap, ScanModeChecksTheDataSectionCrc) {
  const std::string dir = scratch_dir("data_crc");
  ASSERT_TRUE(write_fixture_mcap(dir + "/f.mcap", Compression::kZstd, 4096, all_messages()).ok());
  std::vector<uint8_t> bytes = read_bytes(dir + "/f.mcap");
  std::fill(bytes.end() - 8 - 20, bytes.end() - 8, uint8_t{0});  // no summary: scan
  const auto records = walk_records(bytes);
  ASSERT_EQ(records[0].opcode, 0x01);
  bytes[records[0].offset + 9 + 4] ^= 0x20;  // a letter of the Header's profile: only the data CRC covers it
  write_bytes(dir + "/c.mcap", bytes);
  const auto error = open_and_read(dir + "/c.mcap");
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->message.find("data section CRC"), std::string::npos) << error->message;
}

TEST(Mcap, ImpossibleUncompressedSizesAreRefusedBeforeAllocating) {
  const std::string dir = scratch_dir("chunk_size");
  for (const Compression c : {Compression::kLz4, Compression::kZstd}) {
    ASSERT_TRUE(write_fixture_mcap(dir + "/f.mcap", c, 4096, all_messages()).ok());
    std::vector<uint8_t> bytes = read_bytes(dir + "/f.mcap");
    std::fill(bytes.end() - 8 - 20, bytes.end() - 8, uint8_t{0});  // scan: the Chunk header itself is trusted
    const auto records = walk_records(bytes);
    const auto chunk = std::find_if(records.begin(), records.end(), [](const RecordAt& r) { return r.opcode == 0x06; });
    ASSERT_NE(chunk, records.end());
    const uint64_t claimed = uint64_t{1} << 31;  // 2 GiB from a few kB
    std::memcpy(bytes.data() + chunk->offset + 9 + 16, &claimed, sizeof(claimed));
    write_bytes(dir + "/c.mcap", bytes);
    const auto error = open_and_read(dir + "/c.mcap");
    ASSERT_TRUE(error.has_value());
    EXPECT_NE(error->message.find("impossible uncompressed size"), std::string::npos) << error->message;
  }
}

// Inputs the fuzzer (tools/fuzz/fuzz_mcap.cpp) found troublesome, with the error each must now give.
TEST(Mcap, FuzzerFindingsAreErrors) {
  const std::string dir = std::string(SLICT_SOURCE_DIR) + "/tests/io_ros2/regressions/mcap/";
  const std::pair<const char*, const char*> findings[] = {
      // 75 lz4 bytes claiming 168 MB: was allocated (and zero-filled) before decompression failed.
      {"lz4_chunk_claims_huge_size.mcap", "impossible uncompressed size"},
  };
  for (const auto& [file, expected] : findings) {
    const auto error = open_and_read(dir + file);
    ASSERT_TRUE(error.has_value()) << file;
    EXPECT_NE(error->message.find(expected), std::string::npos) << file << ": " << error->message;
  }
}

TEST(Mcap, NotAnMcapFile) {
  const std::string path = scratch_dir("not_mcap") + "/x.mcap";
  const std::string text = "#ROSBAG V2.0\nnot this";
  write_bytes(path, std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  const auto error = open_and_read(path);
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->message.find("MCAP magic"), std::string::npos);
  EXPECT_EQ(open_mcap(scratch_dir("not_mcap") + "/missing.mcap").error().code, ErrorCode::kIo);
}

}  // namespace
}  // namespace slict::io::test
