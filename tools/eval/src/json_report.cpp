#include "slict/eval/json_report.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace slict::eval {
namespace {

/// Minimal pretty JSON writer: objects and arrays opened and closed in order, keys kept in call order.
class JsonWriter {
 public:
  void begin_object(const char* key = nullptr) { open(key, '{'); }
  void end_object() { close('}'); }
  void begin_array(const char* key = nullptr) { open(key, '['); }
  void end_array() { close(']'); }
  void value(const char* key, double v) { prefix(key); number(v); }
  void value(const char* key, size_t v) { prefix(key); out_ += std::to_string(v); }
  void value(const char* key, bool v) { prefix(key); out_ += v ? "true" : "false"; }
  void value(const char* key, const std::string& v) { prefix(key); string(v); }
  void value(const char* key, const char* v) { value(key, std::string(v)); }
  std::string str() const { return out_ + "\n"; }

 private:
  void open(const char* key, char bracket) {
    prefix(key);
    out_ += bracket;
    first_.push_back(true);
  }
  void close(char bracket) {
    const bool empty = first_.back();
    first_.pop_back();
    if (!empty) newline();
    out_ += bracket;
  }
  void prefix(const char* key) {
    if (!first_.empty()) {
      if (!first_.back()) out_ += ',';
      first_.back() = false;
      newline();
    }
    if (key != nullptr) {
      string(key);
      out_ += ": ";
    }
  }
  void newline() {
    out_ += '\n';
    out_.append(2 * first_.size(), ' ');
  }
  void number(double v) {
    if (!std::isfinite(v)) {
      out_ += "null";
      return;
    }
    std::array<char, 32> buf{};
    const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    out_.append(buf.data(), ec == std::errc() ? ptr : buf.data());
  }
  void string(const std::string& s) {
    out_ += '"';
    for (const char c : s) {
      if (c == '"' || c == '\\') {
        out_ += '\\';
        out_ += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        std::array<char, 8> esc{};
        std::snprintf(esc.data(), esc.size(), "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
        out_ += esc.data();
      } else {
        out_ += c;
      }
    }
    out_ += '"';
  }

  std::string out_;
  std::vector<bool> first_;
};

void write_stats(JsonWriter& w, const char* key, const Stats& s) {
  w.begin_object(key);
  w.value("count", s.count);
  w.value("rmse", s.rmse);
  w.value("mean", s.mean);
  w.value("median", s.median);
  w.value("std", s.std);
  w.value("min", s.min);
  w.value("max", s.max);
  w.end_object();
}

void write_input(JsonWriter& w, const char* key, const InputInfo& info, size_t poses) {
  w.begin_object(key);
  w.value("path", info.path);
  w.value("format", info.format);
  w.value("poses", poses);
  w.end_object();
}

void write_association(JsonWriter& w, const Evaluation& ev) {
  w.begin_object("association");
  w.value("mode", to_string(ev.options.association));
  w.value("tolerance_s", ev.options.tolerance.seconds());
  w.value("pairs", ev.association.pairs.size());
  w.value("unmatched_estimate", ev.association.unmatched_est);
  w.value("unmatched_reference", ev.association.unmatched_ref);
  w.value("max_abs_dt_s", ev.association.max_abs_dt.seconds());
  w.end_object();
}

void write_alignment(JsonWriter& w, const Evaluation& ev) {
  const Similarity& S = ev.alignment.S_ref_est;
  w.begin_object("alignment");
  w.value("mode", to_string(ev.options.align));
  w.value("pairs_used", ev.options.align == AlignMode::kNone ? size_t{0} : ev.alignment_pairs);
  w.value("scale", S.scale);
  w.begin_array("rotation");
  for (int r = 0; r < 3; ++r) {
    w.begin_array();
    for (int c = 0; c < 3; ++c) w.value(nullptr, S.R(r, c));
    w.end_array();
  }
  w.end_array();
  w.begin_array("translation_m");
  for (int k = 0; k < 3; ++k) w.value(nullptr, S.t(k));
  w.end_array();
  w.value("rotation_ambiguous", ev.alignment.rotation_ambiguous);
  w.end_object();
}

void write_ate(JsonWriter& w, const AteResult& ate) {
  w.begin_object("ate");
  write_stats(w, "translation_m", ate.translation_m);
  write_stats(w, "rotation_deg", ate.rotation_deg);
  w.begin_object("per_axis_m");
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    w.begin_object(names[k]);
    w.value("rmse", ate.axis_m[k].rmse);
    w.value("mean", ate.axis_m[k].mean);
    w.value("max_abs", ate.axis_m[k].max_abs);
    w.end_object();
  }
  w.end_object();
  w.end_object();
}

void write_rpe(JsonWriter& w, const Evaluation& ev) {
  w.begin_object("rpe_frames");
  w.value("delta", ev.rpe_frames.delta);
  write_stats(w, "translation_m", ev.rpe_frames.translation_m);
  write_stats(w, "rotation_deg", ev.rpe_frames.rotation_deg);
  w.end_object();
  const SegmentRpeResult& seg = ev.rpe_segments;
  w.begin_object("rpe_segments");
  w.value("step", static_cast<size_t>(ev.options.segment_step));
  w.value("lengths", to_string(ev.segment_lengths));
  w.value("count", seg.count);
  w.value("translation_pct", seg.translation_pct);
  w.value("rotation_deg_per_m", seg.rotation_deg_per_m);
  w.begin_array("per_length");
  for (const SegmentRpe& s : seg.per_length) {
    w.begin_object();
    w.value("length_m", s.length_m);
    w.value("count", s.count);
    w.value("translation_pct", s.translation_pct);
    w.value("rotation_deg_per_m", s.rotation_deg_per_m);
    w.end_object();
  }
  w.end_array();
  w.end_object();
}

}  // namespace

std::string to_json(const Evaluation& ev, const InputInfo& estimate, const InputInfo& reference) {
  JsonWriter w;
  w.begin_object();
  w.value("schema", "slict_eval/1");
  write_input(w, "estimate", estimate, ev.est_poses);
  write_input(w, "reference", reference, ev.ref_poses);
  write_association(w, ev);
  write_alignment(w, ev);
  write_ate(w, ev.ate);
  write_rpe(w, ev);
  w.end_object();
  return w.str();
}

std::string to_text(const Evaluation& ev) {
  std::ostringstream os;
  os.precision(6);
  const Stats& t = ev.ate.translation_m;
  os << "pairs " << ev.association.pairs.size() << " of " << ev.est_poses << " estimate / " << ev.ref_poses
     << " reference poses (max |dt| " << ev.association.max_abs_dt.seconds() << " s)\n";
  os << "alignment " << to_string(ev.options.align) << " on " << ev.alignment_pairs << " pairs, scale "
     << ev.alignment.S_ref_est.scale << (ev.alignment.rotation_ambiguous ? " (rotation ambiguous)" : "") << "\n";
  os << "ATE translation m: rmse " << t.rmse << " mean " << t.mean << " median " << t.median << " std " << t.std
     << " max " << t.max << "\n";
  os << "ATE rotation deg:  rmse " << ev.ate.rotation_deg.rmse << " mean " << ev.ate.rotation_deg.mean << " max "
     << ev.ate.rotation_deg.max << "\n";
  os << "ATE per axis rmse m: x " << ev.ate.axis_m[0].rmse << " y " << ev.ate.axis_m[1].rmse << " z "
     << ev.ate.axis_m[2].rmse << "\n";
  os << "RPE delta " << ev.rpe_frames.delta << " frames: translation rmse " << ev.rpe_frames.translation_m.rmse
     << " m, rotation rmse " << ev.rpe_frames.rotation_deg.rmse << " deg\n";
  os << "RPE segments (" << ev.rpe_segments.count << "): " << ev.rpe_segments.translation_pct << " %, "
     << ev.rpe_segments.rotation_deg_per_m << " deg/m\n";
  for (const SegmentRpe& s : ev.rpe_segments.per_length) {
    if (s.count > 0) {
      os << "  " << s.length_m << " m (" << s.count << "): " << s.translation_pct << " %, " << s.rotation_deg_per_m
         << " deg/m\n";
    }
  }
  return os.str();
}

}  // namespace slict::eval
