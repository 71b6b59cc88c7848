// libFuzzer target: map service replies as slict_map_client reads them: the reply's CDR decoded the way a
// Cyclone reader does (cdr_sample.hpp), then the client's own reply readers (tools/nodes/src/map_client.hpp)
// that make its text and JSON output. What must hold: the JSON --json prints is made (whatever bytes the strings hold), the
// verdict is the reply's success flag, a region's table holds only surfels whose bytes are all there.
// Selector byte % 5: 0 query_surfels, 1 associate, 2 get_region, 3 export_map, 4 get_map_stats.
#include <nlohmann/json.hpp>

#include "fuzz_dds.hpp"
#include "map_client.hpp"
#include "slict/dds/cdr_sample.hpp"

namespace {

using slict::fuzz::require;
namespace nodes = slict::nodes;

void check(const nodes::MapReply& reply, bool success) {
  require(reply.success == success);
  (void)nodes::reply_json_text(reply.json);
}

template <class Resp, class Read>
void read(std::span<const uint8_t> cdr, Read read_reply) {
  slict::dds::CdrSample<Resp> resp;
  if (!resp.decode(cdr).ok()) return;
  check(read_reply(resp.get()), resp.get().success);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  slict::fuzz::DdsInput in;
  if (!slict::fuzz::split_input(data, size, in)) return 0;
  using namespace slict::dds;
  switch (in.selector % 5) {
    case 0: read<QuerySurfelsResponseDds>(in.cdr, nodes::query_reply); break;
    case 1: read<AssociateResponseDds>(in.cdr, nodes::associate_reply); break;
    case 2:
      read<GetRegionResponseDds>(in.cdr, [](const GetRegionResponseDds& r) {
        slict::mapping::PointTable table;
        nodes::MapReply reply = nodes::region_reply(r, 0, table);
        const auto& c = r.cloud;
        const uint64_t whole = c.point_step >= 33 ? c.data._length / c.point_step : 0;
        require(table.size() <= whole && table.size() <= uint64_t{c.width} * c.height);
        return reply;
      });
      break;
    case 3: read<ExportMapResponseDds>(in.cdr, nodes::export_reply); break;
    default: read<GetMapStatsResponseDds>(in.cdr, nodes::stats_reply); break;
  }
  return 0;
}
