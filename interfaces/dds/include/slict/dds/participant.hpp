#pragma once
// One DDS domain participant per process (ARCHITECTURE.md), from a domain id and a Cyclone XML
// configuration. With no configuration file the built-in loopback configuration is used (the text of
// config/dds/loopback.xml: interface lo, no multicast, peer 127.0.0.1), so that nothing leaves the machine
// unless a configuration says so. With `security` set, the identity's <Security> element (security.hpp) is
// put into that configuration: the participant then talks only to peers authenticated by the same CA.
// Cyclone keeps one configuration per domain id and process: every participant of a process on one domain
// shares the first one's configuration, secured or not.
#include <cstdint>
#include <memory>
#include <string>

#include <dds/dds.h>

#include "slict/dds/security.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"

namespace slict::dds {

struct ParticipantOptions {
  uint32_t domain = 0;            // 0..232 (Cyclone's port mapping)
  std::string config_file;        // a Cyclone XML file; empty: the built-in loopback configuration
  std::string name = "slict";     // the participant's name, for logs
  /// How long peers keep this participant after hearing last from it: a killed process is dropped by the
  /// others (its readers stop counting for reliable writers) after this long.
  Duration lease = Duration::seconds(3);
  SecurityOptions security;       // empty dir: no DDS Security
};

/// The built-in default configuration (the content of config/dds/loopback.xml).
const std::string& loopback_config();

class Participant {
 public:
  /// Creates the domain with the configuration and a participant on it. Errors name the domain and file.
  static Result<std::shared_ptr<Participant>> create(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t handle() const { return participant_; }
  const ParticipantOptions& options() const { return options_; }

 private:
  Participant(ParticipantOptions options, dds_entity_t domain, dds_entity_t participant)
      : options_(std::move(options)), domain_(domain), participant_(participant) {}
  ParticipantOptions options_;
  dds_entity_t domain_ = 0;
  dds_entity_t participant_ = 0;
};

/// "DDS error -3 (BAD_PARAMETER)"
std::string retcode_string(dds_return_t rc);

}  // namespace slict::dds
