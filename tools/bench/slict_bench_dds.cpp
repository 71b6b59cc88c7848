// slict_bench_dds: keyframe delivery over DDS on loopback, slict's path against raw Cyclone with the same
// payload and QoS (reliable, keep all). A writer process and a reader process (fork), one participant each.
//   slict: the writer encodes a Keyframe (KeyframeView, the plain layout) and writes it; the reader takes it
//          and decodes it back into a Keyframe (dds::from_dds: checks, PointCloud2 decoding, a PointCloud).
//   raw:   the writer writes a prebuilt PointCloud2 of the same bytes; the reader takes it (a loan, untouched).
// Latency: one sample every --period ms, send (before encoding) to receive (after decoding), steady clock shared
//          by both processes: p50, p99. The writer waits for the reader's acknowledgement of each sample before
//          the next, so a sample never queues behind the previous one.
// Throughput: --burst samples written back to back, first write to last receive.
// Encode / decode: median time of the slict path's KeyframeView::create and dds::from_dds per sample.
#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "slict/cli/cli.hpp"
#include "slict/dds/convert.hpp"
#include "slict/dds/endpoint.hpp"
#include "slict/dds/keyframe_codec.hpp"

namespace {

using namespace slict;
using Clock = std::chrono::steady_clock;

int64_t now_ns() { return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count(); }

Keyframe make_keyframe(size_t points) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-50.f, 50.f);
  auto cloud = std::make_shared<PointCloud>();
  cloud->stamp = Time::from_ns(1);
  for (size_t i = 0; i < points; ++i) cloud->points.push_back(Point{u(rng), u(rng), u(rng) / 10, 1.f, int32_t(i), 3, 0});
  Keyframe kf;
  kf.stamp = Time::from_ns(1);
  kf.cloud_body = cloud;
  return kf;
}

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "slict_bench_dds: %s\n", what.c_str());
  std::exit(1);
}

/// The q-quantile of `v` (nearest rank); 0 when empty.
int64_t quantile(std::vector<int64_t> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

std::shared_ptr<dds::Participant> participant(uint32_t domain, const char* name) {
  dds::ParticipantOptions o;
  o.domain = domain;
  o.name = name;
  auto p = dds::Participant::create(o);
  if (!p.ok()) {
    std::fprintf(stderr, "slict_bench_dds: %s\n", p.error().message.c_str());
    std::exit(1);
  }
  return *p;
}

constexpr size_t kRecord = 3;  // per sample: sent, received (ns, steady clock), decode time (ns)

/// The reader process: takes `expected` samples, writes a record of each into `fd`.
int reader(uint32_t domain, bool slict_path, size_t expected, int fd) {
  auto p = participant(domain, "bench_reader");
  const char* topic = slict_path ? "rt/bench/keyframes" : "rt/bench/raw";
  std::vector<int64_t> lat;  // records of kRecord
  auto wait_take = [&](auto& r, auto&& on) {
    const dds_entity_t ws = dds_create_waitset(p->handle());
    const dds_entity_t rc = dds_create_readcondition(r.handle(), DDS_ANY_STATE);
    dds_waitset_attach(ws, rc, 0);
    const auto deadline = Clock::now() + std::chrono::seconds(120);
    while (lat.size() < kRecord * expected && Clock::now() < deadline) {
      dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
      r.take(on);
    }
  };
  if (slict_path) {
    auto r = dds::Reader<dds::KeyframeDds>::create(*p, topic, dds::QosProfile::kKeyframes);
    if (!r.ok()) return 1;
    wait_take(*r, [&](const dds::KeyframeDds& m) {
      const int64_t t0 = now_ns();
      auto k = dds::from_dds(m);
      const int64_t t = now_ns();
      if (k.ok()) lat.insert(lat.end(), {static_cast<int64_t>(m.keyframe_id), t, t - t0});
    });
  } else {
    auto r = dds::Reader<dds::PointCloud2Dds>::create(*p, topic, dds::QosProfile::kKeyframes);
    if (!r.ok()) return 1;
    wait_take(*r, [&](const dds::PointCloud2Dds& m) {
      lat.insert(lat.end(), {int64_t{m.header.stamp.sec} * 1000000000 + m.header.stamp.nanosec, now_ns(), 0});
    });
  }
  const ssize_t n = write(fd, lat.data(), lat.size() * sizeof(int64_t));
  (void)n;
  return lat.size() == kRecord * expected ? 0 : 2;
}

struct BenchResult {
  double p50_ms = 0, p99_ms = 0, burst_s = 0, mb_per_s = 0, encode_ms = 0, decode_ms = 0;
};

BenchResult run(uint32_t domain, bool slict_path, size_t points, size_t count, double period_ms, size_t burst) {
  int fds[2];
  if (pipe(fds) != 0) std::exit(1);
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    _exit(reader(domain, slict_path, count + burst, fds[1]));
  }
  close(fds[1]);
  auto p = participant(domain, "bench_writer");
  const Keyframe kf = make_keyframe(points);
  auto plain = dds::KeyframeView::create(kf, "odom");
  msgs::PointCloud2Msg raw_msg = (*plain)->cloud;
  const char* topic = slict_path ? "rt/bench/keyframes" : "rt/bench/raw";
  // One writer, of the path's type (a second type on the same topic name would be a different topic).
  std::optional<dds::Writer<dds::KeyframeDds>> kw;
  std::optional<dds::Writer<dds::PointCloud2Dds>> rw;
  dds_entity_t handle = 0;
  bool matched = false;
  if (slict_path) {
    auto w = dds::Writer<dds::KeyframeDds>::create(*p, topic, dds::QosProfile::kKeyframes);
    if (!w.ok()) fail(w.error().message);
    kw.emplace(std::move(*w));
    handle = kw->handle();
    matched = kw->wait_for_readers(1, Duration::seconds(30));
  } else {
    auto w = dds::Writer<dds::PointCloud2Dds>::create(*p, topic, dds::QosProfile::kKeyframes);
    if (!w.ok()) fail(w.error().message);
    rw.emplace(std::move(*w));
    handle = rw->handle();
    matched = rw->wait_for_readers(1, Duration::seconds(30));
  }
  if (!matched) fail("no reader matched within 30 s");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::vector<int64_t> encode_ns;
  auto send = [&]() {
    const int64_t t = now_ns();
    if (slict_path) {
      Keyframe k = kf;
      k.id = static_cast<uint64_t>(t);  // the send time travels in the id
      auto view = dds::KeyframeView::create(k, "odom");
      if (!view.ok()) fail(view.error().message);
      encode_ns.push_back(now_ns() - t);
      while (!kw->write((*view)->msg).ok()) {
      }
    } else {
      raw_msg.header.stamp = Time::from_ns(t);
      const dds::PointCloud2View view(raw_msg);
      while (!rw->write(view.msg()).ok()) {
      }
    }
  };
  for (size_t i = 0; i < count; ++i) {
    send();
    if (dds_wait_for_acks(handle, DDS_SECS(30)) != DDS_RETCODE_OK) fail("a latency sample was not acknowledged within 30 s");
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(period_ms * 1000)));
  }
  for (size_t i = 0; i < burst; ++i) send();
  std::vector<int64_t> records(kRecord * (count + burst));
  size_t got = 0;
  const size_t want = records.size() * sizeof(int64_t);
  while (got < want) {
    const ssize_t n = read(fds[0], reinterpret_cast<char*>(records.data()) + got, want - got);
    if (n <= 0) break;
    got += static_cast<size_t>(n);
  }
  int status = 0;
  waitpid(child, &status, 0);
  if (got != want) {
    std::fprintf(stderr, "slict_bench_dds: the reader got %zu of %zu samples\n", got / (kRecord * sizeof(int64_t)),
                 count + burst);
    std::exit(1);
  }
  BenchResult r;
  std::vector<int64_t> single, decode_ns;
  for (size_t i = 0; i < count; ++i) single.push_back(records[kRecord * i + 1] - records[kRecord * i]);
  for (size_t i = 0; i < count + burst; ++i) decode_ns.push_back(records[kRecord * i + 2]);
  r.p50_ms = static_cast<double>(quantile(single, 0.5)) / 1e6;
  r.p99_ms = static_cast<double>(quantile(single, 0.99)) / 1e6;
  r.encode_ms = static_cast<double>(quantile(encode_ns, 0.5)) / 1e6;
  r.decode_ms = static_cast<double>(quantile(decode_ns, 0.5)) / 1e6;
  if (burst > 0) {
    int64_t first_sent = records[kRecord * count], last_received = 0;
    for (size_t i = count; i < count + burst; ++i) {
      first_sent = std::min(first_sent, records[kRecord * i]);
      last_received = std::max(last_received, records[kRecord * i + 1]);
    }
    r.burst_s = static_cast<double>(last_received - first_sent) / 1e9;
    r.mb_per_s = static_cast<double>(burst * points * 24) / 1e6 / r.burst_s;
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"slict_bench_dds: keyframe latency and throughput over DDS, slict against raw Cyclone", "slict_bench_dds"};
  slict::cli::configure(app);
  std::vector<double> sizes{2, 8};
  size_t count = 100, burst = 50;
  double period_ms = 50;
  uint32_t domain = 190;
  app.add_option("--size-mb", sizes, "cloud sizes in MB")->delimiter(',');
  app.add_option("--count", count, "latency samples");
  app.add_option("--period", period_ms, "ms between latency samples");
  app.add_option("--burst", burst, "samples of the throughput burst");
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  std::string allocator = "nodes";
  app.add_option("--allocator", allocator,
                 "nodes: keep freed buffers for reuse as the component executables do (both paths); glibc: its defaults")
      ->check(CLI::IsMember({"nodes", "glibc"}));
  if (const auto rc = slict::cli::parse(app, argc, argv)) return *rc;
  if (allocator == "nodes") {  // tools/nodes keep_freed_memory()
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
  }
  std::printf("allocator: %s\n", allocator.c_str());
  std::printf("| payload | path | latency p50 (ms) | latency p99 (ms) | burst of %zu (s) | throughput (MB/s) | encode p50 (ms) | decode p50 (ms) |\n", burst);
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|\n");
  for (double mb : sizes) {
    const size_t points = static_cast<size_t>(mb * 1e6 / 24);
    for (bool slict_path : {false, true}) {
      const BenchResult r = run(domain, slict_path, points, count, period_ms, burst);
      std::printf("| %.0f MB | %s | %.2f | %.2f | %.3f | %.0f | %.2f | %.2f |\n", mb, slict_path ? "slict" : "raw", r.p50_ms,
                  r.p99_ms, r.burst_s, r.mb_per_s, r.encode_ms, r.decode_ms);
      std::fflush(stdout);
    }
  }
  return 0;
}
