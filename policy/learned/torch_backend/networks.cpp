// The networks, their action distributions, the PPO loss pieces and policy files (nets.h).
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <stdexcept>

#include "policy/learned/hierarchy.h"
#include "policy/learned/torch_backend/nets.h"
#include "sim/actions.h"

namespace policy::nets {

void InitLinear(torch::nn::Linear& layer, double gain) {
  torch::NoGradGuard no_grad;
  torch::nn::init::orthogonal_(layer->weight, gain);
  torch::nn::init::zeros_(layer->bias);
}

MlpImpl::MlpImpl(int in, const std::vector<int>& hidden) {
  if (in < 1 || hidden.empty()) throw std::invalid_argument("Mlp: needs inputs and >= 1 layer");
  input_norm = register_module("input_norm", torch::nn::LayerNorm(
                                                 torch::nn::LayerNormOptions({in})));
  layers = register_module("layers", torch::nn::ModuleList());
  int width = in;
  for (int h : hidden) {
    torch::nn::Linear lin(width, h);
    InitLinear(lin, std::sqrt(2.0));
    layers->push_back(lin);
    layers->push_back(torch::nn::LayerNorm(torch::nn::LayerNormOptions({h})));
    width = h;
  }
  out_features = width;
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  x = input_norm->forward(x);
  for (std::size_t i = 0; i < layers->size(); i += 2) {
    x = torch::relu(layers[i]->as<torch::nn::Linear>()->forward(x));
    x = layers[i + 1]->as<torch::nn::LayerNorm>()->forward(x);
  }
  return x;
}

ActorImpl::ActorImpl(int in, const std::vector<int>& hidden, int lstm, int outputs)
    : lstm_size(lstm) {
  base = register_module("base", Mlp(in, hidden));
  int width = base->out_features;
  if (lstm_size > 0) {
    this->lstm = register_module("lstm", torch::nn::LSTMCell(width, lstm_size));
    torch::NoGradGuard no_grad;
    for (auto& p : this->lstm->named_parameters()) {
      if (p.key().find("weight") != std::string::npos) {
        torch::nn::init::orthogonal_(p.value());
      } else {
        torch::nn::init::zeros_(p.value());
      }
    }
    width = lstm_size;
  }
  head = register_module("head", torch::nn::Linear(width, outputs));
  InitLinear(head, 0.01);
}

LstmState ActorImpl::Zero(int64_t rows) const {
  if (lstm_size == 0) return {};
  return {torch::zeros({rows, lstm_size}), torch::zeros({rows, lstm_size})};
}

torch::Tensor ActorImpl::Step(torch::Tensor x, torch::Tensor starts, LstmState& state) {
  torch::Tensor f = base->forward(x);
  if (lstm_size > 0) {
    const torch::Tensor keep = (1.0f - starts).unsqueeze(1);
    auto hc = lstm->forward(f, std::make_tuple(state.h * keep, state.c * keep));
    state.h = std::get<0>(hc);
    state.c = std::get<1>(hc);
    f = state.h;
  }
  return head->forward(f);
}

torch::Tensor ActorImpl::Sequence(torch::Tensor x, torch::Tensor starts, LstmState state) {
  const int64_t L = x.size(0), B = x.size(1);
  // The MLP base runs on all L * B rows at once; only the LSTM steps through time.
  torch::Tensor f = base->forward(x.reshape({L * B, x.size(2)})).reshape({L, B, -1});
  if (lstm_size == 0) return head->forward(f);
  std::vector<torch::Tensor> outs;
  outs.reserve(L);
  for (int64_t t = 0; t < L; ++t) {
    const torch::Tensor keep = (1.0f - starts[t]).unsqueeze(1);
    auto hc = lstm->forward(f[t], std::make_tuple(state.h * keep, state.c * keep));
    state.h = std::get<0>(hc);
    state.c = std::get<1>(hc);
    outs.push_back(state.h);
  }
  return head->forward(torch::stack(outs));
}

CriticImpl::CriticImpl(int in, const std::vector<int>& hidden) {
  base = register_module("base", Mlp(in, hidden));
  head = register_module("head", torch::nn::Linear(base->out_features, 1));
  InitLinear(head, 1.0);
}

torch::Tensor CriticImpl::forward(torch::Tensor x) {
  return head->forward(base->forward(x)).squeeze(-1);
}

namespace {

// Masked categories get a logit so low that their probability is 0.
torch::Tensor MaskedLogits(const torch::Tensor& logits, const torch::Tensor& mask) {
  return logits.masked_fill(mask <= 0, -1e9);
}

}  // namespace

Dist Evaluate(bool bernoulli, const torch::Tensor& logits, const torch::Tensor& mask,
              const torch::Tensor& actions) {
  if (bernoulli) {
    const torch::Tensor lp1 = torch::nn::functional::logsigmoid(logits);
    const torch::Tensor lp0 = torch::nn::functional::logsigmoid(-logits);
    const torch::Tensor a = actions.to(torch::kFloat);
    const torch::Tensor lp = (a * lp1 + (1 - a) * lp0) * mask;
    const torch::Tensor p1 = torch::sigmoid(logits);
    const torch::Tensor ent = -(p1 * lp1 + (1 - p1) * lp0) * mask;
    return {lp.sum(-1), ent.sum(-1)};
  }
  const torch::Tensor logp = torch::log_softmax(MaskedLogits(logits, mask), -1);
  const torch::Tensor lp = logp.gather(-1, actions.to(torch::kLong)).squeeze(-1);
  const torch::Tensor ent = -(logp.exp() * logp * mask).sum(-1);
  return {lp, ent};
}

torch::Tensor Sample(bool bernoulli, const torch::Tensor& logits, const torch::Tensor& mask,
                     bool deterministic, torch::Generator& gen) {
  torch::NoGradGuard no_grad;
  if (bernoulli) {
    const torch::Tensor p = torch::sigmoid(logits);
    torch::Tensor a = deterministic ? (p > 0.5).to(torch::kFloat) : torch::bernoulli(p, gen);
    return (a * (mask > 0)).to(torch::kInt);
  }
  if (deterministic) return MaskedLogits(logits, mask).argmax(-1, true).to(torch::kInt);
  return torch::multinomial(CategoricalProbabilities(logits, mask), 1, false, gen)
      .to(torch::kInt);
}

torch::Tensor CategoricalProbabilities(const torch::Tensor& logits, const torch::Tensor& mask) {
  return torch::softmax(MaskedLogits(logits, mask), -1);
}

PolicyLoss ClippedSurrogate(const torch::Tensor& new_log_prob, const torch::Tensor& old_log_prob,
                            const torch::Tensor& advantages, double clip) {
  const torch::Tensor log_ratio = new_log_prob - old_log_prob;
  const torch::Tensor ratio = log_ratio.exp();
  const torch::Tensor s1 = ratio * advantages;
  const torch::Tensor s2 = torch::clamp(ratio, 1 - clip, 1 + clip) * advantages;
  PolicyLoss out;
  out.loss = -torch::min(s1, s2).mean();
  torch::NoGradGuard no_grad;
  out.clip_fraction = ((ratio - 1).abs() > clip).to(torch::kFloat).mean().item<double>();
  out.approx_kl = ((ratio - 1) - log_ratio).mean().item<double>();
  return out;
}

torch::Tensor ClippedValueLoss(const torch::Tensor& values, const torch::Tensor& old_values,
                               const torch::Tensor& targets, double clip, double huber_delta) {
  const torch::Tensor clipped = old_values + torch::clamp(values - old_values, -clip, clip);
  auto huber = [&](const torch::Tensor& err) {
    const torch::Tensor a = err.abs();
    return torch::where(a <= huber_delta, 0.5 * err * err, huber_delta * (a - 0.5 * huber_delta));
  };
  return torch::max(huber(targets - clipped), huber(targets - values)).mean();
}

}  // namespace policy::nets

// ---- Policy files ----------------------------------------------------------------------------

namespace policy {

namespace {

std::string ReadString(torch::serialize::InputArchive& archive, const std::string& key,
                       const std::string& what) {
  c10::IValue v;
  if (!archive.try_read(key, v) || !v.isString()) {
    throw std::runtime_error(what + ": no '" + key + "' entry (not a TIHDP policy file?)");
  }
  return v.toStringRef();
}

void CheckShapes(const PolicyInfo& info, const std::string& what) {
  if (info.num_robots < 1 || info.num_objects < 1) {
    throw std::runtime_error(what + ": num_robots and num_objects must be >= 1");
  }
  const PolicyInfo want = ExpectedShapes(info.config, info.num_robots, info.num_objects);
  auto check = [&](const char* field, int have, int expected) {
    if (have != expected) {
      throw std::runtime_error(what + ": " + field + " = " + std::to_string(have) +
                               ", but method '" + std::string(ToString(info.config.method)) +
                               "' with this build's observations has " + std::to_string(expected) +
                               " (written by another version of the toolkit?)");
    }
  };
  check("higher_obs", info.higher_obs, want.higher_obs);
  check("higher_outputs", info.higher_outputs, want.higher_outputs);
  check("lower_obs", info.lower_obs, want.lower_obs);
  check("lower_outputs", info.lower_outputs, want.lower_outputs);
}

// The archive of a policy or checkpoint file with its format and description checked, the
// actors not yet read. @throws std::runtime_error "policy file 'P': ..." (`what`).
torch::serialize::InputArchive OpenPolicyArchive(const std::filesystem::path& path,
                                                 const std::string& what, PolicyInfo& info) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw std::runtime_error(what + ": is a directory, not a file (a run folder? its policy is " +
                             (path / "policy.pt").string() + ")");
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::runtime_error(what + ": no such file");
  }
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path.string());
  } catch (const c10::Error& e) {
    throw std::runtime_error(what + ": not a torch archive (" +
                             std::string(e.what_without_backtrace()) + ")");
  }
  const std::string format = ReadString(archive, "format", what);
  if (format != kPolicyFormat) {
    throw std::runtime_error(what + ": format '" + format + "', expected '" + kPolicyFormat + "'");
  }
  info = PolicyInfoFromJson(ReadString(archive, "info", what), what);
  CheckShapes(info, what);
  return archive;
}

std::string PolicyWhat(const std::filesystem::path& path) {
  return "policy file '" + path.string() + "'";
}

// A loaded policy file (loaded_policy.h): its actors, never changed after loading. Teams copy
// the weights into actors of their own (CopyActors), so that no team's eval()/forward touches
// another's modules on another thread.
class TorchLoadedPolicy final : public LoadedPolicy {
 public:
  TorchLoadedPolicy(std::string file, PolicyInfo info, nets::PolicyNetworks nets)
      : LoadedPolicy(std::move(file), std::move(info)), nets_(std::move(nets)) {}
  const nets::PolicyNetworks& networks() const { return nets_; }

 private:
  nets::PolicyNetworks nets_;
};

}  // namespace

PolicyInfo torch_backend::ReadPolicyInfo(const std::filesystem::path& path) {
  PolicyInfo info;
  OpenPolicyArchive(path, PolicyWhat(path), info);  // the description only, not the actors
  return info;
}

std::shared_ptr<const LoadedPolicy> torch_backend::LoadPolicy(const std::filesystem::path& path) {
  PolicyInfo info;
  nets::PolicyNetworks n;
  try {
    n = nets::ReadPolicy(path, info);
  } catch (const c10::Error& e) {
    throw std::runtime_error(PolicyWhat(path) + ": malformed (" +
                             std::string(e.what_without_backtrace()) + ")");
  }
  return std::make_shared<const TorchLoadedPolicy>(path.string(), std::move(info), std::move(n));
}

namespace nets {

const PolicyNetworks* NetworksOf(const LoadedPolicy& policy) {
  const auto* p = dynamic_cast<const TorchLoadedPolicy*>(&policy);
  return p != nullptr ? &p->networks() : nullptr;
}

PolicyNetworks CopyActors(const PolicyInfo& info, const PolicyNetworks& from) {
  PolicyNetworks to = BuildActors(info);
  torch::NoGradGuard no_grad;
  const std::pair<const Actor*, Actor*> pairs[] = {{&from.hi, &to.hi}, {&from.lo, &to.lo}};
  for (const auto& [src, dst] : pairs) {
    const auto s_params = (*src)->named_parameters();
    for (auto& p : (*dst)->named_parameters()) p.value().copy_(s_params[p.key()]);
    const auto s_buffers = (*src)->named_buffers();
    for (auto& b : (*dst)->named_buffers()) b.value().copy_(s_buffers[b.key()]);
  }
  return to;
}


PolicyNetworks BuildActors(const PolicyInfo& info) {
  const TrainConfig& c = info.config;
  PolicyNetworks n;
  n.hi = Actor(info.higher_obs, c.actor_hidden, c.lstm_size, info.higher_outputs);
  n.lo = Actor(info.lower_obs, c.actor_hidden, 0, info.lower_outputs);
  return n;
}

void WritePolicy(torch::serialize::OutputArchive& archive, const PolicyInfo& info,
                 const PolicyNetworks& nets) {
  archive.write("format", c10::IValue(std::string(kPolicyFormat)));
  archive.write("info", c10::IValue(PolicyInfoToJson(info)));
  torch::serialize::OutputArchive hi, lo;
  nets.hi->save(hi);
  nets.lo->save(lo);
  archive.write("actor_hi", hi);
  archive.write("actor_lo", lo);
}

void LoadChecked(torch::nn::Module& module, torch::serialize::InputArchive& archive,
                 const std::string& what, const std::string& key) {
  // Module::load replaces a parameter's tensor with the file's whatever its shape
  // (Tensor::set_), so shapes are compared against the architecture built from the description.
  std::vector<std::pair<std::string, std::vector<int64_t>>> want;
  for (const auto& p : module.named_parameters()) want.emplace_back(p.key(), p.value().sizes().vec());
  try {
    module.load(archive);
  } catch (const c10::Error& e) {
    throw std::runtime_error(what + ": " + key + " does not match the architecture in its " +
                             "description (" + std::string(e.what_without_backtrace()) + ")");
  }
  const auto got = module.named_parameters();
  auto str = [](const std::vector<int64_t>& v) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + std::to_string(v[i]);
    return out + "]";
  };
  for (const auto& [name, shape] : want) {
    const torch::Tensor* t = got.find(name);
    if (t == nullptr || t->sizes().vec() != shape) {
      throw std::runtime_error(what + ": " + key + " does not match the architecture in its " +
                               "description: parameter " + name + " is " +
                               (t ? str(t->sizes().vec()) : "missing") + ", expected " +
                               str(shape));
    }
  }
  CheckFinite(module, what, key);
}

void CheckFinite(const torch::nn::Module& module, const std::string& what,
                 const std::string& key) {
  // A diverged run's NaN weights would act (NaN logits give a plausible-looking most likely
  // action, and break sampling mid-run): refused here, when the file is read.
  torch::NoGradGuard no_grad;
  auto check = [&](const char* kind, const std::string& name, const torch::Tensor& t) {
    if (!t.is_floating_point() || t.isfinite().all().item<bool>()) return;
    const auto nan = t.isnan().sum().item<std::int64_t>();
    const auto inf = t.isinf().sum().item<std::int64_t>();
    std::string held;
    if (nan > 0) held = std::to_string(nan) + " NaN";
    if (inf > 0) held += (held.empty() ? "" : " and ") + std::to_string(inf) + " infinite";
    throw std::runtime_error(what + ": " + key + " " + kind + " " + name + " holds " + held +
                             " of its " + std::to_string(t.numel()) +
                             " values (weights must be finite: a diverged training run?)");
  };
  for (const auto& p : module.named_parameters()) check("parameter", p.key(), p.value());
  for (const auto& b : module.named_buffers()) check("buffer", b.key(), b.value());
}

PolicyNetworks ReadPolicy(const std::filesystem::path& path, PolicyInfo& info, const char* kind) {
  const std::string what = std::string(kind) + " '" + path.string() + "'";
  torch::serialize::InputArchive archive = OpenPolicyArchive(path, what, info);
  PolicyNetworks n = BuildActors(info);
  const std::pair<const char*, Actor*> parts[] = {{"actor_hi", &n.hi}, {"actor_lo", &n.lo}};
  for (const auto& [key, actor] : parts) {
    torch::serialize::InputArchive sub;
    if (!archive.try_read(key, sub)) throw std::runtime_error(what + ": no '" + key + "' entry");
    LoadChecked(**actor, sub, what, key);
  }
  return n;
}

void SaveArchiveAtomically(torch::serialize::OutputArchive& archive,
                           const std::filesystem::path& path) {
  const std::filesystem::path tmp =
      path.parent_path() / ("." + path.filename().string() + ".tmp" + std::to_string(getpid()));
  try {
    archive.save_to(tmp.string());
  } catch (const c10::Error& e) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot write '" + path.string() + "': " +
                             e.what_without_backtrace());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot write '" + path.string() + "': " + ec.message());
  }
}

}  // namespace nets
}  // namespace policy
