#pragma once
// DDS Security for a participant: the files of a security folder made by `slict_security init DIR`
// (tools/security) and the Cyclone XML <Security> element that names them. Cyclone's authentication, access
// control and crypto plugins (Debian's libddsc ships them) then authenticate every peer by a certificate of
// the folder's CA, check the signed governance and permissions, and encrypt what the governance says.
//
// The folder:
//   ca/ca_cert.pem                        the CA: identity CA and permissions CA at once
//   governance.p7s                        governance.xml signed by the CA (S/MIME)
//   identities/<name>/cert.pem, key.pem   the identity's certificate (signed by the CA) and private key
//   identities/<name>/permissions.p7s     its permissions.xml signed by the CA
#include <string>

#include "slict/interfaces/status.hpp"

namespace slict::dds {

struct SecurityOptions {
  std::string dir;       // a folder made by slict_security init; empty: no security
  std::string identity;  // a folder under DIR/identities (letters, digits, '_', '-', '.')

  bool enabled() const { return !dir.empty(); }
};

/// The absolute paths of one identity's files.
struct SecurityFiles {
  std::string ca_cert, governance, cert, key, permissions;
};

/// Finds the identity's files in the folder and checks that each is there and looks like what it should be
/// (a PEM certificate, a PEM private key, an S/MIME signed document); errors name the file.
Result<SecurityFiles> find_security_files(const SecurityOptions& options);

/// The <Security> element (Cyclone 0.10 configuration) naming the files as file:// URIs.
std::string security_element(const SecurityFiles& files);

/// `config` (a Cyclone XML configuration) with the identity's <Security> element put at the end of its
/// (last) <Domain> element; `config_name` names the configuration in errors.
Result<std::string> with_security(const std::string& config, const std::string& config_name,
                                  const SecurityOptions& options);

}  // namespace slict::dds
