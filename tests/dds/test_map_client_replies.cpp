// slict_map_client's reply readers (tools/nodes/src/map_client.hpp), which fuzz_map_replies drives with
// whatever bytes a peer sends: a reply is read into the client's text and --json output without throwing or
// reading past its buffers, whatever its strings and counts hold.
#include <gtest/gtest.h>

#include <cstring>

#include "map_client.hpp"

namespace slict::nodes {
namespace {

TEST(MapClientReplies, StringsThatAreNotUtf8StillMakeJson) {
  dds::GetMapStatsResponseDds r{};
  char message[] = "robot \xff\xfe has no keyframes";
  r.success = false;
  r.message = message;
  const MapReply reply = stats_reply(r);
  EXPECT_FALSE(reply.success);
  EXPECT_EQ(reply.message, message);
  std::string text;
  ASSERT_NO_THROW(text = reply_json_text(reply.json));
  EXPECT_NE(text.find("robot \xef\xbf\xbd\xef\xbf\xbd has no keyframes"), std::string::npos) << text;  // U+FFFD each

  dds::ExportMapResponseDds e{};
  char file[] = "/tmp/\xc3(.ply";
  char* files[] = {file, nullptr};
  e.success = true;
  e.files = {2, 2, files, false};
  const MapReply exported = export_reply(e);
  ASSERT_NO_THROW(text = reply_json_text(exported.json));
  EXPECT_EQ(exported.text.size(), 2u);  // a null name is read as empty
}

TEST(MapClientReplies, ARegionTableHoldsOnlyTheSurfelsWhoseBytesAreThere) {
  dds::GetRegionResponseDds r{};
  std::vector<uint8_t> data(36 * 3 + 20, 0);
  for (size_t i = 0; i < 3; ++i) {
    const float x = static_cast<float>(i);
    std::memcpy(&data[i * 36], &x, 4);
  }
  r.success = true;
  r.cloud.point_step = 36;
  r.cloud.height = 1;
  r.cloud.data = {static_cast<uint32_t>(data.size()), static_cast<uint32_t>(data.size()), data.data(), false};
  mapping::PointTable table;
  for (uint32_t width : {2u, 3u, 4u, 0xFFFFFFFFu}) {
    r.cloud.width = width;
    const MapReply reply = region_reply(r, 2, table);
    EXPECT_EQ(table.size(), std::min<size_t>(width, 3)) << width;
    EXPECT_EQ(reply.json["points"], table.size());
  }
  // width * height past 2^32 and a point_step whose multiples pass 2^32: still only whole surfels.
  r.cloud.width = 0x10000;
  r.cloud.height = 0x10001;
  r.cloud.point_step = 0x80000000u;
  (void)region_reply(r, 2, table);
  EXPECT_EQ(table.size(), 0u);
}

}  // namespace
}  // namespace slict::nodes
