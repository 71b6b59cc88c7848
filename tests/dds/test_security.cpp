// DDS Security: slict_security's files (checked with openssl), clear errors for a missing or broken security
// folder, a participant's <Security> element, and a secured slict_play -> slict_odometry -> slict_map_server
// (+ slict_loop_server, slict_record) run on loopback that works, shuts out a participant without credentials
// and one with another CA's certificate (each a security_probe process), and whose loopback capture holds
// neither the played clouds' marker nor keyframe cloud bytes, which the same run unsecured does show.
// Bounded waits; Child kills what is left.
#include <unistd.h>

#include "node_fixture.hpp"

namespace slict::test {
namespace {

const std::string kTool = std::string(SLICT_SOURCE_DIR) + "/tools/security/slict_security";
/// In the played clouds' header.frame_id (the simulated lidar's frame name).
const std::string kMarker = "SLICTMARK_c4e19a07";

struct Shell {
  int rc = -1;
  std::string out;  // stdout and stderr
};

Shell sh(const std::string& cmd) {
  Shell r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void init_security(const fs::path& dir, const std::string& extra = "") {
  const Shell r = sh(kTool + " init " + dir.string() + " --config " + config_path("sim.yaml") + " " + extra);
  ASSERT_EQ(r.rc, 0) << r.out;
}

TEST(SecurityTool, InitAndAddRobotMakeFilesThatOpensslVerifies) {
  const fs::path dir = tmp_dir("security_tool") / "sec";
  init_security(dir, "--robots 2 --domain-range 44-47");
  const Shell added = sh(kTool + " add-robot " + dir.string() + " robot7");
  ASSERT_EQ(added.rc, 0) << added.out;
  const std::string ca = (dir / "ca" / "ca_cert.pem").string();
  const Shell gov = sh("openssl smime -verify -in " + (dir / "governance.p7s").string() + " -CAfile " + ca + " -out /dev/null");
  EXPECT_EQ(gov.rc, 0) << gov.out;
  const std::string governance = read_file(dir / "governance.xml");
  EXPECT_NE(governance.find("<min>44</min><max>47</max>"), std::string::npos) << governance;
  EXPECT_NE(governance.find("<allow_unauthenticated_participants>false"), std::string::npos);
  EXPECT_NE(governance.find("<data_protection_kind>ENCRYPT"), std::string::npos);
  for (const std::string name : {"odometry_robot0", "odometry_robot1", "odometry_robot7", "map_server", "loop_server",
                                 "slict_container", "slict_play", "slict_record", "slict_map_client"}) {
    const fs::path id = dir / "identities" / name;
    const Shell cert = sh("openssl verify -CAfile " + ca + " " + (id / "cert.pem").string());
    EXPECT_EQ(cert.rc, 0) << name << ": " << cert.out;
    const Shell subject = sh("openssl x509 -noout -subject -nameopt RFC2253 -in " + (id / "cert.pem").string());
    EXPECT_NE(subject.out.find("CN=" + name + ",O=slict"), std::string::npos) << subject.out;
    const Shell key = sh("openssl pkey -noout -in " + (id / "key.pem").string());
    EXPECT_EQ(key.rc, 0) << name << ": " << key.out;
    const Shell perm = sh("openssl smime -verify -in " + (id / "permissions.p7s").string() + " -CAfile " + ca + " -out /dev/null");
    EXPECT_EQ(perm.rc, 0) << name << ": " << perm.out;
    const std::string xml = read_file(id / "permissions.xml");
    EXPECT_NE(xml.find("<subject_name>CN=" + name + ",O=slict</subject_name>"), std::string::npos) << xml;
    for (const std::string topic : {"rt/slict/*", "rq/slict/*", "rr/slict/*", "rt/tf", "rt/lidar0/points", "rt/imu/data"}) {
      EXPECT_NE(xml.find("<topic>" + topic + "</topic>"), std::string::npos) << name << " lacks " << topic;
    }
    EXPECT_NE(xml.find("<default>DENY</default>"), std::string::npos);
  }
}

TEST(SecurityTool, BadInputsAreClearErrors) {
  const fs::path base = tmp_dir("security_tool_bad");
  const fs::path dir = base / "sec";
  init_security(dir, "--robots 0");
  const std::string ca_before = read_file(dir / "ca" / "ca_cert.pem");
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"init " + dir.string(), "exists and is not empty"},
      {"init " + (base / "b").string() + " --robots many", "--robots 'many'"},
      {"init " + (base / "b").string() + " --domain-range 9-3", "--domain-range '9-3'"},
      {"init " + (base / "b").string() + " --domain-range 0-231", "need 0 <= A <= B <= 230"},
      {"init " + (base / "b").string() + " --sensor-topics imu", "sensor topic 'imu'"},
      {"init " + (base / "b").string() + " --config " + (base / "none.yaml").string(), "none.yaml: not a readable file"},
      {"init " + (base / "b").string() + " --colour red", "unknown option '--colour'"},
      {"add-robot " + dir.string() + " 'robot 1'", "bad name 'robot 1'"},
      {"add-robot " + dir.string() + " ../x", "bad name '../x'"},
      {"add-robot " + (base / "b").string() + " robot1", "is not a folder made by slict_security init"},
      {"rotate " + dir.string(), "unknown command 'rotate'"},
  };
  for (const Case& c : cases) {
    const Shell r = sh(kTool + " " + c.args);
    EXPECT_NE(r.rc, 0) << c.args;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << " -> " << r.out;
  }
  EXPECT_FALSE(fs::exists(base / "b")) << "a failed init left a folder";
  fs::create_directories(base / "c" / "ca");
  for (const std::string f : {"ca/ca_cert.pem", "ca/ca_key.pem", "governance.p7s"}) {
    fs::copy_file(dir / f, base / "c" / f);
  }
  std::ofstream(base / "c" / "slict_security.conf") << "domain_min=0\ndomain_max=230\ntopics=rt/slict/*\n";
  const Shell no_days = sh(kTool + " add-robot " + (base / "c").string() + " robot1");
  EXPECT_NE(no_days.rc, 0);
  EXPECT_NE(no_days.out.find("slict_security.conf has no 'days=' line"), std::string::npos) << no_days.out;
  ASSERT_EQ(sh(kTool + " add-robot " + dir.string() + " robot1").rc, 0);
  const Shell twice = sh(kTool + " add-robot " + dir.string() + " robot1");
  EXPECT_NE(twice.rc, 0);
  EXPECT_NE(twice.out.find("identity 'odometry_robot1' exists already"), std::string::npos) << twice.out;
  EXPECT_EQ(read_file(dir / "ca" / "ca_cert.pem"), ca_before) << "a refused init changed the CA";
  const Shell forced = sh(kTool + " init " + dir.string() + " --force --config " + config_path("sim.yaml"));
  EXPECT_EQ(forced.rc, 0) << forced.out;
  EXPECT_NE(read_file(dir / "ca" / "ca_cert.pem"), ca_before) << "--force kept the old CA";
  EXPECT_FALSE(fs::exists(dir / "identities" / "odometry_robot1")) << "--force kept an identity of the old CA";
}

/// Starts slict_map_server with `security_args`; it must fail within a bound with `message` in its output.
void expect_refused(const fs::path& dir, const std::string& tag, const std::vector<std::string>& security_args,
                    const std::string& message) {
  constexpr uint32_t kDomain = slict::test::test_domain(45);
  std::vector<std::string> argv = node_argv(SLICT_MAP_SERVER_BIN, kDomain, {});
  argv.insert(argv.end(), security_args.begin(), security_args.end());
  Child c(argv, (dir / (tag + ".log")).string());
  const auto rc = c.wait(30s);
  ASSERT_TRUE(rc.has_value()) << tag << ": still running, secured or not:\n" << c.log();
  EXPECT_EQ(*rc, 1) << tag << ":\n" << c.log();
  EXPECT_NE(c.log().find(message), std::string::npos) << tag << ": expected '" << message << "' in:\n" << c.log();
  EXPECT_EQ(c.log().find("running on DDS domain"), std::string::npos) << tag << ": started:\n" << c.log();
}

TEST(SecurityNodes, AMissingOrBrokenSecurityFolderIsAClearErrorNamingTheFile) {
  const fs::path base = tmp_dir("security_refused");
  const fs::path dir = base / "sec", other = base / "other";
  init_security(dir, "--robots 1");
  init_security(other, "--robots 0");
  const fs::path id = dir / "identities" / "map_server";
  expect_refused(base, "no_folder", {"--security", (base / "nothere").string()}, "nothere' is not a folder");
  expect_refused(base, "no_identity", {"--security", dir.string(), "--identity", "robot9"}, "no identity 'robot9'");
  expect_refused(base, "bad_identity", {"--security", dir.string(), "--identity", "../ca"}, "'../ca' is not a name");
  fs::remove(id / "cert.pem");
  expect_refused(base, "no_cert", {"--security", dir.string()}, (id / "cert.pem").string() + "' is missing");
  std::ofstream(id / "cert.pem") << "not a certificate\n";
  expect_refused(base, "broken_cert", {"--security", dir.string()},
                 (id / "cert.pem").string() + "' is not a PEM certificate");
  // A well-formed certificate and key of another CA: the security plugins refuse them.
  fs::copy_file(other / "identities" / "map_server" / "cert.pem", id / "cert.pem", fs::copy_options::overwrite_existing);
  fs::copy_file(other / "identities" / "map_server" / "key.pem", id / "key.pem", fs::copy_options::overwrite_existing);
  expect_refused(base, "foreign_cert", {"--security", dir.string()}, "the security plugins refused the identity's files");
  const fs::path own = base / "own_security.xml";
  std::ofstream(own) << "<CycloneDDS><Domain Id=\"any\"><Security/></Domain></CycloneDDS>\n";
  expect_refused(base, "both", {"--security", dir.string(), "--identity", "loop_server", "--dds-config", own.string()},
                 "has its own <Security> element");
  expect_refused(base, "identity_alone", {"--identity", "loop_server"}, "--identity loop_server needs --security");
  std::ofstream(dir / "governance.p7s") << "<dds/>\n";
  expect_refused(base, "broken_governance", {"--security", dir.string(), "--identity", "loop_server"},
                 (dir / "governance.p7s").string() + "' is not an S/MIME signed document");
}

TEST(SecurityParticipant, TheSecurityElementGoesIntoTheDomainAndASecondDomainInOneProcessIsRefused) {
  const fs::path dir = tmp_dir("security_participant") / "sec";
  init_security(dir, "--robots 0");
  const dds::SecurityOptions security{dir.string(), "map_server"};
  auto xml = dds::with_security(dds::loopback_config(), "built-in loopback", security);
  ASSERT_TRUE(xml.ok()) << xml.error().to_string();
  const size_t at = xml->find("<Security><Authentication><IdentityCA>file://" + (dir / "ca" / "ca_cert.pem").string());
  ASSERT_NE(at, std::string::npos) << *xml;
  EXPECT_EQ(xml->find("</Security></Domain>"), xml->find("</Domain>") - std::string("</Security>").size()) << *xml;
  for (const std::string f : {"identities/map_server/cert.pem", "identities/map_server/key.pem",
                              "identities/map_server/permissions.p7s", "governance.p7s"}) {
    EXPECT_NE(xml->find("file://" + (dir / f).string()), std::string::npos) << f;
  }
  auto no_domain = dds::with_security("<CycloneDDS/>", "x.xml", security);
  ASSERT_FALSE(no_domain.ok());
  EXPECT_NE(no_domain.error().message.find("'x.xml' has no <Domain> element"), std::string::npos);

  dds::ParticipantOptions o;
  o.domain = slict::test::test_domain(44);
  o.security = security;
  auto first = dds::Participant::create(o);
  ASSERT_TRUE(first.ok()) << first.error().to_string();
  // The second participant would share the first's domain and configuration, not use its own files.
  o.security.identity = "loop_server";
  auto second = dds::Participant::create(o);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.error().message.find("already exists in this process"), std::string::npos) << second.error().message;
}

// ---- the secured run ----

struct ProbeCounts {
  long keyframes = -1, odometry = -1, replies = -1, imu_published = -1, keyframes_published = -1;
};

ProbeCounts probe_counts(const std::string& log) {
  ProbeCounts c;
  c.keyframes = summary_number(log, "probe:", "keyframes,");
  c.odometry = summary_number(log, "probe:", "odometry");
  c.replies = summary_number(log, "probe:", "stats replies");
  c.imu_published = summary_number(log, "probe:", "imu");
  const std::regex re("imu, (\\d+) keyframes");
  std::smatch m;
  if (std::regex_search(log, m, re)) c.keyframes_published = std::stol(m[1]);
  return c;
}

std::vector<std::string> probe_argv(uint32_t domain, const std::vector<std::string>& extra) {
  std::vector<std::string> a{SLICT_SECURITY_PROBE_BIN, "--domain", std::to_string(domain)};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

/// Waits (bounded) until the child's log contains `text`.
bool wait_for_log(const Child& c, const std::string& text, std::chrono::milliseconds timeout) {
  return Listener::wait_until([&] { return c.log().find(text) != std::string::npos; }, timeout);
}

size_t count_of(const std::string& haystack, const std::string& needle) {
  size_t n = 0;
  for (size_t at = haystack.find(needle); at != std::string::npos; at = haystack.find(needle, at + 1)) ++n;
  return n;
}

std::string unhex(const std::string& h) {
  std::string out;
  for (size_t i = 0; i + 1 < h.size(); i += 2) out += static_cast<char>(std::stoi(h.substr(i, 2), nullptr, 16));
  return out;
}

/// slict_map_client stats: its exit status (0 answered, 3 no map server or no reply) and the keyframes it reported.
struct MapClientRun {
  int rc = -1;
  long keyframes = -1;
  std::string log;
};

struct SecureRun {
  std::string odometry_log, map_log, loop_log, record_log;
  long played = -1;
  std::map<std::string, ProbeCounts> probes;
  bool captured = false;
  size_t capture_bytes = 0, marker_hits = 0, needles = 0, needle_hits = 0;
  std::map<std::string, MapClientRun> clients;
};

/// slict_play -> slict_odometry (robot 1) -> slict_map_server and slict_loop_server, and slict_record, on `domain`, secured by `sec` (empty: not), with
/// the probes given by name -> extra arguments, under a tcpdump of the domain's ports when tcpdump runs here.
/// The probe named "needles" writes the needles the capture is searched for. After the playback, with every
/// keyframe in the map server, `slict_map_client stats` runs once per entry of `clients` (name -> extra arguments).
SecureRun run_pipeline(const Sequence& seq, const fs::path& dir, uint32_t domain, const fs::path& sec,
                       const std::map<std::string, std::vector<std::string>>& probes,
                       const std::map<std::string, std::vector<std::string>>& clients = {}) {
  SecureRun out;
  std::vector<std::string> secured;
  if (!sec.empty()) secured = {"--security", sec.string()};
  const int port = 7400 + 250 * static_cast<int>(domain);
  Child capture({"/usr/bin/tcpdump", "-i", "lo", "-U", "-n", "-w", (dir / "lo.pcap").string(), "udp", "portrange",
                 std::to_string(port) + "-" + std::to_string(port + 249)},
                (dir / "tcpdump.log").string());
  out.captured = wait_for_log(capture, "listening on lo", 10s);

  std::vector<std::string> map_args = secured, odo_args = secured;
  map_args.insert(map_args.end(), {"--robots", "1"});
  odo_args.insert(odo_args.end(), {"--robot-id", "1", "--sensor-qos", "playback"});
  Child map(node_argv(SLICT_MAP_SERVER_BIN, domain, {}, map_args), (dir / "map.log").string());
  Child loop(node_argv(SLICT_LOOP_SERVER_BIN, domain, {}, map_args), (dir / "loop.log").string());
  Child odometry(node_argv(SLICT_ODOMETRY_BIN, domain, {}, odo_args), (dir / "odometry.log").string());
  std::vector<std::string> record_args{SLICT_RECORD_BIN, "--out", (dir / "run.mcap").string(), "--domain",
                                       std::to_string(domain)};
  record_args.insert(record_args.end(), secured.begin(), secured.end());
  Child record(record_args, (dir / "record.log").string());
  std::map<std::string, Child> probe_children;
  for (const auto& [name, args] : probes) {
    probe_children.emplace(std::piecewise_construct, std::forward_as_tuple(name),
                           std::forward_as_tuple(probe_argv(domain, args), (dir / ("probe_" + name + ".log")).string()));
  }
  EXPECT_TRUE(wait_for_log(map, "running on DDS domain", 30s)) << map.log();
  EXPECT_TRUE(wait_for_log(loop, "running on DDS domain", 30s)) << loop.log();
  EXPECT_TRUE(wait_for_log(odometry, "running on DDS domain", 30s)) << odometry.log();
  EXPECT_TRUE(wait_for_log(record, "slict_record: recording", 30s)) << record.log();
  for (auto& [name, c] : probe_children) EXPECT_TRUE(wait_for_log(c, "probe: running", 30s)) << name << c.log();
  std::this_thread::sleep_for(3s);  // the security handshakes and discovery of every pair of participants

  std::vector<std::string> play_args{SLICT_PLAY_BIN, seq.bag, "--domain", std::to_string(domain), "--rate", "1",
                                     "--wait-for-subscribers", "1", "--quiet"};
  play_args.insert(play_args.end(), secured.begin(), secured.end());
  Child play(play_args, (dir / "play.log").string());
  EXPECT_EQ(play.wait(180s).value_or(-1), 0) << play.log();
  const std::regex played_re("(\\d+) messages published");
  std::smatch m;
  const std::string play_log = play.log();
  if (std::regex_search(play_log, m, played_re)) out.played = std::stol(m[1]);

  out.odometry_log = stop(odometry, 5000ms);
  const long made = summary_number(out.odometry_log, "odometry (robot 1):", "keyframes");
  // The map server has every keyframe the odometry made (bounded).
  const auto& watcher = probe_children.begin()->second;
  Listener::wait_until([&] {
    const std::string l = watcher.log();
    const size_t at = l.rfind("probe stats: ");
    return at != std::string::npos && std::stol(l.substr(at + 13)) >= made;
  }, 30s);
  // The map clients at once (a stranger waits its whole --timeout for a map server it never finds).
  std::map<std::string, Child> client_children;
  for (const auto& [name, args] : clients) {
    std::vector<std::string> argv{SLICT_MAP_CLIENT_BIN, "stats", "--json", "--domain", std::to_string(domain), "--timeout", "10"};
    argv.insert(argv.end(), args.begin(), args.end());
    client_children.emplace(std::piecewise_construct, std::forward_as_tuple(name),
                            std::forward_as_tuple(argv, (dir / ("map_client_" + name + ".log")).string()));
  }
  for (auto& [name, c] : client_children) {
    MapClientRun& r = out.clients[name];
    r.rc = c.wait(scaled(60s)).value_or(-1);
    r.log = c.log();
    const std::regex keyframes_re("\"keyframes\": *(\\d+)");
    std::smatch km;
    if (std::regex_search(r.log, km, keyframes_re)) r.keyframes = std::stol(km[1]);
  }
  for (auto& [name, c] : probe_children) out.probes[name] = probe_counts(stop(c));
  out.map_log = stop(map, 5000ms);
  out.loop_log = stop(loop, 5000ms);
  out.record_log = stop(record, 5000ms);
  capture.signal(SIGINT);
  EXPECT_TRUE(capture.wait(10s).has_value()) << capture.log();
  if (out.captured) {
    const std::string pcap = read_file(dir / "lo.pcap");
    out.capture_bytes = pcap.size();
    out.marker_hits = count_of(pcap, kMarker);
    std::ifstream needles(dir / "needles.txt");
    for (std::string line; std::getline(needles, line);) {
      ++out.needles;
      if (count_of(pcap, unhex(line)) > 0) ++out.needle_hits;
    }
  }
  std::printf("%s run: %ld messages played; capture %zu B, marker found %zu times, %zu of %zu keyframe needles found\n",
              sec.empty() ? "unsecured" : "secured", out.played, out.capture_bytes, out.marker_hits, out.needle_hits,
              out.needles);
  for (const auto& [name, c] : out.clients) {
    std::printf("  slict_map_client %s: exit %d, %ld keyframes\n", name.c_str(), c.rc, c.keyframes);
  }
  for (const auto& [name, c] : out.probes) {
    std::printf("  probe %s: %ld keyframes, %ld odometry, %ld stats replies; published %ld imu, %ld keyframes\n",
                name.c_str(), c.keyframes, c.odometry, c.replies, c.imu_published, c.keyframes_published);
  }
  for (const auto& [log, prefix] : {std::pair{&out.odometry_log, "odometry (robot 1):"}, {&out.map_log, "map server:"},
                                    {&out.loop_log, "loop server:"}, {&out.record_log, "slict_record: "}}) {
    const size_t at = log->rfind(prefix);
    std::printf("  %s\n", at == std::string::npos ? log->c_str() : log->substr(at).c_str());
  }
  return out;
}

Sequence marked_sequence(const fs::path& dir) {
  const fs::path path = dir / "marked.yaml";
  std::ofstream(path) << "name: marked\n"
                         "world: {kind: urban, urban: {blocks_x: 1, blocks_y: 1, block_size: 30}}\n"
                         "trajectory: {platform: car, lane_offset: 2, speed: 10}\n"
                         "sensors: {lidars: [{frame_id: " << kMarker << "}]}\n";
  return simulate(path.string(), 8.0, dir);
}

/// The odometry's "received C clouds, I imu" as C + I.
long received_sensor_messages(const std::string& odometry_log) {
  return summary_number(odometry_log, "odometry (robot 1):", "clouds") + summary_number(odometry_log, "odometry (robot 1):", "imu;");
}

TEST(SecurityNodes, TheSecuredRunWorksShutsOutStrangersAndEncryptsTheTraffic) {
  const fs::path dir = process_tmp_dir("security_run");
  const Sequence seq = marked_sequence(dir);
  const fs::path sec = dir / "sec", other = dir / "other";
  init_security(sec, "--robots 1");
  ASSERT_EQ(sh(kTool + " add-robot " + sec.string() + " robot1").rc, 0);
  init_security(other, "--robots 0");
  const std::vector<std::string> publish{"--publish", "--imu-topic", "/imu/data"};

  const fs::path secured_dir = dir / "secured";
  fs::create_directories(secured_dir);
  std::vector<std::string> friend_args{"--security", sec.string(), "--identity", "slict_map_client", "--needles",
                                       (secured_dir / "needles.txt").string()};
  std::vector<std::string> foreign_args{"--security", other.string(), "--identity", "slict_map_client"};
  foreign_args.insert(foreign_args.end(), publish.begin(), publish.end());
  const SecureRun s = run_pipeline(seq, secured_dir, slict::test::test_domain(46), sec,
                                   {{"a_friend", friend_args}, {"plain", publish}, {"foreign", foreign_args}},
                                   {{"secured", {"--security", sec.string()}},
                                    {"plain", {}},
                                    {"foreign", {"--security", other.string()}}});
  // The secured pipeline works end to end. Publications: every keyframe once, and any re-sent before the map
  // server acknowledged it (the friend hears each publication).
  const long made = summary_number(s.odometry_log, "odometry (robot 1):", "keyframes");
  const long published = summary_number(s.odometry_log, "odometry (robot 1):", "published");
  EXPECT_GT(made, 3) << s.odometry_log;
  EXPECT_EQ(published, made + summary_number(s.odometry_log, "odometry (robot 1):", "re-sent")) << s.odometry_log;
  EXPECT_EQ(summary_number(s.odometry_log, "odometry (robot 1):", "lost"), 0) << s.odometry_log;
  EXPECT_EQ(summary_number(s.map_log, "map server:", "keyframes"), made) << s.map_log;
  EXPECT_EQ(received_sensor_messages(s.odometry_log), s.played) << s.odometry_log;
  const ProbeCounts& f = s.probes.at("a_friend");
  EXPECT_EQ(f.keyframes, published);
  EXPECT_GT(f.odometry, 10);
  EXPECT_GT(f.replies, 0);
  // The strangers receive nothing and get no answer, and what they publish is not taken.
  for (const std::string name : {"plain", "foreign"}) {
    const ProbeCounts& c = s.probes.at(name);
    EXPECT_EQ(c.keyframes, 0) << name;
    EXPECT_EQ(c.odometry, 0) << name;
    EXPECT_EQ(c.replies, 0) << name;
    EXPECT_GT(c.imu_published, 50) << name;
    EXPECT_GT(c.keyframes_published, 3) << name;
  }
  EXPECT_EQ(summary_number(s.map_log, "map server:", "of unknown robots"), 0) << s.map_log;
  EXPECT_EQ(summary_number(s.map_log, "map server:", "bad keyframes"), 0) << s.map_log;
  // slict_map_client with the folder (its own identity) is answered; without it, or with the other CA's, it
  // finds no map server (exit 3).
  EXPECT_EQ(s.clients.at("secured").rc, 0) << s.clients.at("secured").log;
  EXPECT_EQ(s.clients.at("secured").keyframes, made) << s.clients.at("secured").log;
  for (const std::string name : {"plain", "foreign"}) {
    EXPECT_EQ(s.clients.at(name).rc, 3) << name << ": " << s.clients.at(name).log;
    EXPECT_EQ(s.clients.at(name).keyframes, -1) << name << ": " << s.clients.at(name).log;
  }
  // The loop server and slict_record, secured too, have every keyframe (and nothing of robot 77).
  EXPECT_EQ(summary_number(s.loop_log, "loop server:", "keyframes"), made) << s.loop_log;
  EXPECT_EQ(summary_number(s.loop_log, "loop server:", "of other robots"), 0) << s.loop_log;
  EXPECT_NE(s.record_log.find("/slict/keyframes " + std::to_string(published)), std::string::npos) << s.record_log;

  // The same run unsecured: the unsecured probe hears everything and its data is taken (what the secured
  // run's zeros are compared with), and the capture shows the marker and the keyframe bytes.
  const fs::path plain_dir = dir / "unsecured";
  fs::create_directories(plain_dir);
  std::vector<std::string> plain_args = publish;
  plain_args.insert(plain_args.end(), {"--needles", (plain_dir / "needles.txt").string()});
  const SecureRun u = run_pipeline(seq, plain_dir, slict::test::test_domain(47), {}, {{"plain", plain_args}},
                                   {{"plain", {}}});
  EXPECT_EQ(u.clients.at("plain").rc, 0) << u.clients.at("plain").log;
  EXPECT_GT(u.clients.at("plain").keyframes, 3) << u.clients.at("plain").log;
  const ProbeCounts& p = u.probes.at("plain");
  EXPECT_GT(p.keyframes, 3);
  EXPECT_GT(p.odometry, 10);
  EXPECT_GT(p.replies, 0);
  EXPECT_GT(summary_number(u.map_log, "map server:", "of unknown robots"), 0) << u.map_log;
  EXPECT_GT(summary_number(u.loop_log, "loop server:", "of other robots"), 0) << u.loop_log;
  EXPECT_GT(received_sensor_messages(u.odometry_log), u.played) << u.odometry_log;
  // The lidar never paused in either run, whatever the stranger's IMU samples on another clock did.
  EXPECT_EQ(summary_number(s.odometry_log, "odometry (robot 1):", "lidar gaps"), 0) << s.odometry_log;
  EXPECT_EQ(summary_number(u.odometry_log, "odometry (robot 1):", "lidar gaps"), 0) << u.odometry_log;
  // Nor did the IMU: the stranger's samples, before the data, among it and after it, are each counted stray
  // (ClockSteps), none taken for a gap or a step of the IMU's clock.
  for (const SecureRun* r : {&s, &u}) {
    EXPECT_EQ(summary_number(r->odometry_log, "odometry (robot 1):", "imu gaps"), 0) << r->odometry_log;
    EXPECT_EQ(summary_number(r->odometry_log, "odometry (robot 1):", "clock jumps"), 0) << r->odometry_log;
  }
  EXPECT_EQ(summary_number(u.odometry_log, "odometry (robot 1):", "imu; \\d+ degenerate"),
            received_sensor_messages(u.odometry_log) - u.played)
      << u.odometry_log;

  if (!s.captured || !u.captured) {
    GTEST_SKIP() << "tcpdump cannot capture on lo here (needs root or CAP_NET_RAW): the capture checks did not run";
  }
  EXPECT_GT(s.capture_bytes, 1000000u) << "the secured capture missed the traffic";
  EXPECT_GT(s.needles, 3u);
  EXPECT_EQ(s.marker_hits, 0u) << "the played clouds' marker is readable in the secured run's capture";
  EXPECT_EQ(s.needle_hits, 0u) << "keyframe cloud bytes are readable in the secured run's capture";
  EXPECT_GT(u.marker_hits, 10u) << "the unsecured capture should show the marker: is the capture working?";
  EXPECT_GE(u.needle_hits * 2, u.needles) << "the unsecured capture should show most keyframe needles";
  EXPECT_GT(u.needles, 3u);
}

}  // namespace
}  // namespace slict::test
