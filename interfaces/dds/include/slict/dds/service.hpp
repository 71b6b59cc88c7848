#pragma once
// Request/reply in the ROS 2 service layout (notes/dds.md "Request/reply"): a service /slict/<name> is the
// topics rq/slict/<name>Request and rr/slict/<name>Reply. Every request and response type starts with the
// members `uint64 client_guid; int64 sequence_number;` (rmw_cyclonedds' 16-byte header): the client sets
// them (its request writer's instance handle, a per-process counter), the server copies them into the reply,
// and the client keeps only the reply carrying its own pair.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <optional>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "slict/dds/endpoint.hpp"
#include "slict/dds/executor.hpp"

namespace slict::dds {

/// "rq/slict/get_map_statsRequest" and "rr/slict/get_map_statsReply" for "/slict/get_map_stats".
std::string request_topic(const std::string& service);
std::string reply_topic(const std::string& service);
/// A process-wide increasing sequence number for requests.
int64_t next_request_sequence();

template <class Req, class Resp>
class ServiceServer {
 public:
  /// The handler answers one request by calling `reply` once with the response (its guid and sequence are
  /// filled in here), while the response's storage is alive.
  using Handler = std::function<void(const Req& request, const std::function<void(Resp&)>& reply)>;

  static Result<std::unique_ptr<ServiceServer>> create(const Participant& p, Executor& executor,
                                                       const std::string& service, Handler handler) {
    std::unique_ptr<ServiceServer> s(new ServiceServer());
    SLICT_ASSIGN_OR_RETURN(s->requests_, Reader<Req>::create(p, request_topic(service), QosProfile::kServices));
    SLICT_ASSIGN_OR_RETURN(s->replies_, Writer<Resp>::create(p, reply_topic(service), QosProfile::kServices));
    s->handler_ = std::move(handler);
    ServiceServer* self = s.get();
    SLICT_RETURN_IF_ERROR(executor.add_reader(s->requests_.handle(), [self] { self->serve(); }));
    return s;
  }
  /// Requests answered so far (any thread may ask while the executor serves).
  uint64_t served() const { return served_.load(std::memory_order_relaxed); }

 private:
  ServiceServer() = default;
  void serve() {
    requests_.take([this](const Req& request, const dds_sample_info_t& info) {
      await_reply_reader(info.publication_handle);
      handler_(request, [this, &request](Resp& response) {
        response.client_guid = request.client_guid;
        response.sequence_number = request.sequence_number;
        (void)replies_.write(response);  // a client that left gets nothing; the server goes on
      });
      ++served_;
    });
  }
  /// Discovery is per endpoint: the client may see this server's reply writer (its wait_for_service) and send
  /// before the writer has matched the client's reply reader, and a reply written then reaches no one. So a
  /// request waits (at most kReplyReaderWait) for a reply reader of the requester's participant. A participant
  /// that never showed one within that is not waited for again (a client that does not read replies costs the
  /// server one wait, not one per request).
  void await_reply_reader(dds_instance_handle_t publication) {
    const std::optional<dds_guid_t> who = detail::publisher_participant(requests_.handle(), publication);
    if (!who) return;
    const auto same = [&](const dds_guid_t& g) { return std::memcmp(g.v, who->v, sizeof(g.v)) == 0; };
    if (std::any_of(not_waited_for_.begin(), not_waited_for_.end(), same)) return;
    const auto deadline = std::chrono::steady_clock::now() + kReplyReaderWait;
    while (!detail::has_reader_of(replies_.handle(), *who)) {
      if (std::chrono::steady_clock::now() >= deadline) {
        if (not_waited_for_.size() >= 64) not_waited_for_.erase(not_waited_for_.begin());
        not_waited_for_.push_back(*who);
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  static constexpr std::chrono::seconds kReplyReaderWait{2};

  Reader<Req> requests_;
  Writer<Resp> replies_;
  Handler handler_;
  std::atomic<uint64_t> served_{0};  // written on the executor's thread, read by any
  std::vector<dds_guid_t> not_waited_for_;
};

template <class Req, class Resp>
class ServiceClient {
 public:
  static Result<std::unique_ptr<ServiceClient>> create(const Participant& p, const std::string& service) {
    std::unique_ptr<ServiceClient> c(new ServiceClient());
    c->service_ = service;
    SLICT_ASSIGN_OR_RETURN(c->requests_, Writer<Req>::create(p, request_topic(service), QosProfile::kServices));
    SLICT_ASSIGN_OR_RETURN(c->replies_, Reader<Resp>::create(p, reply_topic(service), QosProfile::kServices));
    dds_instance_handle_t guid = 0;
    dds_get_instance_handle(c->requests_.handle(), &guid);
    c->guid_ = guid;
    return c;
  }
  /// True once a server's request reader and reply writer are both matched (bounded by `timeout`).
  bool wait_for_service(Duration timeout) const {
    const auto t0 = std::chrono::steady_clock::now();
    if (!requests_.wait_for_readers(1, timeout)) return false;
    const auto spent = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0);
    return replies_.wait_for_writers(1, Duration::nanoseconds(std::max<int64_t>(timeout.ns() - spent.count(), 0)));
  }
  /// Sends `request` and waits at most `timeout` for its reply, then calls on_reply(const Resp&) while the
  /// reply is loaned. Errors: the write failed, or no reply in time (naming the service).
  template <class F>
  Status call(Req request, F&& on_reply, Duration timeout) {
    request.client_guid = guid_;
    request.sequence_number = next_request_sequence();
    SLICT_RETURN_IF_ERROR(requests_.write(request));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout.ns());
    bool got = false;
    while (!got) {
      replies_.take([&](const Resp& r) {
        if (got || r.client_guid != guid_ || r.sequence_number != request.sequence_number) return;
        on_reply(r);
        got = true;
      });
      if (got) break;
      if (std::chrono::steady_clock::now() >= deadline) {
        return make_error(ErrorCode::kFailed, "service '" + service_ + "': no reply within " +
                                                  std::to_string(timeout.seconds()) + " s");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return ok_status();
  }

 private:
  ServiceClient() = default;
  std::string service_;
  Writer<Req> requests_;
  Reader<Resp> replies_;
  uint64_t guid_ = 0;
};

}  // namespace slict::dds
