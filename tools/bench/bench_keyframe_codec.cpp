// The slict side of keyframe delivery, without the transport: KeyframeView::create (encode) and
// dds::from_dds (copy out of the sample, checks, PointCloud2 decoding) of a keyframe cloud, plain and
// compressed, for 2 MB and 8 MB clouds (the payloads of slict_bench_dds). Bytes/s count the plain layout.
#include <benchmark/benchmark.h>

#include <random>

#include "slict/dds/keyframe_codec.hpp"

namespace {

using namespace slict;  // NOLINT(google-build-using-namespace): a benchmark file, no header

Keyframe keyframe(size_t megabytes) {
  const size_t points = megabytes * 1000000 / 24;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-50.f, 50.f);
  auto cloud = std::make_shared<PointCloud>();
  cloud->stamp = Time::from_ns(1000);
  cloud->points.reserve(points);
  for (size_t i = 0; i < points; ++i) {
    cloud->points.push_back(Point{u(rng), u(rng), u(rng) / 10, 1.f, static_cast<int32_t>(i % 100000000), 3, 0});
  }
  Keyframe kf;
  kf.stamp = Time::from_ns(1000);
  kf.cloud_body = cloud;
  return kf;
}

void BM_KeyframeEncode(benchmark::State& state) {
  const Keyframe kf = keyframe(static_cast<size_t>(state.range(0)));
  const auto encoding = static_cast<dds::KeyframeCloudEncoding>(state.range(1));
  for (auto _ : state) {
    auto v = dds::KeyframeView::create(kf, "odom", encoding);
    benchmark::DoNotOptimize(v);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(kf.cloud_body->size() * 24));
}

void BM_KeyframeDecode(benchmark::State& state) {
  const Keyframe kf = keyframe(static_cast<size_t>(state.range(0)));
  const auto encoding = static_cast<dds::KeyframeCloudEncoding>(state.range(1));
  auto v = dds::KeyframeView::create(kf, "odom", encoding);
  if (!v.ok()) {
    state.SkipWithError(v.error().message.c_str());
    return;
  }
  for (auto _ : state) {
    auto d = dds::from_dds((*v)->msg);
    if (!d.ok() || d->keyframe.cloud_body->size() != kf.cloud_body->size()) {
      state.SkipWithError("decode failed");
      return;
    }
    benchmark::DoNotOptimize(d);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(kf.cloud_body->size() * 24));
}

BENCHMARK(BM_KeyframeEncode)->ArgsProduct({{2, 8}, {0, 1}})->ArgNames({"MB", "compressed"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KeyframeDecode)->ArgsProduct({{2, 8}, {0, 1}})->ArgNames({"MB", "compressed"})->Unit(benchmark::kMillisecond);

}  // namespace
