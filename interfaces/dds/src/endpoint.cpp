#include "slict/dds/endpoint.hpp"

#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

namespace slict::dds {

std::string ros_topic(const std::string& ros_name) {
  if (ros_name.empty()) return "rt/";
  return ros_name.front() == '/' ? "rt" + ros_name : "rt/" + ros_name;
}

namespace detail {

Result<dds_entity_t> create_topic(const Participant& p, const dds_topic_descriptor_t* desc,
                                  const std::string& dds_topic) {
  const dds_entity_t topic = dds_create_topic(p.handle(), desc, dds_topic.c_str(), nullptr, nullptr);
  if (topic < 0) {
    return make_error(ErrorCode::kInvalidArgument, "cannot create DDS topic '" + dds_topic + "' of type " +
                                                       desc->m_typename + ": " + retcode_string(topic));
  }
  return topic;
}

namespace {

Result<Entity> create_endpoint(const Participant& p, const dds_topic_descriptor_t* desc, const std::string& dds_topic,
                               QosProfile profile, bool writer) {
  SLICT_ASSIGN_OR_RETURN(const dds_entity_t topic, create_topic(p, desc, dds_topic));
  dds_qos_t* qos = make_qos(profile);
  const dds_entity_t e = writer ? dds_create_writer(p.handle(), topic, qos, nullptr)
                                : dds_create_reader(p.handle(), topic, qos, nullptr);
  dds_delete_qos(qos);
  if (e < 0) {
    return make_error(ErrorCode::kIo, std::string("cannot create a DDS ") + (writer ? "writer" : "reader") + " on '" +
                                          dds_topic + "' (" + to_string(profile) + "): " + retcode_string(e));
  }
  return Entity(e);
}

}  // namespace

Result<Entity> create_writer(const Participant& p, const dds_topic_descriptor_t* desc, const std::string& dds_topic,
                             QosProfile profile) {
  return create_endpoint(p, desc, dds_topic, profile, true);
}

Result<Entity> create_reader(const Participant& p, const dds_topic_descriptor_t* desc, const std::string& dds_topic,
                             QosProfile profile) {
  return create_endpoint(p, desc, dds_topic, profile, false);
}

Status write_sample(dds_entity_t writer, const void* sample, const std::string& topic) {
  const dds_return_t rc = dds_write(writer, sample);
  if (rc < 0) return make_error(ErrorCode::kIo, "DDS write on '" + topic + "' failed: " + retcode_string(rc));
  return ok_status();
}

uint32_t publication_matched(dds_entity_t writer) {
  dds_publication_matched_status_t s{};
  if (dds_get_publication_matched_status(writer, &s) < 0) return 0;
  return s.current_count;
}

uint32_t publication_matches_total(dds_entity_t writer) {
  dds_publication_matched_status_t s{};
  if (dds_get_publication_matched_status(writer, &s) < 0) return 0;
  return s.total_count;
}

uint32_t subscription_matched(dds_entity_t reader) {
  dds_subscription_matched_status_t s{};
  if (dds_get_subscription_matched_status(reader, &s) < 0) return 0;
  return s.current_count;
}

bool wait_matched(dds_entity_t entity, bool writer, uint32_t n, Duration timeout) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout.ns());
  for (;;) {
    const uint32_t m = writer ? publication_matched(entity) : subscription_matched(entity);
    if (m >= n) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::optional<dds_guid_t> publisher_participant(dds_entity_t reader, dds_instance_handle_t publication) {
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, publication);
  if (ep == nullptr) return std::nullopt;
  const dds_guid_t key = ep->participant_key;
  dds_builtintopic_free_endpoint(ep);
  return key;
}

bool has_reader_of(dds_entity_t writer, const dds_guid_t& participant) {
  std::vector<dds_instance_handle_t> handles(16);
  for (;;) {
    const dds_return_t n = dds_get_matched_subscriptions(writer, handles.data(), handles.size());
    if (n < 0) return false;
    if (static_cast<size_t>(n) <= handles.size()) {
      handles.resize(static_cast<size_t>(n));
      break;
    }
    handles.resize(static_cast<size_t>(n));  // more matched than room: the call says how many
  }
  for (const dds_instance_handle_t h : handles) {
    dds_builtintopic_endpoint_t* ep = dds_get_matched_subscription_data(writer, h);
    if (ep == nullptr) continue;
    const bool same = std::memcmp(ep->participant_key.v, participant.v, sizeof(participant.v)) == 0;
    dds_builtintopic_free_endpoint(ep);
    if (same) return true;
  }
  return false;
}

}  // namespace detail
}  // namespace slict::dds

#include "slict/dds/service.hpp"

namespace slict::dds {

std::string request_topic(const std::string& service) {
  return "rq" + (service.empty() || service.front() != '/' ? "/" + service : service) + "Request";
}
std::string reply_topic(const std::string& service) {
  return "rr" + (service.empty() || service.front() != '/' ? "/" + service : service) + "Reply";
}
int64_t next_request_sequence() {
  static std::atomic<int64_t> sequence{0};
  return ++sequence;
}

}  // namespace slict::dds
