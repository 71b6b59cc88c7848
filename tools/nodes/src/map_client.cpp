#include "map_client.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "slict/dds/participant.hpp"
#include "slict/dds/service.hpp"
#include "slict/mapping/pcd_ply.hpp"

namespace slict::nodes {

namespace {

using json = nlohmann::json;

constexpr int kAnswered = 0, kErrorReply = 1, kBadInput = 2, kNoReply = 3;

int bad_input(const std::string& what) {
  std::fprintf(stderr, "slict_map_client: %s\n", what.c_str());
  return kBadInput;
}

/// Latencies of repeated calls, ms.
struct Latency {
  std::vector<double> ms;
  double quantile(double q) const {
    std::vector<double> s = ms;
    std::sort(s.begin(), s.end());
    return s[static_cast<size_t>(std::min<double>(static_cast<double>(s.size()) - 1, std::ceil(q * static_cast<double>(s.size())) - 1))];
  }
  json to_json() const {
    return {{"calls", ms.size()}, {"p50_ms", quantile(0.5)}, {"p99_ms", quantile(0.99)},
            {"max_ms", *std::max_element(ms.begin(), ms.end())}};
  }
  std::string text() const {
    std::ostringstream o;
    o << ms.size() << " calls: latency p50 " << quantile(0.5) << " ms, p99 " << quantile(0.99) << " ms, max "
      << *std::max_element(ms.begin(), ms.end()) << " ms";
    return o.str();
  }
};

/// Calls `service` args.repeat times with `request`; `on_reply(const Resp&)` sees the last reply (it keeps
/// what it needs), so the latency of repeated calls is the round trip and the reply's decoding, not this
/// tool's printing. Returns kAnswered, or kNoReply with the reason printed.
template <class Req, class Resp, class F>
int call(const MapClientArgs& a, const std::string& service, const Req& request, F&& on_reply, Latency* latency) {
  dds::ParticipantOptions po;
  po.domain = a.domain;
  po.config_file = a.dds_config;
  po.name = "slict_map_client";
  po.security = a.security;
  if (po.security.enabled() && po.security.identity.empty()) po.security.identity = "slict_map_client";
  auto participant = dds::Participant::create(po);
  if (!participant.ok()) return bad_input(participant.error().message);
  auto client = dds::ServiceClient<Req, Resp>::create(**participant, a.ns + service);
  if (!client.ok()) return bad_input(client.error().message);
  const Duration timeout = Duration::seconds(a.timeout);
  if (!(*client)->wait_for_service(timeout)) {
    std::fprintf(stderr, "slict_map_client: no map server offers %s%s on domain %u within %g s\n", a.ns.c_str(),
                 service.c_str(), a.domain, a.timeout);
    return kNoReply;
  }
  for (int i = 0; i < a.repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = i + 1 == a.repeat ? (*client)->call(request, on_reply, timeout)
                                       : (*client)->call(request, [](const Resp&) {}, timeout);
    const auto t1 = std::chrono::steady_clock::now();
    if (!s.ok()) {
      std::fprintf(stderr, "slict_map_client: %s\n", s.error().message.c_str());
      return kNoReply;
    }
    if (latency) latency->ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  return kAnswered;
}

/// The reply's verdict: kAnswered, or kErrorReply with its message on stderr.
int verdict(const MapReply& r) {
  if (r.success) return kAnswered;
  std::fprintf(stderr, "slict_map_client: the map server refused: %s\n", r.message.c_str());
  return kErrorReply;
}

geometry_msgs_msg_dds__Point_ point(double x, double y, double z) { return {x, y, z}; }

json surfel_json(const slict_msgs_msg_dds__Surfel_& s) {
  return {{"mean", {s.mean.x, s.mean.y, s.mean.z}}, {"normal", {s.normal.x, s.normal.y, s.normal.z}},
          {"planarity", s.planarity}, {"count", s.count}, {"depth", s.depth}};
}

std::string surfel_text(const slict_msgs_msg_dds__Surfel_& s) {
  char b[256];
  std::snprintf(b, sizeof(b), "depth %u  N %u  rho %.3f  mean %.4f %.4f %.4f  normal %.4f %.4f %.4f", s.depth, s.count,
                static_cast<double>(s.planarity), s.mean.x, s.mean.y, s.mean.z, s.normal.x, s.normal.y, s.normal.z);
  return b;
}

/// Prints the result: JSON (one object) or text lines, then the latency when calls were repeated.
void print(const MapClientArgs& a, json j, const std::vector<std::string>& text, const Latency& latency) {
  if (a.json) {
    if (a.repeat > 1) j["latency"] = latency.to_json();
    std::cout << reply_json_text(j) << "\n";
    return;
  }
  for (const std::string& line : text) std::cout << line << "\n";
  if (a.repeat > 1) std::cout << latency.text() << "\n";
}

std::string state_text(uint64_t version, uint64_t keyframes) {
  return "(map version " + std::to_string(version) + ", " + std::to_string(keyframes) + " keyframes)";
}

/// The region reply's cloud (the layout of rt/slict/map) as a point table.
mapping::PointTable region_table(const sensor_msgs_msg_dds__PointCloud2_& c) {
  using mapping::ScalarType;
  mapping::PointTable t;
  const char* names[7] = {"x", "y", "z", "normal_x", "normal_y", "normal_z", "planarity"};
  for (const char* n : names) t.fields.push_back({n, ScalarType::kFloat32, {}});
  t.fields.push_back({"count", ScalarType::kUInt32, {}});
  t.fields.push_back({"depth", ScalarType::kUInt8, {}});
  // Only surfels whose bytes are all there (64-bit counts: width * height and offsets may pass 2^32).
  const uint64_t n = uint64_t{c.width} * c.height;
  for (uint64_t i = 0; i < n && c.point_step >= 33 && (i + 1) * c.point_step <= c.data._length; ++i) {
    const uint8_t* p = c.data._buffer + i * c.point_step;
    float v[7];
    uint32_t count = 0;
    std::memcpy(v, p, sizeof(v));
    std::memcpy(&count, p + 28, 4);
    for (int k = 0; k < 7; ++k) t.fields[static_cast<size_t>(k)].values.push_back(static_cast<double>(v[k]));
    t.fields[7].values.push_back(count);
    t.fields[8].values.push_back(p[32]);
  }
  return t;
}

}  // namespace

// A server's strings are bytes from the network: bytes that are not UTF-8 print as U+FFFD (dump() would
// throw, and the client would end on an uncaught exception).
std::string reply_json_text(const nlohmann::json& j) { return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace); }

MapReply query_reply(const dds::QuerySurfelsResponseDds& r) {
  MapReply o{bool(r.success), r.message ? r.message : "", {}, {}};
  o.json = {{"success", o.success}, {"message", o.message}, {"map_version", r.map_version},
            {"keyframes", r.keyframes}, {"surfels", json::array()}};
  o.text = {std::to_string(r.surfels._length) + " surfels " + state_text(r.map_version, r.keyframes)};
  for (uint32_t i = 0; i < r.surfels._length; ++i) {
    o.json["surfels"].push_back(surfel_json(r.surfels._buffer[i]));
    o.text.push_back(surfel_text(r.surfels._buffer[i]));
  }
  return o;
}

MapReply associate_reply(const dds::AssociateResponseDds& r) {
  MapReply o{bool(r.success), r.message ? r.message : "", {}, {}};
  o.json = {{"success", o.success}, {"message", o.message}, {"map_version", r.map_version},
            {"keyframes", r.keyframes}, {"associations", json::array()}};
  uint32_t matched = 0;
  for (uint32_t i = 0; i < r.associations._length; ++i) {
    const auto& s = r.associations._buffer[i];
    if (s.matches == 0) {
      o.json["associations"].push_back({{"matches", 0}});
      o.text.push_back(std::to_string(i) + ": none");
      continue;
    }
    ++matched;
    o.json["associations"].push_back({{"matches", s.matches}, {"surfel", surfel_json(s.surfel)},
                                      {"residual", s.residual}, {"score", s.score}});
    char b[96];
    std::snprintf(b, sizeof(b), ": residual %+.4f m  score %.3f  (%u passing)  ", s.residual, s.score, s.matches);
    o.text.push_back(std::to_string(i) + b + surfel_text(s.surfel));
  }
  o.text.insert(o.text.begin(), std::to_string(matched) + " of " + std::to_string(r.associations._length) +
                                    " points associated " + state_text(r.map_version, r.keyframes));
  return o;
}

MapReply region_reply(const dds::GetRegionResponseDds& r, int depth, mapping::PointTable& table) {
  MapReply o{bool(r.success), r.message ? r.message : "", {}, {}};
  table = region_table(r.cloud);
  o.json = {{"success", o.success}, {"message", o.message}, {"map_version", r.map_version},
            {"keyframes", r.keyframes}, {"points", table.size()}};
  o.text = {std::to_string(table.size()) + " surfels at depth " + std::to_string(depth) + " " +
            state_text(r.map_version, r.keyframes)};
  return o;
}

MapReply export_reply(const dds::ExportMapResponseDds& r) {
  MapReply o{bool(r.success), r.message ? r.message : "", {}, {}};
  o.json = {{"success", o.success}, {"message", o.message}, {"files", json::array()}};
  for (uint32_t i = 0; i < r.files._length; ++i) {
    const char* f = r.files._buffer[i] ? r.files._buffer[i] : "";
    o.json["files"].push_back(f);
    o.text.push_back(std::string("wrote ") + f);
  }
  return o;
}

MapReply stats_reply(const dds::GetMapStatsResponseDds& r) {
  MapReply o{bool(r.success), r.message ? r.message : "", {}, {}};
  std::vector<uint64_t> nodes(r.nodes_per_depth._buffer, r.nodes_per_depth._buffer + r.nodes_per_depth._length);
  o.json = {{"success", o.success}, {"message", o.message}, {"keyframes", r.keyframes}, {"points", r.points},
            {"robots", r.robots}, {"corrections_applied", r.corrections_applied}, {"nodes_per_depth", nodes},
            {"memory_bytes", r.memory_bytes}, {"map_version", r.map_version}};
  std::string per_depth;
  for (size_t d = 0; d < nodes.size(); ++d) per_depth += " " + std::to_string(d) + ":" + std::to_string(nodes[d]);
  o.text = {"keyframes " + std::to_string(r.keyframes) + ", points " + std::to_string(r.points) + ", robots " +
                std::to_string(r.robots) + ", corrections applied " + std::to_string(r.corrections_applied),
            "nodes per depth" + per_depth,
            "memory " + std::to_string(r.memory_bytes) + " B, map version " + std::to_string(r.map_version)};
  return o;
}

namespace {

int run_query(const MapClientArgs& a) {
  if (a.box.empty() == a.sphere.empty()) return bad_input("query: give exactly one of --box and --sphere");
  dds::QuerySurfelsRequestDds req{};
  if (!a.box.empty()) {
    req.shape = 0;
    req.min = point(a.box[0], a.box[1], a.box[2]);
    req.max = point(a.box[3], a.box[4], a.box[5]);
  } else {
    req.shape = 1;
    req.centre = point(a.sphere[0], a.sphere[1], a.sphere[2]);
    req.radius = a.sphere[3];
  }
  req.depth = a.depth;
  req.min_points = a.min_points;
  MapReply reply;
  Latency latency;
  const int rc = call<dds::QuerySurfelsRequestDds, dds::QuerySurfelsResponseDds>(
      a, "/query_surfels", req,
      [&](const dds::QuerySurfelsResponseDds& r) { reply = query_reply(r); },
      &latency);
  if (rc != kAnswered) return rc;
  const int v = verdict(reply);
  if (v == kAnswered) print(a, reply.json, reply.text, latency);
  return v;
}

/// Points from --point and --points FILE (PLY or PCD with x y z, else text lines "x y z").
Status read_points(const MapClientArgs& a, std::vector<geometry_msgs_msg_dds__Point_>& out) {
  for (const std::string& p : a.points) {
    double x = 0, y = 0, z = 0;
    char c1 = 0, c2 = 0;
    std::istringstream in(p);
    if (!(in >> x >> c1 >> y >> c2 >> z) || c1 != ',' || c2 != ',' || !(in >> std::ws).eof()) {
      return make_error(ErrorCode::kInvalidArgument, "--point '" + p + "': expected x,y,z");
    }
    out.push_back(point(x, y, z));
  }
  if (a.points_file.empty()) return ok_status();
  const std::string& f = a.points_file;
  const std::string ext = f.size() >= 4 ? f.substr(f.size() - 4) : "";
  if (ext == ".ply" || ext == ".pcd") {
    SLICT_ASSIGN_OR_RETURN(const mapping::PointTable t, mapping::read_point_table(f));
    const mapping::PointField *x = t.find("x"), *y = t.find("y"), *z = t.find("z");
    if (!x || !y || !z) return make_error(ErrorCode::kInvalidArgument, f + ": no x, y and z fields");
    for (size_t i = 0; i < t.size(); ++i) out.push_back(point(x->values[i], y->values[i], z->values[i]));
    return ok_status();
  }
  std::ifstream in(f);
  if (!in) return make_error(ErrorCode::kIo, "cannot read '" + f + "'");
  std::string line;
  for (size_t n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    std::istringstream l(line);
    double x = 0, y = 0, z = 0;
    if (!(l >> x >> y >> z)) return make_error(ErrorCode::kInvalidArgument, f + ":" + std::to_string(n) + ": expected x y z");
    out.push_back(point(x, y, z));
  }
  return ok_status();
}

int run_associate(const MapClientArgs& a) {
  std::vector<geometry_msgs_msg_dds__Point_> points;
  if (const Status s = read_points(a, points); !s.ok()) return bad_input(s.error().message);
  if (points.empty()) return bad_input("associate: no points (--point x,y,z or --points FILE)");
  dds::AssociateRequestDds req{};
  req.points._length = req.points._maximum = static_cast<uint32_t>(points.size());
  req.points._buffer = points.data();
  req.points._release = false;
  MapReply reply;
  Latency latency;
  const int rc = call<dds::AssociateRequestDds, dds::AssociateResponseDds>(
      a, "/associate", req,
      [&](const dds::AssociateResponseDds& r) { reply = associate_reply(r); },
      &latency);
  if (rc != kAnswered) return rc;
  const int v = verdict(reply);
  if (v == kAnswered) print(a, reply.json, reply.text, latency);
  return v;
}

int run_region(const MapClientArgs& a) {
  if (a.box.empty()) return bad_input("region: --box is required");
  dds::GetRegionRequestDds req{};
  req.min = point(a.box[0], a.box[1], a.box[2]);
  req.max = point(a.box[3], a.box[4], a.box[5]);
  req.depth = a.depth;
  req.min_points = a.min_points;
  MapReply reply;
  mapping::PointTable table;
  Latency latency;
  const int rc = call<dds::GetRegionRequestDds, dds::GetRegionResponseDds>(
      a, "/get_region", req,
      [&](const dds::GetRegionResponseDds& r) { reply = region_reply(r, a.depth, table); },
      &latency);
  if (rc != kAnswered) return rc;
  if (const int v = verdict(reply); v != kAnswered) return v;
  if (!a.out.empty()) {
    if (const Status s = mapping::write_point_table(a.out, table); !s.ok()) return bad_input(s.error().message);
    reply.json["file"] = a.out;
    reply.text.push_back("written to " + a.out);
  }
  print(a, reply.json, reply.text, latency);
  return kAnswered;
}

int run_export(const MapClientArgs& a) {
  dds::ExportMapRequestDds req{};
  req.directory = const_cast<char*>(a.directory.c_str());
  req.formats = const_cast<char*>(a.formats.c_str());
  MapReply reply;
  Latency latency;
  const int rc = call<dds::ExportMapRequestDds, dds::ExportMapResponseDds>(
      a, "/export_map", req,
      [&](const dds::ExportMapResponseDds& r) { reply = export_reply(r); },
      &latency);
  if (rc != kAnswered) return rc;
  const int v = verdict(reply);
  if (v == kAnswered) print(a, reply.json, reply.text, latency);
  return v;
}

int run_stats(const MapClientArgs& a) {
  dds::GetMapStatsRequestDds req{};
  req.robot_id = a.robot < 0 ? 0xFFFFFFFFu : static_cast<uint32_t>(a.robot);
  MapReply reply;
  Latency latency;
  const int rc = call<dds::GetMapStatsRequestDds, dds::GetMapStatsResponseDds>(
      a, "/get_map_stats", req,
      [&](const dds::GetMapStatsResponseDds& r) { reply = stats_reply(r); },
      &latency);
  if (rc != kAnswered) return rc;
  const int v = verdict(reply);
  if (v == kAnswered) print(a, reply.json, reply.text, latency);
  return v;
}

void add_common(CLI::App& c, MapClientArgs& a) {
  c.add_option("--domain", a.domain, "DDS domain id")->check(CLI::Range(0, 232));
  c.add_option("--dds-config", a.dds_config, "Cyclone DDS XML (default: the built-in loopback configuration)")
      ->check(CLI::ExistingFile);
  c.add_option("--security", a.security.dir, "DDS Security folder made by slict_security init (default: no security)");
  c.add_option("--identity", a.security.identity, "identity in the --security folder")->default_str("slict_map_client");
  c.add_option("--ns", a.ns, "the map server's namespace");
  c.add_option("--timeout", a.timeout, "s to wait for the map server and for each reply")->check(CLI::Range(0.01, 3600.0));
  c.add_flag("--json", a.json, "print JSON instead of text");
}

}  // namespace

void add_map_client_commands(CLI::App& app, MapClientArgs& a) {
  app.require_subcommand(1);
  app.set_version_flag("--version", "slict 0.1.0");
  CLI::App* q = app.add_subcommand("query", "the surfels whose mean lies in a box or a sphere");
  q->add_option("--box", a.box, "xmin ymin zmin xmax ymax zmax (m, map frame)")->expected(6);
  q->add_option("--sphere", a.sphere, "cx cy cz radius (m, map frame)")->expected(4);
  q->add_option("--depth", a.depth, "one depth (-1: every depth)");
  q->add_option("--min-points", a.min_points, "only surfels of at least this many points");
  q->add_option("--repeat", a.repeat, "make the call this many times and print the latency")->check(CLI::Range(1, 1000000));
  CLI::App* s = app.add_subcommand("associate", "associate points (map frame) with the map's own association");
  s->add_option("--point", a.points, "x,y,z (repeatable)");
  s->add_option("--points", a.points_file, "PLY or PCD with x y z, or a text file of x y z lines")->check(CLI::ExistingFile);
  s->add_option("--repeat", a.repeat, "make the call this many times and print the latency")->check(CLI::Range(1, 1000000));
  CLI::App* r = app.add_subcommand("region", "the surfels of a box at one depth as a cloud");
  r->add_option("--box", a.box, "xmin ymin zmin xmax ymax zmax (m, map frame)")->expected(6)->required();
  r->add_option("--depth", a.depth, "the depth")->required();
  r->add_option("--min-points", a.min_points, "only surfels of at least this many points");
  r->add_option("--out", a.out, "write the cloud to this PLY or PCD file");
  CLI::App* e = app.add_subcommand("export", "the map server writes its map into a folder on its machine");
  e->add_option("--dir", a.directory, "folder on the server's machine")->required();
  e->add_option("--formats", a.formats, "comma-separated: vdb, ply_points, ply_surfels, native, mesh, all (empty: all but mesh)");
  CLI::App* t = app.add_subcommand("stats", "what the map server holds");
  t->add_option("--robot", a.robot, "one robot's keyframe count (default: all robots)");
  for (CLI::App* c : {q, s, r, e, t}) add_common(*c, a);
}

int run_map_client(const CLI::App& app, const MapClientArgs& a) {
  if (app.got_subcommand("query")) return run_query(a);
  if (app.got_subcommand("associate")) return run_associate(a);
  if (app.got_subcommand("region")) return run_region(a);
  if (app.got_subcommand("export")) return run_export(a);
  if (app.got_subcommand("stats")) return run_stats(a);
  return bad_input("no command");
}

}  // namespace slict::nodes
