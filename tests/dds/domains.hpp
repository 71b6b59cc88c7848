#pragma once
// DDS domain ids of the tests: each test has its own offset n in [0, 50), and the base comes from the build
// folder (tests/dds/CMakeLists.txt), so two checkouts running their tests at the same time on one machine do
// not hear each other. Offsets 44..47: test_security.cpp.
#include <cstdint>

namespace slict::test {
constexpr uint32_t test_domain(uint32_t n) { return SLICT_TEST_DOMAIN_BASE + n; }
}  // namespace slict::test
