#pragma once
// The whole configuration of a slict run: one YAML file with a group per module. config/*.yaml are
// instances of it (config/README.md lists every key). Groups are added as the modules land.
#include "slict/interfaces/options.hpp"
#include "slict/interfaces/sensors.hpp"

namespace slict::app {

struct SystemOptions final : Options {
  SensorOptions sensors;

  void describe(FieldVisitor& v) override;
};

}  // namespace slict::app
