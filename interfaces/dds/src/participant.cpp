#include "slict/dds/participant.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace slict::dds {

const std::string& loopback_config() {
  static const std::string xml =
      "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain Id=\"any\">"
      "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
      "<AllowMulticast>false</AllowMulticast><MaxMessageSize>65500B</MaxMessageSize></General>"
      "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>"
      "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
      "</Domain></CycloneDDS>";
  return xml;
}

std::string retcode_string(dds_return_t rc) {
  return "DDS error " + std::to_string(rc) + " (" + dds_strretcode(rc) + ")";
}

namespace {

Result<std::string> read_config(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return make_error(ErrorCode::kNotFound, "DDS configuration '" + path + "' is not a readable file");
  }
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  if (!in && !in.eof()) return make_error(ErrorCode::kIo, "cannot read DDS configuration '" + path + "'");
  const std::string text = ss.str();
  if (text.find("<CycloneDDS") == std::string::npos) {
    return make_error(ErrorCode::kInvalidArgument,
                      "DDS configuration '" + path + "' has no <CycloneDDS> element (is it a Cyclone DDS XML file?)");
  }
  return text;
}

std::string security_note(const SecurityOptions& s) {
  return s.enabled() ? " secured as identity '" + s.identity + "' of '" + s.dir + "'" : std::string();
}

std::string refused_note() {
  return " (the security plugins refused the identity's files: a certificate or signature not of the folder's CA, "
         "a key not matching its certificate, or an expired certificate; Cyclone logs which on stderr)";
}

}  // namespace

Result<std::shared_ptr<Participant>> Participant::create(const ParticipantOptions& options) {
  if (options.domain > 232) {
    return make_error(ErrorCode::kInvalidArgument,
                      "DDS domain id " + std::to_string(options.domain) + " is out of range [0, 232]");
  }
  std::string config = loopback_config();
  if (!options.config_file.empty()) {
    SLICT_ASSIGN_OR_RETURN(config, read_config(options.config_file));
  }
  const std::string config_name = options.config_file.empty() ? std::string("built-in loopback") : options.config_file;
  if (!options.security.enabled() && !options.security.identity.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "DDS security: --identity " + options.security.identity +
                                                       " needs --security DIR (the folder of slict_security init)");
  }
  if (options.security.enabled()) {
    SLICT_ASSIGN_OR_RETURN(config, with_security(config, config_name, options.security));
  }
  const dds_entity_t domain = dds_create_domain(options.domain, config.c_str());
  if (domain < 0 && domain != DDS_RETCODE_PRECONDITION_NOT_MET) {
    return make_error(ErrorCode::kInvalidArgument,
                      "cannot create DDS domain " + std::to_string(options.domain) + " with configuration '" +
                          config_name + "'" + security_note(options.security) + ": " + retcode_string(domain) +
                          " (Cyclone logs the offending element on stderr)");
  }
  if (domain == DDS_RETCODE_PRECONDITION_NOT_MET && options.security.enabled()) {
    // The domain exists in this process with the configuration it was made with: this participant would
    // not be secured by the files it names.
    return make_error(ErrorCode::kInvalidArgument, "DDS domain " + std::to_string(options.domain) +
                                                       " already exists in this process: a participant" +
                                                       security_note(options.security) + " needs a process of its own");
  }
  dds_qos_t* qos = dds_create_qos();
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, options.lease.ns());
  dds_qset_entity_name(qos, options.name.c_str());
  const dds_entity_t participant = dds_create_participant(options.domain, qos, nullptr);
  dds_delete_qos(qos);
  if (participant < 0) {
    if (domain > 0) dds_delete(domain);
    return make_error(ErrorCode::kIo, "cannot create a DDS participant on domain " + std::to_string(options.domain) +
                                          security_note(options.security) + ": " + retcode_string(participant) +
                                          (options.security.enabled() ? refused_note() : std::string()));
  }
  return std::shared_ptr<Participant>(new Participant(options, domain > 0 ? domain : 0, participant));
}

Participant::~Participant() {
  dds_delete(participant_);
  if (domain_ > 0) dds_delete(domain_);
}

}  // namespace slict::dds
