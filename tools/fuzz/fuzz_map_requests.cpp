// libFuzzer target: map query service requests as slict_map_server receives them over DDS. The request's
// CDR (with rmw_cyclonedds' 16-byte header) is decoded the way a Cyclone reader does (cdr_sample.hpp), then
// answered by the server's own handlers (mapping/node/src/map_services.hpp) on a small map: every request
// that decodes gets exactly one reply, whose success flag and message agree (a refusal names its reason) and
// whose sequences are in bounds. Selector byte % 5: 0 query_surfels (box or ball), 1 associate, 2
// get_region, 3 export_map (decoded and its formats parsed as the server does; nothing is written), 4
// get_map_stats (decoded only: its one field is a robot id the server looks up).
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_dds.hpp"
#include "fuzz_small_map.hpp"
#include "map_services.hpp"
#include "slict/dds/cdr_sample.hpp"
#include "slict/mapping/map_export.hpp"

namespace {

using slict::fuzz::require;
namespace sm = slict::mapping;

/// The fields every reply has: a refusal carries a message, an answer none.
template <class Resp>
void check_head(const Resp& r, const sm::detail::MapState& s) {
  const bool has_message = r.message != nullptr && r.message[0] != '\0';
  require(bool(r.success) != has_message);
  require(r.map_version == s.version && r.keyframes == s.keyframes);
}

template <class Req, class Resp, class Answer, class Check>
void serve(std::span<const uint8_t> cdr, Answer answer, Check check) {
  slict::dds::CdrSample<Req> req;
  if (!req.decode(cdr).ok()) return;
  const sm::detail::MapState s{&slict::fuzz::small_map(), 7, 1};
  int replies = 0;
  answer(s, req.get(), [&](Resp& r) {
    ++replies;
    check_head(r, s);
    check(req.get(), r);
  });
  require(replies == 1);
}

void query(std::span<const uint8_t> cdr) {
  serve<slict::dds::QuerySurfelsRequestDds, slict::dds::QuerySurfelsResponseDds>(
      cdr, sm::detail::answer_query, [](const auto& req, const auto& r) {
        require(r.success || r.surfels._length == 0);
        for (uint32_t i = 0; i < r.surfels._length; ++i) {
          const auto& f = r.surfels._buffer[i];
          require(req.depth < 0 || f.depth == req.depth);
          require(f.count >= req.min_points && std::isfinite(f.mean.x) && std::isfinite(f.normal.z));
        }
      });
}

void associate(std::span<const uint8_t> cdr) {
  serve<slict::dds::AssociateRequestDds, slict::dds::AssociateResponseDds>(
      cdr, sm::detail::answer_associate, [](const auto& req, const auto& r) {
        require(!r.success || r.associations._length == req.points._length);
        for (uint32_t i = 0; i < r.associations._length; ++i) {
          const auto& a = r.associations._buffer[i];
          require(a.matches == 0 || (std::isfinite(a.residual) && std::isfinite(a.score)));
        }
      });
}

void region(std::span<const uint8_t> cdr) {
  serve<slict::dds::GetRegionRequestDds, slict::dds::GetRegionResponseDds>(
      cdr, sm::detail::answer_region, [](const auto&, const auto& r) {
        const auto& c = r.cloud;
        require(uint64_t{c.width} * c.height * c.point_step == c.data._length);
        require(r.success || c.width == 0);
      });
}

void export_request(std::span<const uint8_t> cdr) {
  slict::dds::CdrSample<slict::dds::ExportMapRequestDds> req;
  if (!req.decode(cdr).ok()) return;
  const auto& r = req.get();
  auto set = sm::parse_map_export_set(r.formats ? r.formats : "");
  if (!set.ok()) require(!set.error().message.empty());
  (void)std::strlen(r.directory ? r.directory : "");
}

void stats_request(std::span<const uint8_t> cdr) {
  slict::dds::CdrSample<slict::dds::GetMapStatsRequestDds> req;
  (void)req.decode(cdr);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  slict::fuzz::DdsInput in;
  if (!slict::fuzz::split_input(data, size, in)) return 0;
  switch (in.selector % 5) {
    case 0: query(in.cdr); break;
    case 1: associate(in.cdr); break;
    case 2: region(in.cdr); break;
    case 3: export_request(in.cdr); break;
    default: stats_request(in.cdr); break;
  }
  return 0;
}
