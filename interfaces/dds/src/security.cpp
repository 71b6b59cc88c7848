#include "slict/dds/security.hpp"

#include <filesystem>
#include <fstream>
#include <regex>

namespace slict::dds {

namespace fs = std::filesystem;

namespace {

bool valid_identity(const std::string& name) {
  if (name.empty() || name.size() > 64 || name[0] == '.') return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

/// The file's first 64 kB (these files are a few kB), or an error naming it.
Result<std::string> read_head(const fs::path& path, const std::string& what) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return make_error(ErrorCode::kNotFound, "DDS security: " + what + " '" + path.string() + "' is missing");
  }
  std::ifstream in(path, std::ios::binary);
  std::string text(64 * 1024, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) return make_error(ErrorCode::kIo, "DDS security: cannot read " + what + " '" + path.string() + "'");
  text.resize(static_cast<size_t>(in.gcount()));
  return text;
}

Result<std::string> checked(const fs::path& path, const std::string& what, const std::string& must_contain,
                            const std::string& expected) {
  SLICT_ASSIGN_OR_RETURN(auto text, read_head(path, what));
  if (text.find(must_contain) == std::string::npos) {
    return make_error(ErrorCode::kCorrupt,
                      "DDS security: " + what + " '" + path.string() + "' is not " + expected + " (no '" + must_contain + "')");
  }
  return path.string();
}

std::string xml_escaped(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '&') {
      out += "&amp;";
    } else if (c == '<') {
      out += "&lt;";
    } else if (c == '>') {
      out += "&gt;";
    } else {
      out += c;
    }
  }
  return out;
}

std::string uri(const std::string& path) { return xml_escaped("file://" + path); }

}  // namespace

Result<SecurityFiles> find_security_files(const SecurityOptions& options) {
  std::error_code ec;
  const fs::path dir = fs::absolute(options.dir, ec);
  if (ec || !fs::is_directory(dir, ec)) {
    return make_error(ErrorCode::kNotFound, "DDS security folder '" + options.dir +
                                                "' is not a folder (make one with: slict_security init " + options.dir + ")");
  }
  if (!valid_identity(options.identity)) {
    return make_error(ErrorCode::kInvalidArgument, "DDS security identity '" + options.identity +
                                                       "' is not a name (letters, digits, '_', '-', '.'; at most 64)");
  }
  const fs::path id = dir / "identities" / options.identity;
  if (!fs::is_directory(id, ec)) {
    return make_error(ErrorCode::kNotFound, "DDS security: no identity '" + options.identity + "' in '" + options.dir +
                                                "' (" + id.string() + " is missing; slict_security add-robot adds one)");
  }
  const std::string cert = "-----BEGIN CERTIFICATE-----", smime = "Content-Type: multipart/signed";
  SecurityFiles f;
  SLICT_ASSIGN_OR_RETURN(f.ca_cert, checked(dir / "ca" / "ca_cert.pem", "CA certificate", cert, "a PEM certificate"));
  SLICT_ASSIGN_OR_RETURN(f.governance, checked(dir / "governance.p7s", "signed governance", smime, "an S/MIME signed document"));
  SLICT_ASSIGN_OR_RETURN(f.cert, checked(id / "cert.pem", "identity certificate", cert, "a PEM certificate"));
  SLICT_ASSIGN_OR_RETURN(f.key, checked(id / "key.pem", "private key", "PRIVATE KEY-----", "a PEM private key"));
  SLICT_ASSIGN_OR_RETURN(f.permissions, checked(id / "permissions.p7s", "signed permissions", smime, "an S/MIME signed document"));
  return f;
}

std::string security_element(const SecurityFiles& f) {
  return "<Security><Authentication>"
         "<IdentityCA>" + uri(f.ca_cert) + "</IdentityCA>"
         "<IdentityCertificate>" + uri(f.cert) + "</IdentityCertificate>"
         "<PrivateKey>" + uri(f.key) + "</PrivateKey>"
         "</Authentication><AccessControl>"
         "<PermissionsCA>" + uri(f.ca_cert) + "</PermissionsCA>"
         "<Governance>" + uri(f.governance) + "</Governance>"
         "<Permissions>" + uri(f.permissions) + "</Permissions>"
         "</AccessControl></Security>";
}

Result<std::string> with_security(const std::string& config, const std::string& config_name,
                                  const SecurityOptions& options) {
  SLICT_ASSIGN_OR_RETURN(auto files, find_security_files(options));
  const size_t end = config.rfind("</Domain>");
  if (end == std::string::npos) {
    return make_error(ErrorCode::kInvalidArgument, "DDS configuration '" + config_name +
                                                       "' has no <Domain> element to put the security settings in");
  }
  if (std::regex_search(config, std::regex("<(DDS)?Security[\\s/>]"))) {
    return make_error(ErrorCode::kInvalidArgument, "DDS configuration '" + config_name +
                                                       "' has its own <Security> element: give it or --security, not both");
  }
  std::string out = config;
  out.insert(end, security_element(files));
  return out;
}

}  // namespace slict::dds
