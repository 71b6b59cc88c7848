// Typed options: defaults, unknown keys, ranges, types, transforms in either direction, --set
// overrides, and write-then-read round trips, on a small options tree and on SensorOptions.
#include <gtest/gtest.h>

#include "slict/interfaces/lie.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/interfaces/sensors.hpp"

namespace slict {
namespace {

struct Inner final : Options {
  double radius = 0.1;
  int levels = 6;
  void describe(FieldVisitor& v) override {
    v.field("radius", radius, Range::positive(), "m");
    v.field("levels", levels, Range::closed(1, 16), "");
  }
};

struct Item final : Options {
  std::string name = "x";
  void describe(FieldVisitor& v) override { v.field("name", name, ""); }
  Status validate() const override {
    if (name == "bad") return make_error(ErrorCode::kInvalidArgument, "name: 'bad' is not allowed");
    return ok_status();
  }
};

struct Outer final : Options {
  bool enabled = false;
  Duration period = Duration::milliseconds(100);
  Inner inner;
  std::vector<Item> items;
  std::vector<double> weights{1, 2};
  void describe(FieldVisitor& v) override {
    v.field("enabled", enabled, "");
    v.field("period", period, Range::closed(0.001, 1.0), "s");
    v.group("inner", inner, "");
    v.list("items", items, "");
    v.numbers("weights", weights, 0, "");
  }
};

std::string load_error(const std::string& yaml, Options& o, std::vector<OptionOverride> ov = {}) {
  const Status s = load_options_from_string(yaml, o, "test.yaml", ov);
  return s.ok() ? std::string() : s.error().message;
}

TEST(Options, DefaultsWhenAbsentAndValuesWhenGiven) {
  Outer o;
  ASSERT_EQ(load_error("", o), "");
  EXPECT_EQ(o.inner.levels, 6);
  Outer p;
  ASSERT_EQ(load_error("enabled: true\nperiod: 0.05\ninner: {radius: 0.2}\nitems: [{name: a}, {name: b}]\n"
                       "weights: [3, 4, 5]\n", p), "");
  EXPECT_TRUE(p.enabled);
  EXPECT_EQ(p.period.ns(), 50000000);
  EXPECT_DOUBLE_EQ(p.inner.radius, 0.2);
  EXPECT_EQ(p.inner.levels, 6);
  ASSERT_EQ(p.items.size(), 2u);
  EXPECT_EQ(p.items[1].name, "b");
  EXPECT_EQ(p.weights, (std::vector<double>{3, 4, 5}));
}

TEST(Options, UnknownKeysAreRejectedWithTheirPath) {
  Outer o;
  EXPECT_NE(load_error("enabeld: true\n", o).find("enabeld: unknown key"), std::string::npos);
  Outer p;
  EXPECT_NE(load_error("inner: {radius: 0.2, levles: 3}\n", p).find("inner.levles: unknown key"), std::string::npos);
  Outer q;
  EXPECT_NE(load_error("items: [{name: a}, {nme: b}]\n", q).find("items.1.nme: unknown key"), std::string::npos);
}

TEST(Options, RangesAndTypesAreChecked) {
  Outer a;
  EXPECT_NE(load_error("inner: {radius: -1}\n", a).find("inner.radius: value -1 is out of range (0, inf]"),
            std::string::npos);
  Outer b;
  EXPECT_NE(load_error("inner: {levels: 17}\n", b).find("inner.levels"), std::string::npos);
  Outer c;
  EXPECT_NE(load_error("inner: {levels: 2.5}\n", c).find("expected an integer"), std::string::npos);
  Outer d;
  EXPECT_NE(load_error("enabled: maybe\n", d).find("enabled: expected true or false"), std::string::npos);
  Outer e;
  EXPECT_NE(load_error("inner: {radius: abc}\n", e).find("expected a finite number"), std::string::npos);
  Outer f;
  EXPECT_NE(load_error("inner: {radius: .nan}\n", f).find("expected a finite number"), std::string::npos);
  Outer g;
  EXPECT_NE(load_error("inner: 3\n", g).find("inner: expected a map"), std::string::npos);
  Outer h;
  EXPECT_NE(load_error("items: [{name: bad}]\n", h).find("items.0: name: 'bad' is not allowed"), std::string::npos);
  Outer i;
  EXPECT_NE(load_error("{{{", i).find("not valid YAML"), std::string::npos);
  Outer j;
  EXPECT_NE(load_error("- 1\n- 2\n", j).find("top level must be a map"), std::string::npos);
}

TEST(Options, OverridesApplyBeforeChecks) {
  Outer o;
  ASSERT_EQ(load_error("items: [{name: a}]\n", o,
                       {*OptionOverride::parse("inner.levels=3"), *OptionOverride::parse("items.0.name=z"),
                        *OptionOverride::parse("enabled=true")}),
            "");
  EXPECT_EQ(o.inner.levels, 3);
  EXPECT_EQ(o.items[0].name, "z");
  EXPECT_TRUE(o.enabled);
  Outer p;
  EXPECT_NE(load_error("", p, {*OptionOverride::parse("inner.levls=3")}).find("inner.levls: unknown key"),
            std::string::npos);
  Outer q;
  EXPECT_NE(load_error("items: [{name: a}]\n", q, {*OptionOverride::parse("items.4.name=z")}).find("not an index"),
            std::string::npos);
  EXPECT_FALSE(OptionOverride::parse("no_equals").ok());
  EXPECT_FALSE(OptionOverride::parse("=3").ok());
  // List elements as the key reference writes them.
  Outer r;
  ASSERT_EQ(load_error("items: [{name: a}, {name: b}]\n", r, {*OptionOverride::parse("items[1].name=z")}), "");
  EXPECT_EQ(r.items[0].name, "a");
  EXPECT_EQ(r.items[1].name, "z");
  EXPECT_EQ(OptionOverride::parse("items[1].name=z")->path, "items.1.name");
  EXPECT_EQ(OptionOverride::parse("a[0][1].b=z")->path, "a.0.1.b");
  for (const char* bad : {"items[x].name=z", "items[1.name=z", "items1].name=z", "items[].name=z", "items[1]name=z",
                          "[0].a=1", "a.[0]=1", "a[0].=1", ".a=1", "a..b=1", "a.=1"}) {
    const auto parsed = OptionOverride::parse(bad);
    ASSERT_FALSE(parsed.ok()) << bad;
    EXPECT_NE(parsed.error().message.find("--set"), std::string::npos) << bad;
  }
}

TEST(Options, WriteThenReadIsIdentity) {
  Outer o;
  o.enabled = true;
  o.period = Duration::nanoseconds(123456789);
  o.inner.radius = 0.1 + 1e-12;
  o.items.resize(2);
  o.items[1].name = "second";
  const std::string yaml = options_to_yaml(o);
  Outer back;
  ASSERT_EQ(load_error(yaml, back), "") << yaml;
  EXPECT_EQ(back.enabled, true);
  EXPECT_EQ(back.period.ns(), 123456789);
  EXPECT_EQ(back.inner.radius, o.inner.radius);
  ASSERT_EQ(back.items.size(), 2u);
  EXPECT_EQ(back.items[1].name, "second");
}

TEST(SensorOptions, ExtrinsicEitherDirection) {
  SensorOptions fwd;
  ASSERT_EQ(load_error("lidars:\n  - topic: /a\n    T_body_lidar: {translation: [1, 2, 3], rotation: [0, 0, 0.7071067811865476, "
                       "0.7071067811865476]}\n", fwd), "");
  SensorOptions inv;
  const Pose T_body_lidar = fwd.lidars[0].T_body_lidar;
  const Pose T_lidar_body = T_body_lidar.inverse();
  const std::string text = "lidars:\n  - topic: /a\n    T_lidar_body: {matrix: [" + [&] {
    std::string m;
    const Eigen::Matrix4d M = T_lidar_body.matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m += (m.empty() ? "" : ", ") + std::to_string(M(r, c));
    return m;
  }() + "]}\n";
  ASSERT_EQ(load_error(text, inv), "");
  EXPECT_NEAR((inv.lidars[0].T_body_lidar.matrix() - T_body_lidar.matrix()).norm(), 0.0, 1e-5);
  EXPECT_NEAR((T_body_lidar * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1, 3, 3)).norm(), 0.0, 1e-12);
  SensorOptions both;
  EXPECT_NE(load_error("lidars:\n  - topic: /a\n    T_body_lidar: {translation: [0,0,0]}\n    T_lidar_body: "
                       "{translation: [0,0,0]}\n", both).find("give one direction only"), std::string::npos);
  SensorOptions badq;
  EXPECT_NE(load_error("lidars:\n  - {topic: /a, T_body_lidar: {rotation: [0, 0, 0, 2]}}\n", badq).find("unit norm"),
            std::string::npos);
  SensorOptions badm;
  EXPECT_NE(load_error("lidars:\n  - {topic: /a, T_body_lidar: {matrix: [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}}\n", badm)
                .find("not a rotation"), std::string::npos);
}

TEST(SensorOptions, ConventionsAndCrossChecks) {
  SensorOptions s;
  ASSERT_EQ(load_error("lidars:\n  - {topic: /os, stamp_position: end, time_field: t, time_unit: ns, missing_time: azimuth}\n"
                       "imu: {topic: /imu, rate_hz: 400, accel_in_g: true}\nstamp_source: receive\n", s), "");
  EXPECT_EQ(s.lidars[0].stamp_position, StampPosition::kEnd);
  EXPECT_EQ(s.lidars[0].time_unit, PointTimeUnit::kNanoseconds);
  EXPECT_EQ(s.lidars[0].missing_time, MissingPointTime::kAzimuth);
  EXPECT_TRUE(s.imu.accel_in_g);
  EXPECT_EQ(s.stamp_source, StampSource::kReceive);
  SensorOptions bad_unit;
  EXPECT_NE(load_error("lidars: [{topic: /a, time_unit: minutes}]\n", bad_unit).find("'minutes' is not one of: auto, ns"),
            std::string::npos);
  SensorOptions same_topic;
  EXPECT_NE(load_error("lidars: [{topic: /a}, {topic: /a}]\n", same_topic).find("share the topic"), std::string::npos);
  SensorOptions primary;
  EXPECT_NE(load_error("lidars: [{topic: /a}]\nprimary_lidar: 1\n", primary).find("primary_lidar"), std::string::npos);
  SensorOptions ranges;
  EXPECT_NE(load_error("lidars: [{topic: /a, min_range: 5, max_range: 2}]\n", ranges).find("lidars.0: min_range"),
            std::string::npos);
  SensorOptions none;
  EXPECT_NE(load_error("lidars: []\n", none).find("at least one lidar"), std::string::npos);
}

}  // namespace
}  // namespace slict
