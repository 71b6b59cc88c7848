#pragma once
// The recorder behind slict_record: one DDS reader per topic on the executor's thread, every sample's
// serialised bytes written as received into an MCAP file (profile ros2, ros2msg schemas, cdr messages),
// stamped with its receive time, like `ros2 bag record`.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "record_types.hpp"
#include "ros2_mcap.hpp"
#include "slict/dds/endpoint.hpp"
#include "slict/dds/executor.hpp"
#include "slict/dds/participant.hpp"

namespace slict::record {

class Recorder {
 public:
  /// Creates `out` (its schemas and channels, one per topic) and the readers; nothing is taken before start().
  static Result<std::unique_ptr<Recorder>> create(std::shared_ptr<dds::Participant> participant,
                                                  std::vector<TopicSpec> topics, const std::string& out);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  Status start();
  /// Stops the executor, takes what has arrived since, and finishes the file (summary, footer).
  Status stop();
  /// The first error writing the file (recording stops taking after it); ok while all is well.
  Status error() const;

  struct TopicCount {
    std::string name;
    uint64_t messages = 0;
  };
  /// Messages recorded per topic (read after stop()).
  std::vector<TopicCount> counts() const;

 private:
  struct Topic {
    TopicSpec spec;
    int channel = 0;
    dds::detail::Entity reader;
    uint64_t messages = 0;
  };
  Recorder() = default;
  void drain(Topic& t);
  void fail(const Status& s);

  // Destroyed bottom up: the executor (its thread, its read conditions) before the readers, the readers
  // before the file and the participant.
  std::shared_ptr<dds::Participant> participant_;
  std::unique_ptr<Ros2McapWriter> writer_;
  std::vector<std::unique_ptr<Topic>> topics_;
  std::unique_ptr<dds::Executor> executor_;
  std::vector<uint8_t> buffer_;
  mutable std::mutex error_mutex_;
  Status error_ = ok_status();
  bool stopped_ = false;
};

}  // namespace slict::record
