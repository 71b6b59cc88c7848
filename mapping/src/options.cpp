#include "slict/mapping/surfel_map_options.hpp"

#include <sstream>
#include <string>

namespace slict::mapping {

namespace {

/// Checks every numeric field against the range its describe() declares, so options built in code get
/// the same checks as options loaded from YAML. Keys are reported with their group prefix.
class RangeChecker final : public FieldVisitor {
 public:
  Status result() const { return status_; }

  void field(std::string_view key, double& value, Range range, std::string_view) override { check(key, value, range); }
  void field(std::string_view key, int& value, Range range, std::string_view) override {
    check(key, static_cast<double>(value), range);
  }
  void field(std::string_view, bool&, std::string_view) override {}
  void field(std::string_view, std::string&, std::string_view) override {}
  void field(std::string_view key, Duration& value, Range range, std::string_view) override {
    check(key, value.seconds(), range);
  }
  void choice(std::string_view key, int& index, std::initializer_list<std::string_view> choices,
              std::string_view) override {
    if (index < 0 || static_cast<size_t>(index) >= choices.size()) fail(key, "is not one of its choices");
  }
  void transform(std::string_view, std::string_view, Pose&, std::string_view) override {}
  void group(std::string_view key, Options& sub, std::string_view) override {
    prefix_ += std::string(key) + ".";
    sub.describe(*this);
    prefix_.resize(prefix_.size() - key.size() - 1);
  }
  void numbers(std::string_view, std::vector<double>&, size_t, std::string_view) override {}

 protected:
  size_t begin_list(std::string_view, size_t n, std::string_view) override { return n; }
  void begin_item(size_t) override {}
  void end_item(size_t, Options&) override {}
  void end_list() override {}

 private:
  void check(std::string_view key, double value, const Range& range) {
    if (!range.contains(value)) {
      std::ostringstream os;
      os << value << " is outside " << range.to_string();
      fail(key, os.str());
    }
  }
  void fail(std::string_view key, const std::string& what) {
    if (status_) status_ = make_error(ErrorCode::kInvalidArgument, prefix_ + std::string(key) + ": " + what);
  }

  std::string prefix_;
  Status status_;
};

template <class O>
Status check_ranges(const O& options) {
  O copy = options;
  RangeChecker checker;
  copy.describe(checker);
  return checker.result();
}

}  // namespace

void AssociationOptions::describe(FieldVisitor& v) {
  v.field("depth_min", depth_min, Range::closed(1, 13), "finest depth associated (leaves, depth 0, never are)");
  v.field("depth_max", depth_max, Range::closed(1, 13), "coarsest depth associated, D_max (ref 6)");
  v.field("min_points", min_points, Range::closed(1, 16777215), "N_min: fewest points of an associated surfel (ref 10)");
  v.field("min_planarity", min_planarity, Range::closed(0.0, 1.0), "rho_min at depths >= 2: rho must exceed it (ref 0.6)");
  v.field("min_planarity_depth_1", min_planarity_depth_1, Range::closed(0.0, 1.0),
          "rho_min at depth 1 (ref 0.2)");
  v.field("radius", radius, Range::positive(), "r, m: a surfel's cube must meet the sphere of this radius (ref 0.1)");
  v.field("max_distance", max_distance, Range::positive(), "d_max, m: the point-to-plane distance abs(n^T (f - mu)) must be below it (ref 0.3)");
  v.choice_enum("keep", keep, {"all", "finest"},
                "all: every passing surfel; finest: per depth the nearest, then the finest depth scoring above min_score");
  v.field("min_score", min_score, Range::closed(-1.0, 1.0),
          "finest: the score (1 - 0.9 abs(d) / range) rho must exceed it, range = norm(f_body) (reference code 0.1)");
}

Status AssociationOptions::validate() const {
  SLICT_RETURN_IF_ERROR(check_ranges(*this));
  if (depth_min > depth_max) {
    return make_error(ErrorCode::kInvalidArgument, "depth_min (" + std::to_string(depth_min) +
                                                       ") must not exceed depth_max (" + std::to_string(depth_max) + ")");
  }
  return ok_status();
}

void MapServiceOptions::describe(FieldVisitor& v) {
  v.field("max_extent", max_extent, Range::positive(), "m: largest box edge or sphere diameter a map query may span");
  v.field("max_surfels", max_surfels, Range::closed(1, 10000000), "most surfels one query reply may hold (more: an error reply)");
  v.field("max_points", max_points, Range::closed(1, 10000000), "most points one association request may hold");
  v.field("mesh_depth", mesh_depth, Range::closed(0, 13), "depth whose surfel means the mesh export reconstructs");
  v.field("mesh_max_edge", mesh_max_edge, Range::closed(0.0, 1000.0), "m: longest triangle edge of the mesh export (0: 3 voxel edges at mesh_depth)");
}

Status MapServiceOptions::validate() const { return check_ranges(*this); }

void SurfelMapOptions::describe(FieldVisitor& v) {
  v.field("leaf_size", leaf_size, Range::closed(1e-3, 100.0), "l, m: edge of a leaf voxel (ref 0.05; the paper uses 0.1)");
  v.field("depth_max", depth_max, Range::closed(1, 13), "coarsest depth stored; the map has depth_max + 1 levels");
  v.field("keep_leaves", keep_leaves, "also store depth 0 (never associated; costs memory and insertion time)");
  v.group("association", association, "point-to-surfel association (METHOD.md step 4)");
  v.group("server", server, "limits and settings of the map server's services");
}

Status SurfelMapOptions::validate() const {
  SLICT_RETURN_IF_ERROR(check_ranges(*this));
  if (depth_max - depth_min() > 12) {
    return make_error(ErrorCode::kInvalidArgument,
                      "depth_max: " + std::to_string(depth_max) + " stores " + std::to_string(depth_max - depth_min() + 1) +
                          " levels; at most 13 are supported (12 with keep_leaves)");
  }
  if (association.depth_max > depth_max) {
    return make_error(ErrorCode::kInvalidArgument, "association.depth_max (" + std::to_string(association.depth_max) +
                                                       ") exceeds the map's depth_max (" + std::to_string(depth_max) + ")");
  }
  if (Status s = association.validate(); !s) return s.error().wrap("association");
  if (Status s = server.validate(); !s) return s.error().wrap("server");
  if (server.mesh_depth < depth_min() || server.mesh_depth > depth_max) {
    return make_error(ErrorCode::kInvalidArgument, "server.mesh_depth (" + std::to_string(server.mesh_depth) +
                                                       ") is not a depth the map stores (" + std::to_string(depth_min()) +
                                                       ".." + std::to_string(depth_max) + ")");
  }
  return ok_status();
}

}  // namespace slict::mapping
