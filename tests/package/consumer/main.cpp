// A project outside slict using the installed package.
#include <cstdio>

#include "slict/interfaces/lie.hpp"
#include "slict/io/message_reader.hpp"
#include "slict/msgs/cdr.hpp"

int main() {
  const slict::Pose T = slict::lie::interpolate(slict::Pose(), slict::Pose(), 0.5);
  const auto bag = slict::io::open_bag("/nonexistent.bag");
  const auto imu = slict::msgs::decode_imu_cdr(slict::msgs::encode_imu_cdr(slict::msgs::ImuMsg()));
  if (bag.ok() || T.p.norm() != 0.0 || !imu.ok()) return 1;
  std::printf("slict consumer ok\n");
  return 0;
}
