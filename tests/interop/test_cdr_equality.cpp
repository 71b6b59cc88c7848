// CDR equality with an independent serialiser: every case of tests/fixtures/ros2_interfaces/cdr_cases.json
// (every type of interfaces/idl, services included) is serialised
//   - by Cyclone DDS from the idlc-generated type: written on a loopback writer and taken back as CDR
//     (dds_takecdr, as slict_record stores samples), so these are the bytes slict puts on the wire;
//   - for PointCloud2 and Imu, also by slict's hand CDR (interfaces/msgs, used by the bag readers/writers);
//   - by @foxglove/rosmsg2-serialization from the ROS 2 .msg/.srv definitions (rosmsg2_cdr.js, which also
//     checks those definitions against the IDL field by field);
// and the bytes must be the same. The one allowed difference is Cyclone's end padding: Cyclone rounds a
// sample up to a multiple of 4 bytes and says how many bytes it added in the low two bits of the
// encapsulation options (DDS-XTypes 1.3, 7.6.3.1.2); a reader ignores them. The test checks that the
// padding is exactly what the header declares (zero bytes up to the next multiple of 4) and compares the
// rest byte for byte. Cyclone must also decode the npm bytes back to a sample that serialises the same.
#include <gtest/gtest.h>

#include <dds/ddsi/ddsi_serdata.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <thread>

#include "../dds/domains.hpp"
#include "cdr_cases.hpp"
#include "slict/dds/participant.hpp"
#include "slict/msgs/cdr.hpp"

namespace slict::interop {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

const std::string kFixtures = std::string(SLICT_SOURCE_DIR) + "/tests/fixtures/ros2_interfaces";
const std::string kCases = kFixtures + "/cdr_cases.json";
const std::string kIdl = std::string(SLICT_SOURCE_DIR) + "/interfaces/idl";

fs::path scratch(const std::string& tag) {
  const fs::path d = fs::path(SLICT_TEST_TMP_DIR) / "interop" / tag;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Runs rosmsg2_cdr.js; returns its exit status, and its stderr/stdout in `log`.
int run_npm_serialiser(const std::string& definitions, const std::string& cases, const fs::path& out,
                       std::string& log) {
  const fs::path log_path = out.string() + ".log";
  const std::string command = "NODE_PATH='" + std::string(SLICT_NODE_PATH) + "' '" + SLICT_NODE_EXECUTABLE + "' '" +
                              SLICT_INTEROP_SCRIPTS + "/rosmsg2_cdr.js' '" + definitions + "' '" + cases + "' '" +
                              kIdl + "' '" + out.string() + "' > '" + log_path.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  std::stringstream text;
  text << std::ifstream(log_path).rdbuf();
  log = text.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

Bytes from_hex(const std::string& hex) {
  Bytes out;
  for (size_t i = 0; i + 1 < hex.size(); i += 2)
    out.push_back(static_cast<uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  return out;
}

std::string to_hex(const Bytes& b) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (uint8_t v : b) {
    s += digits[v >> 4];
    s += digits[v & 15];
  }
  return s;
}

/// Cyclone's serialiser: a writer and a reader of each type on one participant; a written sample is taken
/// back in its serialised form.
class CycloneCdr {
 public:
  explicit CycloneCdr(uint32_t domain) {
    dds::ParticipantOptions o;
    o.domain = domain;
    o.name = "test_interop_cdr";
    auto p = dds::Participant::create(o);
    EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error().to_string());
    if (p.ok()) participant_ = *p;
  }
  ~CycloneCdr() {
    for (auto& [name, e] : endpoints_) {
      dds_delete(e.writer);
      dds_delete(e.reader);
    }
  }
  /// The CDR bytes (encapsulation header included) of `sample`; empty on failure (with a test failure).
  Bytes serialise(const IdlType& type, const void* sample) {
    Endpoints& e = endpoints(type);
    EXPECT_EQ(dds_write(e.writer, sample), DDS_RETCODE_OK) << type.ros_type();
    return take(e, type);
  }
  /// Cyclone's reading of `cdr`: the bytes decoded into a sample of `type` by Cyclone's deserialiser (the
  /// sertype of a sample taken before) and serialised again.
  Bytes reserialise(const IdlType& type, const Bytes& cdr) {
    const Endpoints& e = endpoints(type);
    if (e.sertype == nullptr) {
      ADD_FAILURE() << type.ros_type() << ": no sample was taken yet, so no sertype";
      return {};
    }
    ddsrt_iovec_t iov{};
    iov.iov_base = const_cast<uint8_t*>(cdr.data());
    iov.iov_len = static_cast<ddsrt_iov_len_t>(cdr.size());
    ddsi_serdata* sd = ddsi_serdata_from_ser_iov(e.sertype, SDK_DATA, 1, &iov, cdr.size());
    if (sd == nullptr) {
      ADD_FAILURE() << type.ros_type() << ": Cyclone rejects the bytes " << to_hex(cdr);
      return {};
    }
    void* sample = dds_alloc(type.descriptor->m_size);
    const bool decoded = ddsi_serdata_to_sample(sd, sample, nullptr, nullptr);
    ddsi_serdata_unref(sd);
    Bytes out;
    if (decoded) {
      out = serialise(type, sample);
    } else {
      ADD_FAILURE() << type.ros_type() << ": Cyclone cannot decode the bytes " << to_hex(cdr);
    }
    dds_sample_free(sample, type.descriptor, DDS_FREE_ALL);
    return out;
  }

 private:
  struct Endpoints {
    dds_entity_t writer = 0, reader = 0;
    const ddsi_sertype* sertype = nullptr;  // the topic's, seen on the first sample taken
  };
  Endpoints& endpoints(const IdlType& type) {
    const std::string name = "slict_interop_cdr/" + type.ros_type();
    auto it = endpoints_.find(name);
    if (it != endpoints_.end()) return it->second;
    Endpoints e;
    const dds_entity_t topic =
        dds_create_topic(participant_->handle(), type.descriptor, name.c_str(), nullptr, nullptr);
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    e.reader = dds_create_reader(participant_->handle(), topic, qos, nullptr);
    e.writer = dds_create_writer(participant_->handle(), topic, qos, nullptr);
    dds_delete_qos(qos);
    EXPECT_GT(topic, 0) << name;
    EXPECT_GT(e.reader, 0) << name;
    EXPECT_GT(e.writer, 0) << name;
    return endpoints_.emplace(name, e).first->second;
  }
  Bytes take(Endpoints& e, const IdlType& type) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (std::chrono::steady_clock::now() < deadline) {
      ddsi_serdata* sd[1] = {};
      dds_sample_info_t info[1];
      if (dds_takecdr(e.reader, sd, 1, info, 0) == 1) {
        Bytes out(ddsi_serdata_size(sd[0]));
        ddsi_serdata_to_ser(sd[0], 0, out.size(), out.data());
        e.sertype = sd[0]->type;  // owned by the topic, which lives with the participant
        ddsi_serdata_unref(sd[0]);
        return out;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ADD_FAILURE() << type.ros_type() << ": the sample written was not delivered within 5 s";
    return {};
  }

  std::shared_ptr<dds::Participant> participant_;
  std::map<std::string, Endpoints> endpoints_;
};

/// The declared end padding of Cyclone's bytes (low two bits of the options), checked: the body plus the
/// padding is a multiple of 4, the padding is zeros. Returns the bytes without it.
Bytes strip_declared_padding(const Bytes& cdr, const std::string& name) {
  if (cdr.size() < 4) {
    ADD_FAILURE() << name << ": " << cdr.size() << " bytes, shorter than the encapsulation header";
    return cdr;
  }
  const size_t pad = cdr[3] & 3u;
  EXPECT_EQ(cdr[2], 0) << name;
  EXPECT_EQ(cdr[3] & ~3u, 0u) << name;
  EXPECT_EQ(cdr.size() % 4, 0u) << name << ": Cyclone's sample is not a multiple of 4 bytes";
  const size_t body = cdr.size() - std::min(pad, cdr.size() - 4);
  EXPECT_EQ((body + 3) / 4 * 4 - body, pad) << name << ": more padding than the next multiple of 4";
  for (size_t i = body; i < cdr.size(); ++i) EXPECT_EQ(cdr[i], 0) << name << ": padding byte " << i;
  Bytes out{cdr[0], cdr[1], cdr[2], 0};  // the options without the padding count
  out.insert(out.end(), cdr.begin() + 4, cdr.begin() + static_cast<std::ptrdiff_t>(body));
  return out;
}

// A failed ASSERT in SetUpTestSuite makes gtest report every test of the suite as skipped, which ctest
// (SKIP_REGULAR_EXPRESSION) counts as not run rather than failed. So the setup only records its error, and
// SetUp fails each test with it.
class CdrEquality : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    setup_error_ = new std::string();
    cases_ = new std::vector<CdrCase>();
    npm_ = new std::map<std::string, Bytes>();
    auto cases = load_cases(kCases);
    if (!cases.ok()) {
      *setup_error_ = cases.error().to_string();
      return;
    }
    *cases_ = std::move(*cases);
    const fs::path out = scratch("cdr") / "rosmsg2.json";
    std::string log;
    const int status = run_npm_serialiser(kFixtures, kCases, out, log);
    if (status != 0) {
      *setup_error_ = "rosmsg2_cdr.js exited with " + std::to_string(status) + ":\n" + log;
      return;
    }
    try {
      const auto doc = nlohmann::json::parse(std::ifstream(out));
      for (const auto& [name, hex] : doc.at("cases").items()) (*npm_)[name] = from_hex(hex.get<std::string>());
    } catch (const std::exception& e) {
      *setup_error_ = out.string() + ": " + e.what();
    }
  }
  static void TearDownTestSuite() {
    delete setup_error_;
    delete cases_;
    delete npm_;
  }
  void SetUp() override { ASSERT_TRUE(setup_error_->empty()) << "the suite's setup failed: " << *setup_error_; }
  static std::string* setup_error_;
  static std::vector<CdrCase>* cases_;
  static std::map<std::string, Bytes>* npm_;
};
std::string* CdrEquality::setup_error_ = nullptr;
std::vector<CdrCase>* CdrEquality::cases_ = nullptr;
std::map<std::string, Bytes>* CdrEquality::npm_ = nullptr;

TEST_F(CdrEquality, EveryCaseNamesATypeOfTheList) {
  // rosmsg2_cdr.js checks the other way: every IDL struct has a definition and at least one case.
  for (const CdrCase& c : *cases_)
    EXPECT_NE(find_idl_type(c.type), nullptr) << c.name << ": no entry for " << c.type << " in idl_types()";
  EXPECT_EQ(npm_->size(), cases_->size());
}

TEST_F(CdrEquality, CycloneBytesEqualRosmsg2Serialization) {
  CycloneCdr cyclone(slict::test::test_domain(38));
  size_t identical = 0, padded = 0;
  std::map<std::string, int> per_type;
  for (const CdrCase& c : *cases_) {
    const IdlType* type = find_idl_type(c.type);
    ASSERT_NE(type, nullptr) << c.type;
    auto sample = Sample::from_json(*type, c);
    ASSERT_TRUE(sample.ok()) << sample.error().to_string();
    const Bytes wire = cyclone.serialise(*type, sample->get());
    const Bytes& npm = npm_->at(c.name);
    ASSERT_GE(npm.size(), 4u) << c.name;
    EXPECT_EQ(Bytes(npm.begin(), npm.begin() + 4), (Bytes{0, 1, 0, 0})) << c.name << ": npm's encapsulation";
    EXPECT_EQ(to_hex(strip_declared_padding(wire, c.name)), to_hex(npm)) << c.name << " (" << c.type << ")";
    (wire == npm ? identical : padded)++;
    ++per_type[c.type];
    // Cyclone reads the npm bytes as the same sample.
    EXPECT_EQ(to_hex(cyclone.reserialise(*type, npm)), to_hex(wire)) << c.name;
  }
  std::printf("CDR: %zu cases over %zu types; %zu byte-identical, %zu identical up to Cyclone's declared end padding\n",
              cases_->size(), per_type.size(), identical, padded);
  EXPECT_GT(identical, 0u);
  EXPECT_GT(padded, 0u);  // the cases exercise both endings
}

TEST_F(CdrEquality, HandCdrEqualsRosmsg2Serialization) {
  size_t checked = 0;
  for (const CdrCase& c : *cases_) {
    if (c.type == "sensor_msgs/msg/PointCloud2") {
      auto m = pointcloud2_from_json(c);
      ASSERT_TRUE(m.ok()) << m.error().to_string();
      EXPECT_EQ(to_hex(msgs::encode_pointcloud2_cdr(*m)), to_hex(npm_->at(c.name))) << c.name;
      ++checked;
    } else if (c.type == "sensor_msgs/msg/Imu") {
      auto m = imu_from_json(c);
      ASSERT_TRUE(m.ok()) << m.error().to_string();
      EXPECT_EQ(to_hex(msgs::encode_imu_cdr(*m)), to_hex(npm_->at(c.name))) << c.name;
      ++checked;
    }
  }
  EXPECT_GE(checked, 5u);
}

// ---- the checks can fail

CdrCase imu_case(const std::vector<CdrCase>& cases) {
  for (const CdrCase& c : cases) {
    if (c.type == "sensor_msgs/msg/Imu") return c;
  }
  ADD_FAILURE() << "no Imu case";
  return {};
}

TEST_F(CdrEquality, AMissingOrExtraOrOutOfRangeFieldIsNamed) {
  const IdlType* imu = find_idl_type("sensor_msgs/msg/Imu");
  ASSERT_NE(imu, nullptr);
  CdrCase missing = imu_case(*cases_);
  missing.value["header"]["stamp"].erase("nanosec");
  CdrCase extra = imu_case(*cases_);
  extra.value["orientation"]["v"] = 1.0;
  CdrCase range = imu_case(*cases_);
  range.value["header"]["stamp"]["sec"] = 2147483648LL;
  CdrCase length = imu_case(*cases_);
  length.value["orientation_covariance"].push_back(0.5);
  const std::pair<CdrCase*, std::string> expected[] = {{&missing, ".header.stamp.nanosec: missing"},
                                                       {&extra, ".orientation.v: no such field"},
                                                       {&range, ".header.stamp.sec: 2147483648 is outside int32"},
                                                       {&length, ".orientation_covariance: expected an array of 9"}};
  for (const auto& [c, message] : expected) {
    auto s = Sample::from_json(*imu, *c);
    ASSERT_FALSE(s.ok()) << message;
    EXPECT_NE(s.error().message.find("case '" + c->name + "' (sensor_msgs/msg/Imu)" + message), std::string::npos)
        << s.error().message;
    auto m = imu_from_json(*c);
    ASSERT_FALSE(m.ok()) << message;
    EXPECT_NE(m.error().message.find(message), std::string::npos) << m.error().message;
  }
  // The npm side refuses the same value.
  const fs::path dir = scratch("cdr_bad_value");
  nlohmann::json doc;
  doc["cases"] = nlohmann::json::array();
  for (const CdrCase& c : *cases_) {
    const CdrCase& use = c.name == missing.name ? missing : c;
    doc["cases"].push_back({{"name", use.name}, {"type", use.type}, {"value", use.value}});
  }
  std::ofstream(dir / "cases.json") << doc.dump();
  std::string log;
  EXPECT_EQ(run_npm_serialiser(kFixtures, (dir / "cases.json").string(), dir / "out.json", log), 1) << log;
  EXPECT_NE(log.find("header.stamp.nanosec: missing"), std::string::npos) << log;
}

/// Runs the npm side on a copy of the definitions changed by `edit(folder)`; it must exit 1.
std::string run_with_edited_definitions(const std::string& tag, const std::function<void(const fs::path&)>& edit,
                                        const std::string& cases = kCases) {
  const fs::path dir = scratch(tag);
  fs::copy(kFixtures, dir / "defs", fs::copy_options::recursive);
  edit(dir / "defs");
  std::string log;
  EXPECT_EQ(run_npm_serialiser((dir / "defs").string(), cases, dir / "out.json", log), 1) << log;
  return log;
}

void replace_in(const fs::path& file, const std::string& from, const std::string& to) {
  std::stringstream text;
  text << std::ifstream(file).rdbuf();
  std::string s = text.str();
  const size_t at = s.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << file;
  s.replace(at, from.size(), to);
  std::ofstream(file) << s;
}

TEST_F(CdrEquality, ADefinitionThatDiffersFromTheIdlIsNamed) {
  std::string log = run_with_edited_definitions("cdr_bad_length", [](const fs::path& d) {
    replace_in(d / "sensor_msgs/msg/Imu.msg", "float64[9] orientation_covariance", "float64[8] orientation_covariance");
  });
  EXPECT_NE(log.find("sensor_msgs/msg/Imu field 2"), std::string::npos) << log;
  log = run_with_edited_definitions("cdr_swapped_fields", [](const fs::path& d) {
    replace_in(d / "slict_msgs/srv/GetMapStats.srv", "uint64 keyframes\nuint64 points",
               "uint64 points\nuint64 keyframes");
  });
  EXPECT_NE(log.find("slict_msgs/srv/GetMapStats_Response field 2"), std::string::npos) << log;
  log = run_with_edited_definitions("cdr_missing_definition",
                                    [](const fs::path& d) { fs::remove(d / "tf2_msgs/msg/TFMessage.msg"); });
  EXPECT_NE(log.find("tf2_msgs/msg/TFMessage (tf2_msgs.idl) has no ROS 2 definition"), std::string::npos) << log;
}

TEST_F(CdrEquality, ATypeWithoutACaseIsNamed) {
  nlohmann::json doc;
  doc["cases"] = nlohmann::json::array();
  for (const CdrCase& c : *cases_) {
    if (c.type != "nav_msgs/msg/Path") doc["cases"].push_back({{"name", c.name}, {"type", c.type}, {"value", c.value}});
  }
  const fs::path cases = scratch("cdr_uncovered") / "cases.json";
  std::ofstream(cases) << doc.dump();
  const std::string log = run_with_edited_definitions(
      "cdr_uncovered_run", [](const fs::path&) {}, cases.string());
  EXPECT_NE(log.find("nav_msgs/msg/Path has no case"), std::string::npos) << log;
}

}  // namespace
}  // namespace slict::interop
