#pragma once
// The learned networks and the pieces of the PPO loss (libtorch). Included only by the torch
// translation units of policy/learned/ (networks.cpp, trainer.cpp, learned_team.cpp): never
// from a header that other folders include.
//
// Actor (both layers, MAPPO's MLP base): LayerNorm on the input, then per hidden layer
// Linear -> ReLU -> LayerNorm (Table II: [256, 128, 64]); the higher actor adds an LSTM cell
// (Table II "with LSTM") whose state is reset where an episode starts; a linear head gives the
// logits. Orthogonal initialization (gain sqrt(2) for hidden layers, 0.01 for the policy head,
// 1 for the value head), zero biases, as in MAPPO.
// Critic: the same MLP base on the centralized state, a linear value head.
#include <torch/torch.h>

#include <string>
#include <vector>

namespace policy::nets {

struct MlpImpl : torch::nn::Module {
  MlpImpl(int in, const std::vector<int>& hidden);
  torch::Tensor forward(torch::Tensor x);
  torch::nn::LayerNorm input_norm{nullptr};
  torch::nn::ModuleList layers;  // Linear, LayerNorm, Linear, LayerNorm, ...
  int out_features = 0;
};
TORCH_MODULE(Mlp);

/// Recurrent state of a batch of rows: h, c of shape [B, H] (H = 0: no LSTM, undefined tensors).
struct LstmState {
  torch::Tensor h, c;
};

struct ActorImpl : torch::nn::Module {
  /// @param lstm_size 0 for a feed-forward actor (the lower layer).
  ActorImpl(int in, const std::vector<int>& hidden, int lstm_size, int outputs);
  /// One step: x [B, in]; `starts` [B] is 1 where an episode starts (state reset to 0 first).
  /// Returns logits [B, outputs] and updates `state` (if recurrent).
  torch::Tensor Step(torch::Tensor x, torch::Tensor starts, LstmState& state);
  /// A chunk: x [L, B, in], starts [L, B], state at the chunk start -> logits [L, B, outputs].
  torch::Tensor Sequence(torch::Tensor x, torch::Tensor starts, LstmState state);
  LstmState Zero(int64_t rows) const;
  bool recurrent() const { return lstm_size > 0; }

  Mlp base{nullptr};
  torch::nn::LSTMCell lstm{nullptr};
  torch::nn::Linear head{nullptr};
  int lstm_size = 0;
};
TORCH_MODULE(Actor);

struct CriticImpl : torch::nn::Module {
  CriticImpl(int in, const std::vector<int>& hidden);
  torch::Tensor forward(torch::Tensor x);  ///< [B, in] -> [B]
  Mlp base{nullptr};
  torch::nn::Linear head{nullptr};
};
TORCH_MODULE(Critic);

/// Log-probability and entropy of actions under masked heads.
/// Bernoulli: logits/mask [B, A], actions [B, A] in {0, 1}; masked outputs count for nothing.
/// Categorical: logits/mask [B, A], actions [B, 1]; masked categories have probability 0.
struct Dist {
  torch::Tensor log_prob;  ///< [B]
  torch::Tensor entropy;   ///< [B]
};
Dist Evaluate(bool bernoulli, const torch::Tensor& logits, const torch::Tensor& mask,
              const torch::Tensor& actions);
/// Categorical: the probabilities [B, A] of logits/mask [B, A] (masked categories 0), as
/// Evaluate and Sample use them.
torch::Tensor CategoricalProbabilities(const torch::Tensor& logits, const torch::Tensor& mask);
/// Samples actions ([B, A] bits or [B, 1] index), or takes the mode if `deterministic`.
torch::Tensor Sample(bool bernoulli, const torch::Tensor& logits, const torch::Tensor& mask,
                     bool deterministic, torch::Generator& gen);

/// PPO's clipped surrogate (to minimize), the mean over all rows, with its diagnostics.
struct PolicyLoss {
  torch::Tensor loss;
  double clip_fraction = 0;
  double approx_kl = 0;  ///< E[(r - 1) - log r] (Schulman's low-variance estimator).
};
PolicyLoss ClippedSurrogate(const torch::Tensor& new_log_prob, const torch::Tensor& old_log_prob,
                            const torch::Tensor& advantages, double clip);
/// MAPPO's value loss: Huber(delta) of the clipped and unclipped errors, the larger of the two.
torch::Tensor ClippedValueLoss(const torch::Tensor& values, const torch::Tensor& old_values,
                               const torch::Tensor& targets, double clip, double huber_delta);

/// Orthogonal weights with `gain`, zero bias.
void InitLinear(torch::nn::Linear& layer, double gain);

}  // namespace policy::nets

#include "policy/learned/policy_file.h"
#include "policy/learned/torch_backend/entry_points.h"

namespace policy::nets {

struct PolicyNetworks {
  Actor hi{nullptr};
  Actor lo{nullptr};
};
/// Fresh actors with the shapes of `info` (higher: LSTM of config.lstm_size).
PolicyNetworks BuildActors(const PolicyInfo& info);
/// Adds "format", "info", "actor_hi", "actor_lo" to `archive`.
void WritePolicy(torch::serialize::OutputArchive& archive, const PolicyInfo& info,
                 const PolicyNetworks& nets);
/// Loads a policy file (or the policy part of a checkpoint: `kind` "checkpoint" names it so in
/// messages): checks the format, reads the info, builds actors of the stated shapes and loads
/// their parameters. @throws std::runtime_error "KIND 'P': ..." naming what differs.
PolicyNetworks ReadPolicy(const std::filesystem::path& path, PolicyInfo& info,
                          const char* kind = "policy file");
/// module.load(archive), then a check that every parameter kept the shape the module was built
/// with (torch's load silently takes the file's) and that every weight is finite (CheckFinite). @throws std::runtime_error "WHAT: KEY does
/// not match the architecture ...: parameter P is [..], expected [..]".
void LoadChecked(torch::nn::Module& module, torch::serialize::InputArchive& archive,
                 const std::string& what, const std::string& key);
/// @throws std::runtime_error "WHAT: KEY parameter P holds N NaN of its M values ..." for the
/// first parameter or buffer of `module` that holds a NaN or an infinity (LoadChecked ends with it).
void CheckFinite(const torch::nn::Module& module, const std::string& what, const std::string& key);
/// The actors of a policy loaded by torch_backend::LoadPolicy, or nullptr for a LoadedPolicy
/// this backend did not make.
const PolicyNetworks* NetworksOf(const LoadedPolicy& policy);
/// Fresh actors of `info`'s shapes holding copies of `from`'s weights (no file is read).
PolicyNetworks CopyActors(const PolicyInfo& info, const PolicyNetworks& from);
/// Saves `archive` to `path` through a temporary file in the same folder and a rename.
void SaveArchiveAtomically(torch::serialize::OutputArchive& archive,
                           const std::filesystem::path& path);

}  // namespace policy::nets
