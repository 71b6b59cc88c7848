#include "map_services.hpp"

#include <cstring>
#include <vector>

#include "slict/dds/convert.hpp"
#include "slict/dds/service.hpp"

namespace slict::mapping::detail {

namespace {

using QueryServer = dds::ServiceServer<dds::QuerySurfelsRequestDds, dds::QuerySurfelsResponseDds>;
using AssociateServer = dds::ServiceServer<dds::AssociateRequestDds, dds::AssociateResponseDds>;
using RegionServer = dds::ServiceServer<dds::GetRegionRequestDds, dds::GetRegionResponseDds>;

Eigen::Vector3d from_dds(const geometry_msgs_msg_dds__Point_& p) { return {p.x, p.y, p.z}; }

slict_msgs_msg_dds__Surfel_ to_dds(const Surfel& s) {
  slict_msgs_msg_dds__Surfel_ o{};
  o.mean = {s.mean.x(), s.mean.y(), s.mean.z()};
  o.normal = {s.normal.x(), s.normal.y(), s.normal.z()};
  o.planarity = static_cast<float>(s.planarity);
  o.count = s.count;
  o.depth = static_cast<uint8_t>(s.depth);
  return o;
}

/// A DDS sequence over `v`'s storage (not released by the sample).
template <class Seq, class T>
void view(Seq& seq, std::vector<T>& v) {
  seq._length = seq._maximum = static_cast<uint32_t>(v.size());
  seq._buffer = v.data();
  seq._release = false;
}

/// The fields every reply carries.
template <class Resp>
void head(Resp& r, const MapState& s, const Status& status, std::string& message) {
  r.success = status.ok();
  if (!status.ok()) message = status.error().message;
  r.message = const_cast<char*>(message.c_str());
  r.map_version = s.version;
  r.keyframes = s.keyframes;
}

/// The request's counts are checked before its points are copied: a refused request allocates nothing for them.
Result<std::vector<PointAssociation>> associate_request(const SurfelMap& map, const dds::AssociateRequestDds& req) {
  SLICT_RETURN_IF_ERROR(check_association_counts(req.points._length, req.ranges._length, map.options().server));
  std::vector<Eigen::Vector3d> points(req.points._length);
  for (uint32_t i = 0; i < req.points._length; ++i) points[i] = from_dds(req.points._buffer[i]);
  return associate_points(map, points, std::span<const double>(req.ranges._buffer, req.ranges._length));
}

}  // namespace

msgs::PointCloud2Msg surfel_cloud(std::span<const Surfel> surfels, Time stamp) {
  using F = msgs::PointFieldMsg;
  msgs::PointCloud2Msg m;
  m.header.stamp = stamp;
  m.header.frame_id = "map";
  m.fields = {F{"x", 0, F::kFloat32, 1},        F{"y", 4, F::kFloat32, 1},        F{"z", 8, F::kFloat32, 1},
              F{"normal_x", 12, F::kFloat32, 1}, F{"normal_y", 16, F::kFloat32, 1}, F{"normal_z", 20, F::kFloat32, 1},
              F{"planarity", 24, F::kFloat32, 1}, F{"count", 28, F::kUint32, 1},    F{"depth", 32, F::kUint8, 1}};
  m.point_step = 36;
  m.height = 1;
  m.is_dense = true;
  m.data.assign(surfels.size() * m.point_step, 0);
  for (size_t i = 0; i < surfels.size(); ++i) {
    const Surfel& s = surfels[i];
    const float v[7] = {static_cast<float>(s.mean.x()),   static_cast<float>(s.mean.y()),
                        static_cast<float>(s.mean.z()),   static_cast<float>(s.normal.x()),
                        static_cast<float>(s.normal.y()), static_cast<float>(s.normal.z()),
                        static_cast<float>(s.planarity)};
    uint8_t* at = &m.data[i * m.point_step];
    std::memcpy(at, v, sizeof(v));
    std::memcpy(at + 28, &s.count, 4);
    at[32] = static_cast<uint8_t>(s.depth);
  }
  m.width = static_cast<uint32_t>(surfels.size());
  m.row_step = m.point_step * m.width;
  return m;
}

void answer_query(const MapState& s, const dds::QuerySurfelsRequestDds& req,
                  const std::function<void(dds::QuerySurfelsResponseDds&)>& reply) {
  SurfelQuery q;
  q.region = req.shape == 1 ? QueryRegion::sphere(from_dds(req.centre), req.radius)
                            : QueryRegion::box(from_dds(req.min), from_dds(req.max));
  if (req.shape > 1) q.region.shape = static_cast<QueryRegion::Shape>(req.shape);  // check_region names it
  q.depth = req.depth;
  q.min_points = req.min_points;
  auto found = query_surfels(*s.map, q);
  std::vector<slict_msgs_msg_dds__Surfel_> out;
  if (found.ok()) {
    out.reserve(found->size());
    for (const QueriedSurfel& f : *found) out.push_back(to_dds(f.surfel));
  }
  dds::QuerySurfelsResponseDds r{};
  std::string message;
  head(r, s, found.ok() ? ok_status() : Status(found.error()), message);
  view(r.surfels, out);
  reply(r);
}

void answer_associate(const MapState& s, const dds::AssociateRequestDds& req,
                      const std::function<void(dds::AssociateResponseDds&)>& reply) {
  auto found = associate_request(*s.map, req);
  std::vector<slict_msgs_msg_dds__SurfelAssociation_> out;
  if (found.ok()) {
    out.reserve(found->size());
    for (const PointAssociation& a : *found) {
      slict_msgs_msg_dds__SurfelAssociation_ o{};
      if (a.matches == 0) {
        out.push_back(o);
        continue;
      }
      Surfel surfel;
      surfel.depth = a.best.voxel.depth;
      surfel.count = static_cast<uint32_t>(a.best.count);
      surfel.mean = a.best.mean;
      surfel.normal = a.best.normal;
      surfel.planarity = a.best.planarity;
      o.matches = a.matches;
      o.surfel = to_dds(surfel);
      o.residual = a.best.distance;
      o.score = a.best.score;
      out.push_back(o);
    }
  }
  dds::AssociateResponseDds r{};
  std::string message;
  head(r, s, found.ok() ? ok_status() : Status(found.error()), message);
  view(r.associations, out);
  reply(r);
}

void answer_region(const MapState& s, const dds::GetRegionRequestDds& req,
                   const std::function<void(dds::GetRegionResponseDds&)>& reply) {
  SurfelQuery q;
  q.region = QueryRegion::box(from_dds(req.min), from_dds(req.max));
  q.depth = req.depth;
  q.min_points = req.min_points;
  Status status = check_depth(req.depth, s.map->options(), false);
  std::vector<Surfel> surfels;
  if (status.ok()) {
    auto found = query_surfels(*s.map, q);
    if (found.ok()) {
      surfels.reserve(found->size());
      for (const QueriedSurfel& f : *found) surfels.push_back(f.surfel);
    } else {
      status = found.error();
    }
  }
  const msgs::PointCloud2Msg cloud = surfel_cloud(surfels, Time{});
  const dds::PointCloud2View v(cloud);
  dds::GetRegionResponseDds r{};
  std::string message;
  head(r, s, status, message);
  r.cloud = v.msg();
  reply(r);
}

struct MapServices::Impl {
  std::function<MapState()> state;
  std::function<void(const MapState&, bool)> answered;
  std::unique_ptr<QueryServer> query;
  std::unique_ptr<AssociateServer> associate;
  std::unique_ptr<RegionServer> region;

  /// Answers `req` with `answer` on the map as it is now; `answered` sees the verdict before the reply goes.
  template <class Req, class Resp, class Answer>
  void serve(Answer answer, const Req& req, const std::function<void(Resp&)>& reply) {
    const MapState s = state();
    answer(s, req, [&](Resp& r) {
      answered(s, r.success);
      reply(r);
    });
  }
};

MapServices::MapServices(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MapServices::~MapServices() = default;

Result<std::unique_ptr<MapServices>> MapServices::create(const dds::Participant& p, dds::Executor& executor,
                                                         const std::string& ns, std::function<MapState()> state,
                                                         std::function<void(const MapState&, bool)> answered) {
  auto impl = std::make_unique<Impl>();
  impl->state = std::move(state);
  impl->answered = std::move(answered);
  Impl* self = impl.get();
  SLICT_ASSIGN_OR_RETURN(impl->query, QueryServer::create(p, executor, ns + "/query_surfels", [self](const auto& q, const auto& r) {
    self->serve(answer_query, q, r);
  }));
  SLICT_ASSIGN_OR_RETURN(impl->associate, AssociateServer::create(p, executor, ns + "/associate", [self](const auto& q, const auto& r) {
    self->serve(answer_associate, q, r);
  }));
  SLICT_ASSIGN_OR_RETURN(impl->region, RegionServer::create(p, executor, ns + "/get_region", [self](const auto& q, const auto& r) {
    self->serve(answer_region, q, r);
  }));
  return std::unique_ptr<MapServices>(new MapServices(std::move(impl)));
}

}  // namespace slict::mapping::detail
