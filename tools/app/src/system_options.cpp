#include "slict/app/system_options.hpp"

namespace slict::app {

void SystemOptions::describe(FieldVisitor& v) {
  v.group("sensors", sensors, "lidars, IMU and their conventions");
}

}  // namespace slict::app
