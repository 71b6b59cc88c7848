#pragma once
// The figures slict_eval and slict_offline draw (figure.hpp holds the drawing):
//  - the evaluation figure, what evo users expect, for one or several estimates against one reference:
//    a top view of each estimate coloured by its ATE translation error (one colour bar for all), the ATE
//    over time, the RPE per segment length (KITTI style) and the error along x, y and z over time;
//  - the top view of a map: points coloured by height, the trajectory and the loop edges on top.
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "slict/eval/evaluation.hpp"
#include "slict/eval/figure.hpp"

namespace slict::eval {

struct NamedEvaluation {
  std::string name;  // legend entry, e.g. the estimate's file name
  const Evaluation* evaluation = nullptr;
};

/// The colour of the k-th estimate in every panel but the top views (matplotlib's tab10 without grey).
Rgb estimate_color(size_t k);

/// Every evaluation is of an estimate against the same reference. Empty input: a figure without panels
/// (write_plot rejects it).
Figure make_figure(const std::vector<NamedEvaluation>& evaluations);
Figure make_figure(const Evaluation& evaluation, const std::string& name = "estimate");

/// The panel's note on the segment lengths: KITTI's, scaled to a path shorter than 800 m, or given.
std::string segment_lengths_note(const Evaluation& evaluation);

struct MapPicture {
  std::string title = "Map, top view";
  std::vector<Eigen::Vector3d> points;                                  // map frame, m
  std::vector<Eigen::Vector3d> trajectory;                              // body positions, time order
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> loop_edges;  // the two keyframes' positions
  int width = 1100;
  int height = 900;
};

/// Map points binned into cells of about 2 px, each cell showing its highest point (what is seen from
/// above), coloured by height over the 2nd..98th percentile of the cells' heights, with a colour bar; the
/// loop edges (5 px, magenta) and the trajectory (2 px, red) on top, a scale bar in metres.
Figure make_map_figure(const MapPicture& picture);

}  // namespace slict::eval
