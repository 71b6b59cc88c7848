#pragma once
// An in-process loop component fed a keyframe sequence over DDS one keyframe at a time (each used before the
// next is sent), on a keyframe store, optionally destroyed and made again on the same store part way: what a
// loop server that never stopped makes of a sequence, to compare a restarted or frozen one with.
#include "node_fixture.hpp"
#include "slict/app/system_options.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/loop/loop_component.hpp"

namespace slict::test {

/// What a loop component made of a keyframe sequence: its corrections by id, and its final pose graph.
struct LoopRun {
  std::map<uint64_t, Correction> corrections;
  std::vector<std::pair<uint64_t, Pose>> graph;
  uint64_t restored = 0;
  size_t most_points_in_memory = 0;  // keyframes' points in the loop closer or the relocaliser, after any keyframe
  uint64_t points_made_again = 0;
};

/// Feeds `keyframes` one at a time (each used before the next is sent) to an in-process loop component on
/// `store`; with `restart_at`, the component is destroyed after that many and a new one made on the same store
/// (its correction id base then comes from the store). `cached_clouds` as LoopComponentOptions.
inline void run_loop(uint32_t domain, const std::vector<Keyframe>& keyframes, const std::string& store, size_t restart_at,
                     LoopRun& out, size_t cached_clouds = static_cast<size_t>(kDefaultCachedClouds)) {
  dds::ParticipantOptions po;
  po.domain = domain;
  po.name = "test_loop_restart";
  auto participant = dds::Participant::create(po);
  EXPECT_TRUE(participant.ok());
  app::SystemOptions options;
  EXPECT_TRUE(load_options_from_file(config_path("sim.yaml"), options).ok());
  auto writer = dds::Writer<dds::KeyframeDds>::create(**participant, "rt/slict/keyframes", dds::QosProfile::kKeyframes);
  auto reader = dds::Reader<dds::CorrectionDds>::create(**participant, "rt/slict/corrected_poses",
                                                        dds::QosProfile::kCorrections);
  EXPECT_TRUE(writer.ok() && reader.ok());
  auto collect = [&] {
    reader->take([&](const dds::CorrectionDds& m) {
      auto c = dds::from_dds(m);
      EXPECT_TRUE(c.ok());
      if (c.ok()) out.corrections[c->sequence] = *c;
    });
  };
  std::unique_ptr<dds::Executor> executor;
  std::unique_ptr<loop::LoopComponent> component;
  auto start = [&](uint64_t base) {
    loop::LoopComponentOptions lo;
    lo.loop = options.loop;
    lo.store_path = store;
    lo.correction_id_base = base;
    lo.cached_clouds = cached_clouds;
    auto e = dds::Executor::create(*participant);
    ASSERT_TRUE(e.ok());
    executor = std::move(*e);
    auto c = loop::LoopComponent::create(*participant, *executor, lo);
    ASSERT_TRUE(c.ok()) << c.error().to_string();
    component = std::move(*c);
    ASSERT_TRUE(executor->start().ok());
    ASSERT_TRUE(writer->wait_for_readers(1, Duration::seconds(30)));
  };
  start(5000);
  for (size_t i = 0; i < keyframes.size(); ++i) {
    auto view = dds::KeyframeView::create(keyframes[i], "odom");
    ASSERT_TRUE(view.ok());
    ASSERT_TRUE(writer->write((*view)->msg).ok());
    ASSERT_TRUE(Listener::wait_until([&] { return component->stats().keyframes == i + 1; }, 60s))
        << "keyframe " << i << ": " << component->summary();
    const loop::FleetCorrector& fleet = component->fleet();
    out.most_points_in_memory = std::max({out.most_points_in_memory, fleet.closer().points().in_memory(),
                                          fleet.relocalizer().points().in_memory()});
    collect();
    if (i + 1 == restart_at) {
      executor->stop();
      component.reset();
      start(0);
      out.restored = component->stats().restored;
    }
  }
  Listener::wait_until([&] { collect(); return false; }, 500ms);
  executor->stop();
  out.graph = component->poses()[0];
  out.points_made_again = component->fleet().closer().points().reloaded();
}

}  // namespace slict::test
