#include "policy/learned/train_config.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

namespace policy {
namespace {

using nlohmann::json;

constexpr Method kMethods[] = {Method::kTihdp, Method::kTihdpNoCom, Method::kLocal,
                               Method::kGlobal};

[[noreturn]] void Fail(const std::string& what) { throw std::invalid_argument(what); }

// Shortest decimal text of a double that reads back to the same bits ("0.2", "7e-4").
std::string Num(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

void IntRange(const char* field, long long v, long long lo, long long hi) {
  if (v < lo || v > hi) {
    Fail(std::string(field) + " = " + std::to_string(v) + ": must be in [" + std::to_string(lo) +
         ", " + std::to_string(hi) + "]");
  }
}

void Positive(const char* field, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) Fail(std::string(field) + " = " + Num(v) + ": must be finite and > 0");
}

void NonNegative(const char* field, double v) {
  if (!std::isfinite(v) || !(v >= 0.0)) Fail(std::string(field) + " = " + Num(v) + ": must be finite and >= 0");
}

void Open01(const char* field, double v) {
  if (!(v > 0.0 && v < 1.0)) Fail(std::string(field) + " = " + Num(v) + ": must be in (0, 1)");
}

void Closed01(const char* field, double v) {
  if (!(v >= 0.0 && v <= 1.0)) Fail(std::string(field) + " = " + Num(v) + ": must be in [0, 1]");
}

void Layers(const char* field, const std::vector<int>& v) {
  if (v.empty()) Fail(std::string(field) + " = []: must have at least one layer");
  for (std::size_t q = 0; q < v.size(); ++q) {
    const std::string name = std::string(field) + "[" + std::to_string(q) + "]";
    IntRange(name.c_str(), v[q], 1, 4096);
  }
}

// A float as JSON: through its shortest decimal text, so 0.4f is written as 0.4 (not
// 0.4000000059604645) and still reads back to the same float.
double FloatJson(float v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::stod(std::string(buf, res.ptr));
}

// Strict reading of one JSON object into a struct: every key must be known, every value of
// the expected type; keys not present keep the struct's current value.
class Reader {
 public:
  Reader(const json& j, std::string source, std::string prefix)
      : j_(j), source_(std::move(source)), prefix_(std::move(prefix)) {
    if (!j_.is_object()) Error(prefix_.empty() ? "(top level)" : Strip(prefix_), "an object");
  }

  // Throws on the first key that no Read* call asked for.
  void Finish() const {
    for (const auto& [key, value] : j_.items()) {
      bool known = false;
      for (const std::string& k : seen_) known = known || k == key;
      if (!known) {
        Fail(source_ + ": unknown key \"" + prefix_ + key + "\"");
      }
    }
  }

  const json* Find(const char* key) {
    seen_.emplace_back(key);
    const auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }

  template <typename Int>
  void ReadInt(const char* key, Int& out) {
    const json* v = Find(key);
    if (v == nullptr) return;
    out = ToInt<Int>(*v, prefix_ + key);
  }

  template <typename Int>
  Int ToInt(const json& v, const std::string& path) const {
    if (!v.is_number_integer()) Error(path, "an integer", v);
    if (v.is_number_unsigned()) {
      const auto u = v.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<Int>::max())) {
        Error(path, "an integer in range", v);
      }
      return static_cast<Int>(u);
    }
    const auto s = v.get<std::int64_t>();
    if constexpr (std::is_unsigned_v<Int>) {
      if (s < 0) Error(path, "a non-negative integer", v);
    } else {
      if (s < static_cast<std::int64_t>(std::numeric_limits<Int>::min()) ||
          s > static_cast<std::int64_t>(std::numeric_limits<Int>::max())) {
        Error(path, "an integer in range", v);
      }
    }
    return static_cast<Int>(s);
  }

  void ReadDouble(const char* key, double& out) {
    const json* v = Find(key);
    if (v == nullptr) return;
    if (!v->is_number()) Error(prefix_ + key, "a number", *v);
    out = v->get<double>();
  }

  void ReadFloat(const char* key, float& out) {
    double d = out;
    ReadDouble(key, d);
    out = static_cast<float>(d);
  }

  void ReadBool(const char* key, bool& out) {
    const json* v = Find(key);
    if (v == nullptr) return;
    if (!v->is_boolean()) Error(prefix_ + key, "a boolean", *v);
    out = v->get<bool>();
  }

  void ReadIntList(const char* key, std::vector<int>& out) {
    const json* v = Find(key);
    if (v == nullptr) return;
    if (!v->is_array()) Error(prefix_ + key, "an array of integers", *v);
    std::vector<int> r;
    for (std::size_t q = 0; q < v->size(); ++q) {
      r.push_back(ToInt<int>((*v)[q], prefix_ + key + "[" + std::to_string(q) + "]"));
    }
    out = std::move(r);
  }

  void ReadString(const char* key, std::string& out) {
    const json* v = Find(key);
    if (v == nullptr) return;
    if (!v->is_string()) Error(prefix_ + key, "a string", *v);
    out = v->get<std::string>();
  }

  void ReadMethod(const char* key, Method& out) {
    const json* v = Find(key);
    if (v == nullptr) return;
    if (!v->is_string()) Error(prefix_ + key, "a string", *v);
    try {
      out = ParseMethod(v->get<std::string>());
    } catch (const std::invalid_argument& e) {
      Fail(source_ + ": " + prefix_ + key + ": " + e.what());
    }
  }

  const std::string& source() const { return source_; }

 private:
  static std::string Strip(const std::string& prefix) {
    return prefix.substr(0, prefix.size() - 1);  // "obs." -> "obs"
  }
  [[noreturn]] void Error(const std::string& path, const char* expected) const {
    Fail(source_ + ": " + path + ": expected " + expected);
  }
  [[noreturn]] void Error(const std::string& path, const char* expected, const json& got) const {
    Fail(source_ + ": " + path + ": expected " + expected + ", got " + got.type_name() + " " +
         got.dump());
  }

  const json& j_;
  std::string source_;
  std::string prefix_;
  std::vector<std::string> seen_;
};

// The field table: JSON layout = struct layout, in declaration order. ToJson and FromJson both
// walk it, so that the two cannot disagree about a name, a type or the order (the struct, this
// table and ValidateTrainConfig's checks are the only places a field is spelled).
using FieldTarget = std::variant<Method*, ObsConfig*, int*, std::uint64_t*, long long*, double*,
                                 float*, bool*, std::string*, std::vector<int>*>;

struct Field {
  const char* key;
  FieldTarget target;
};

std::vector<Field> ObsFields(ObsConfig& o) {
  return {{"j_robots", &o.j_robots},
          {"k_objects", &o.k_objects},
          {"pos_scale", &o.pos_scale},
          {"near_m", &o.near_m},
          {"approach_bonus", &o.approach_bonus},
          {"push_shaping", &o.push_shaping},
          {"delivery_bonus", &o.delivery_bonus}};
}

std::vector<Field> Fields(TrainConfig& c) {
  return {{"method", &c.method},
          {"obs", &c.obs},
          {"k_phi", &c.k_phi},
          {"actor_hidden", &c.actor_hidden},
          {"lstm_size", &c.lstm_size},
          {"critic_hidden", &c.critic_hidden},
          {"num_envs", &c.num_envs},
          {"seed", &c.seed},
          {"lr", &c.lr},
          {"adam_eps", &c.adam_eps},
          {"epochs", &c.epochs},
          {"minibatches", &c.minibatches},
          {"clip", &c.clip},
          {"value_clip", &c.value_clip},
          {"gamma", &c.gamma},
          {"gae_lambda", &c.gae_lambda},
          {"entropy_coef", &c.entropy_coef},
          {"value_coef", &c.value_coef},
          {"huber_delta", &c.huber_delta},
          {"max_grad_norm", &c.max_grad_norm},
          {"chunk_length", &c.chunk_length},
          {"value_norm", &c.value_norm},
          {"bootstrap_time_limit", &c.bootstrap_time_limit},
          {"total_env_steps", &c.total_env_steps},
          {"torch_threads", &c.torch_threads},
          {"sim_threads", &c.sim_threads},
          {"checkpoint_every", &c.checkpoint_every},
          {"init_lower_from", &c.init_lower_from},
          {"init_from", &c.init_from},
          {"imitation_iterations", &c.imitation_iterations},
          {"shield", &c.shield},
          {"shield_penalty", &c.shield_penalty}};
}

nlohmann::ordered_json WriteFields(const std::vector<Field>& fields) {
  // ordered_json keeps the table's order, so the saved file reads like the header.
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const Field& f : fields) {
    std::visit(
        [&](auto* v) {
          using T = std::remove_pointer_t<decltype(v)>;
          if constexpr (std::is_same_v<T, Method>) {
            j[f.key] = std::string(ToString(*v));
          } else if constexpr (std::is_same_v<T, ObsConfig>) {
            j[f.key] = WriteFields(ObsFields(*v));
          } else if constexpr (std::is_same_v<T, float>) {
            j[f.key] = FloatJson(*v);
          } else {
            j[f.key] = *v;
          }
        },
        f.target);
  }
  return j;
}

void ReadFields(Reader& r, const std::vector<Field>& fields, const std::string& source) {
  for (const Field& f : fields) {
    std::visit(
        [&](auto* v) {
          using T = std::remove_pointer_t<decltype(v)>;
          if constexpr (std::is_same_v<T, Method>) {
            r.ReadMethod(f.key, *v);
          } else if constexpr (std::is_same_v<T, ObsConfig>) {
            if (const json* obs = r.Find(f.key)) {
              Reader o(*obs, source, std::string(f.key) + ".");
              ReadFields(o, ObsFields(*v), source);
              o.Finish();
            }
          } else if constexpr (std::is_same_v<T, double>) {
            r.ReadDouble(f.key, *v);
          } else if constexpr (std::is_same_v<T, float>) {
            r.ReadFloat(f.key, *v);
          } else if constexpr (std::is_same_v<T, bool>) {
            r.ReadBool(f.key, *v);
          } else if constexpr (std::is_same_v<T, std::string>) {
            r.ReadString(f.key, *v);
          } else if constexpr (std::is_same_v<T, std::vector<int>>) {
            r.ReadIntList(f.key, *v);
          } else {
            r.ReadInt(f.key, *v);
          }
        },
        f.target);
  }
}

// Finds the first key that appears twice in one object (nlohmann's parser keeps the last
// silently): a SAX pass before the DOM parse.
class DuplicateKeys : public nlohmann::json_sax<json> {
 public:
  std::string duplicate;  ///< "obs.k_objects", or empty

  bool null() override { return Value(); }
  bool boolean(bool) override { return Value(); }
  bool number_integer(number_integer_t) override { return Value(); }
  bool number_unsigned(number_unsigned_t) override { return Value(); }
  bool number_float(number_float_t, const string_t&) override { return Value(); }
  bool string(string_t&) override { return Value(); }
  bool binary(binary_t&) override { return Value(); }
  bool start_object(std::size_t) override {
    std::string prefix = objects_.empty() ? "" : objects_.back().prefix + pending_ + ".";
    if (!objects_.empty() && in_array_.back()) prefix = objects_.back().prefix;
    objects_.push_back({std::move(prefix), {}});
    in_array_.push_back(false);
    return true;
  }
  bool key(string_t& k) override {
    std::vector<std::string>& keys = objects_.back().keys;
    for (const std::string& seen : keys) {
      if (seen == k) {
        duplicate = objects_.back().prefix + k;
        return false;  // stops the parse
      }
    }
    keys.push_back(k);
    pending_ = k;
    return true;
  }
  bool end_object() override {
    objects_.pop_back();
    in_array_.pop_back();
    return true;
  }
  bool start_array(std::size_t) override {
    in_array_.push_back(true);
    return true;
  }
  bool end_array() override {
    in_array_.pop_back();
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;  // the DOM parse reports it
  }

 private:
  bool Value() { return true; }
  struct Object {
    std::string prefix;
    std::vector<std::string> keys;
  };
  std::vector<Object> objects_;
  std::vector<bool> in_array_;
  std::string pending_;
};

}  // namespace

std::string_view ToString(Method m) {
  switch (m) {
    case Method::kTihdp: return "tihdp";
    case Method::kTihdpNoCom: return "tihdp-nocom";
    case Method::kLocal: return "local";
    case Method::kGlobal: return "global";
  }
  return "?";
}

Method ParseMethod(std::string_view s) {
  std::string known;
  for (const Method m : kMethods) {
    if (s == ToString(m)) return m;
    known += known.empty() ? "" : ", ";
    known += ToString(m);
  }
  Fail("unknown method \"" + std::string(s) + "\" (known: " + known + ")");
}

void ValidateTrainConfig(const TrainConfig& c) {
  ValidateObsConfig(c.obs);
  Open01("k_phi", c.k_phi);
  Layers("actor_hidden", c.actor_hidden);
  IntRange("lstm_size", c.lstm_size, 1, 4096);
  Layers("critic_hidden", c.critic_hidden);
  IntRange("num_envs", c.num_envs, 1, 65536);
  Positive("lr", c.lr);
  Positive("adam_eps", c.adam_eps);
  // Upper bounds keep an iteration finite in time and memory (the trainer draws one
  // permutation per epoch up front; 10^9 epochs grew to 24 GB and ignored SIGTERM).
  IntRange("epochs", c.epochs, 1, kMaxEpochs);
  // The trainer splits a rollout into minibatches by environment.
  if (c.minibatches < 1 || c.minibatches > c.num_envs) {
    Fail("minibatches = " + std::to_string(c.minibatches) + ": must be in [1, num_envs = " +
         std::to_string(c.num_envs) + "] (at least one episode's chunks of every robot per minibatch)");
  }
  Open01("clip", c.clip);
  Positive("value_clip", c.value_clip);
  Closed01("gamma", c.gamma);
  Closed01("gae_lambda", c.gae_lambda);
  NonNegative("entropy_coef", c.entropy_coef);
  Positive("value_coef", c.value_coef);
  Positive("huber_delta", c.huber_delta);
  Positive("max_grad_norm", c.max_grad_norm);
  IntRange("chunk_length", c.chunk_length, 1, 100000);
  IntRange("total_env_steps", c.total_env_steps, 1, kMaxTotalEnvSteps);
  IntRange("torch_threads", c.torch_threads, 1, 256);
  IntRange("sim_threads", c.sim_threads, 1, 256);
  IntRange("checkpoint_every", c.checkpoint_every, 1, 1000000000);
  IntRange("imitation_iterations", c.imitation_iterations, 0, 1000000000);
  NonNegative("shield_penalty", c.shield_penalty);
  if (c.shield_penalty > 0 && !c.shield) {
    Fail("shield_penalty = " + Num(c.shield_penalty) +
         " without shield: the penalty is on the shield's interventions (set shield true)");
  }
  if (c.imitation_iterations > 0 && c.method != Method::kTihdp && c.method != Method::kTihdpNoCom) {
    Fail("imitation_iterations = " + std::to_string(c.imitation_iterations) + " with method " +
         std::string(ToString(c.method)) +
         ": the scripted prioritized team acts in the TIHDP action space only (tihdp, "
         "tihdp-nocom)");
  }
}

std::string TrainConfigToJson(const TrainConfig& c) {
  TrainConfig copy = c;  // the table points into a config it may write through
  return WriteFields(Fields(copy)).dump(2) + "\n";
}

TrainConfig ReadTrainConfigJson(std::string_view text, std::string_view source) {
  const std::string src(source);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    Fail(src + ": invalid JSON: " + e.what());
  }
  DuplicateKeys dup;
  json::sax_parse(text, &dup);
  if (!dup.duplicate.empty()) Fail(src + ": duplicate key \"" + dup.duplicate + "\"");
  TrainConfig c;
  Reader r(j, src, "");
  ReadFields(r, Fields(c), src);
  r.Finish();
  return c;
}

TrainConfig TrainConfigFromJson(std::string_view text, std::string_view source) {
  TrainConfig c = ReadTrainConfigJson(text, source);
  try {
    ValidateTrainConfig(c);
  } catch (const std::invalid_argument& e) {
    Fail(std::string(source) + ": " + e.what());
  }
  return c;
}

}  // namespace policy
