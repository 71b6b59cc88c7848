#pragma once
// DDS domain ids of the tests: each test has its own offset n in [0, 50), and the base comes from the build
// folder (tests/CMakeLists.txt), so two checkouts running their tests at the same time on one machine do
// not hear each other. tests/interop uses the offsets 38 to 43, test_security.cpp 44 to 47, test_persist.cpp 5 to 9
// and 14 to 17, test_faults.cpp 10 to 13 and 18, test_fleet.cpp 27, test_netns.cpp 26 and 34, test_loop_delivery.cpp 19, 20, 28 to 30 and 48,
// test_transport.cpp 1 to 4 and 49.
#include <cstdint>

namespace slict::test {
constexpr uint32_t test_domain(uint32_t n) { return SLICT_TEST_DOMAIN_BASE + n; }
}  // namespace slict::test
