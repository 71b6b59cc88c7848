#pragma once
// Typed writers and readers of slict_idl types on one participant. A Writer serialises on write(); a
// Reader hands out samples while they are loaned from Cyclone (copy what you keep). Both are movable and
// delete their DDS entities when destroyed.
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

#include <dds/dds.h>

#include "slict/dds/participant.hpp"
#include "slict/dds/qos.hpp"
#include "slict/dds/types.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"

namespace slict::dds {

namespace detail {

/// A DDS entity deleted on destruction (the topic belongs to the participant and lives with it).
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t e) : e_(e) {}
  Entity(Entity&& o) noexcept : e_(std::exchange(o.e_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      reset();
      e_ = std::exchange(o.e_, 0);
    }
    return *this;
  }
  ~Entity() { reset(); }
  dds_entity_t get() const { return e_; }
  void reset() {
    if (e_ > 0) dds_delete(e_);
    e_ = 0;
  }

 private:
  dds_entity_t e_ = 0;
};

Result<dds_entity_t> create_topic(const Participant& p, const dds_topic_descriptor_t* desc,
                                  const std::string& dds_topic);
Result<Entity> create_writer(const Participant& p, const dds_topic_descriptor_t* desc, const std::string& dds_topic,
                             QosProfile profile);
Result<Entity> create_reader(const Participant& p, const dds_topic_descriptor_t* desc, const std::string& dds_topic,
                             QosProfile profile);
Status write_sample(dds_entity_t writer, const void* sample, const std::string& topic);
uint32_t publication_matched(dds_entity_t writer);
/// Every reader `writer` ever matched (a reader that left and came back counts again).
uint32_t publication_matches_total(dds_entity_t writer);
uint32_t subscription_matched(dds_entity_t reader);
/// Waits (polling every 10 ms, at most `timeout`) until `matched()` >= n.
bool wait_matched(dds_entity_t entity, bool writer, uint32_t n, Duration timeout);
/// The participant GUID of `publication`, a writer matched with `reader`; nullopt if it is not (or no longer).
std::optional<dds_guid_t> publisher_participant(dds_entity_t reader, dds_instance_handle_t publication);
/// `writer` has a matched reader of `participant`.
bool has_reader_of(dds_entity_t writer, const dds_guid_t& participant);

}  // namespace detail

template <class T>
class Writer {
 public:
  Writer() = default;
  /// `dds_topic` is the DDS topic name (ros_topic("/slict/keyframes") for ROS 2 names).
  static Result<Writer> create(const Participant& p, const std::string& dds_topic, QosProfile profile) {
    SLICT_ASSIGN_OR_RETURN(auto w, detail::create_writer(p, TypeSupport<T>::descriptor(), dds_topic, profile));
    Writer out;
    out.writer_ = std::move(w);
    out.topic_ = dds_topic;
    return out;
  }
  /// Serialises and sends. A reliable writer that finds no room within the profile's blocking time returns
  /// an error (nothing was sent; the caller may retry).
  Status write(const T& sample) const { return detail::write_sample(writer_.get(), &sample, topic_); }
  uint32_t matched() const { return detail::publication_matched(writer_.get()); }
  uint32_t matches_total() const { return detail::publication_matches_total(writer_.get()); }
  bool wait_for_readers(uint32_t n, Duration timeout) const {
    return detail::wait_matched(writer_.get(), true, n, timeout);
  }
  dds_entity_t handle() const { return writer_.get(); }
  const std::string& topic() const { return topic_; }

 private:
  detail::Entity writer_;
  std::string topic_;
};

template <class T>
class Reader {
 public:
  Reader() = default;
  static Result<Reader> create(const Participant& p, const std::string& dds_topic, QosProfile profile) {
    SLICT_ASSIGN_OR_RETURN(auto r, detail::create_reader(p, TypeSupport<T>::descriptor(), dds_topic, profile));
    Reader out;
    out.reader_ = std::move(r);
    out.topic_ = dds_topic;
    return out;
  }
  /// Takes the samples available now (at most `max`), in arrival order, and calls f(const T&) on each valid
  /// one while it is loaned (or f(const T&, const dds_sample_info_t&), for who sent it). Returns how many were
  /// taken. A handler that takes a few at a time lets its executor stop promptly however long the backlog (the
  /// rest trigger the handler again).
  template <class F>
  size_t take(F&& f, size_t max = SIZE_MAX) const {
    constexpr size_t kBatch = 16;
    size_t taken = 0;
    while (taken < max) {
      void* samples[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const size_t want = std::min(kBatch, max - taken);
      const dds_return_t n = dds_take(reader_.get(), samples, infos, want, static_cast<uint32_t>(want));
      if (n <= 0) break;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        if constexpr (std::is_invocable_v<F&, const T&, const dds_sample_info_t&>) {
          f(*static_cast<const T*>(samples[i]), infos[i]);
        } else {
          f(*static_cast<const T*>(samples[i]));
        }
      }
      dds_return_loan(reader_.get(), samples, n);
      taken += static_cast<size_t>(n);
      if (static_cast<size_t>(n) < want) break;
    }
    return taken;
  }
  uint32_t matched() const { return detail::subscription_matched(reader_.get()); }
  bool wait_for_writers(uint32_t n, Duration timeout) const {
    return detail::wait_matched(reader_.get(), false, n, timeout);
  }
  dds_entity_t handle() const { return reader_.get(); }
  const std::string& topic() const { return topic_; }

 private:
  detail::Entity reader_;
  std::string topic_;
};

}  // namespace slict::dds
