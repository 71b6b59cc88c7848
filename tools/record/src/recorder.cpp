#include "recorder.hpp"

#include <chrono>

// The serialised form of a received sample (ddsi_serdata) and its accessors.
#include <dds/ddsi/ddsi_serdata.h>

namespace slict::record {
namespace {

Time receive_time() {
  return Time::from_ns(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

}  // namespace

Result<std::unique_ptr<Recorder>> Recorder::create(std::shared_ptr<dds::Participant> participant,
                                                    std::vector<TopicSpec> topics, const std::string& out) {
  if (topics.empty()) return make_error(ErrorCode::kInvalidArgument, "no topics to record");
  std::unique_ptr<Recorder> r(new Recorder());
  r->participant_ = participant;
  SLICT_ASSIGN_OR_RETURN(r->executor_, dds::Executor::create(participant));
  SLICT_ASSIGN_OR_RETURN(r->writer_, Ros2McapWriter::create(out));
  for (TopicSpec& spec : topics) {
    auto t = std::make_unique<Topic>();
    SLICT_ASSIGN_OR_RETURN(t->channel, r->writer_->add_topic(spec.name, spec.type->name));
    const std::string dds_topic = dds::ros_topic(spec.name);
    SLICT_ASSIGN_OR_RETURN(const dds_entity_t topic,
                           dds::detail::create_topic(*participant, spec.type->descriptor, dds_topic));
    dds_qos_t* qos = reader_qos(spec);
    const dds_entity_t reader = dds_create_reader(participant->handle(), topic, qos, nullptr);
    dds_delete_qos(qos);
    if (reader < 0) {
      return make_error(ErrorCode::kIo, "cannot create a DDS reader on '" + dds_topic + "': " +
                                            dds::retcode_string(reader));
    }
    t->reader = dds::detail::Entity(reader);
    t->spec = std::move(spec);
    Topic* raw = t.get();
    Recorder* self = r.get();
    SLICT_RETURN_IF_ERROR(r->executor_->add_reader(reader, [self, raw] { self->drain(*raw); }));
    r->topics_.push_back(std::move(t));
  }
  return r;
}

Recorder::~Recorder() {
  if (executor_) executor_->stop();
}

Status Recorder::start() { return executor_->start(); }

void Recorder::drain(Topic& t) {
  // The samples are taken in their serialised form (dds_takecdr), not as C structs: what is stored is the
  // CDR the writer sent, 4-byte encapsulation header and any end padding included, with nothing decoded
  // and re-encoded on the way (and no cost per field for multi-megabyte clouds). ddsi_serdata_size and
  // ddsi_serdata_to_ser (Cyclone 0.10.2's installed dds/ddsi/ddsi_serdata.h) give the size and the bytes
  // from the encapsulation header on. Cyclone checks every received sample against the type and brings a
  // big-endian sample to native order (header identifier included), so only such a sample's byte order
  // differs from the wire; it stays valid CDR of the same value.
  constexpr uint32_t kBatch = 16;
  for (;;) {
    struct ddsi_serdata* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    const dds_return_t n = dds_takecdr(t.reader.get(), samples, kBatch, infos, 0);
    if (n <= 0) return;
    const Time now = receive_time();
    for (int i = 0; i < n; ++i) {
      // Samples without data (a writer unregistering or disposing) are taken and dropped.
      if (infos[i].valid_data && error().ok()) {
        const uint32_t size = ddsi_serdata_size(samples[i]);
        buffer_.resize(size);
        ddsi_serdata_to_ser(samples[i], 0, size, buffer_.data());
        const Status s = writer_->write_cdr(t.channel, now, buffer_);
        if (s.ok()) {
          ++t.messages;
        } else {
          fail(s);
        }
      }
      ddsi_serdata_unref(samples[i]);
    }
    if (static_cast<uint32_t>(n) < kBatch) return;
  }
}

void Recorder::fail(const Status& s) {
  std::lock_guard<std::mutex> lock(error_mutex_);
  if (error_.ok()) error_ = s;
}

Status Recorder::error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return error_;
}

Status Recorder::stop() {
  if (stopped_) return error();
  stopped_ = true;
  executor_->stop();
  for (auto& t : topics_) drain(*t);  // what arrived after the executor's last turn
  const Status closed = writer_->close();
  if (!closed.ok()) fail(closed);
  return error();
}

std::vector<Recorder::TopicCount> Recorder::counts() const {
  std::vector<TopicCount> out;
  for (const auto& t : topics_) out.push_back({t->spec.name, t->messages});
  return out;
}

}  // namespace slict::record
