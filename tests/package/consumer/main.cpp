// A project outside slict using the installed package.
#include <cstdio>

#include "slict/interfaces/lie.hpp"
#include "slict/io/message_reader.hpp"

int main() {
  const slict::Pose T = slict::lie::interpolate(slict::Pose(), slict::Pose(), 0.5);
  const auto bag = slict::io::open_bag("/nonexistent.bag");
  if (bag.ok() || T.p.norm() != 0.0) return 1;
  std::printf("slict consumer ok\n");
  return 0;
}
