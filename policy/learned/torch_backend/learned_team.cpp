#include "policy/learned/learned_team.h"

#include <stdexcept>

#include "policy/learned/hierarchy.h"
#include "policy/learned/torch_backend/nets.h"
#include "policy/learned/policy_file.h"
#include "policy/learned/sampling.h"

namespace policy {
namespace {

class LearnedTeam final : public TeamPolicy {
 public:
  LearnedTeam(const TeamSpec& spec, const model::Model& model, int num_envs,
              nets::PolicyNetworks nets, const PolicyInfo& info)
      : info_(info),
        nets_(std::move(nets)),
        hier_(info.config.method, info.config.obs, spec.priority, num_envs, model.num_robots,
              model.num_objects),
        N_(model.num_robots),
        hi_obs_(torch::zeros({std::int64_t(num_envs) * N_, info.higher_obs})),
        hi_mask_(torch::zeros({std::int64_t(num_envs) * N_, info.higher_outputs})),
        lo_obs_(torch::zeros({std::int64_t(num_envs) * N_, info.lower_obs})),
        lo_mask_(torch::ones({std::int64_t(num_envs) * N_, info.lower_outputs})),
        starts_(torch::ones({std::int64_t(num_envs) * N_})),
        gen_(at::detail::createCPUGenerator(0)),
        streams_(num_envs, spec.seed) {
    nets_.hi->eval();
    nets_.lo->eval();
    lstm_ = nets_.hi->Zero(std::int64_t(num_envs) * N_);
  }

  std::string name() const override { return "learned"; }  // the method: PolicyInfo

  void OnEpisodeStart(const model::Model&, const sim::BatchState& state,
                      std::span<const int> envs) override {
    hier_.Reset(state, envs);
    float* s = starts_.data_ptr<float>();
    for (int e : envs) {
      for (int i = 0; i < N_; ++i) s[e * N_ + i] = 1.0f;
      streams_.Reset(e, state.episode_seed(e));
    }
  }

  void Act(const model::Model& model, const sim::BatchState& state,
           sim::Actions& actions) override {
    torch::NoGradGuard no_grad;
    const std::int64_t rows = std::int64_t(state.num_envs()) * N_;
    if (rows > hi_obs_.size(0)) {
      throw std::logic_error("LearnedTeam: built for fewer environments than the batch has");
    }
    torch::Tensor o_hi = hi_obs_.slice(0, 0, rows), m_hi = hi_mask_.slice(0, 0, rows);
    hier_.BuildHigher(model, state, {o_hi.data_ptr<float>(), std::size_t(o_hi.numel())},
                      {m_hi.data_ptr<float>(), std::size_t(m_hi.numel())});
    nets::LstmState s{lstm_.h.slice(0, 0, rows), lstm_.c.slice(0, 0, rows)};
    const bool bern = HigherIsBernoulli(info_.config.method);
    const torch::Tensor lg = nets_.hi->Step(o_hi, starts_.slice(0, 0, rows), s);
    lstm_.h.slice(0, 0, rows).copy_(s.h);
    lstm_.c.slice(0, 0, rows).copy_(s.c);
    starts_.slice(0, 0, rows).zero_();
    torch::Tensor a_hi = nets::Sample(bern, lg, m_hi, true, gen_).contiguous();
    hier_.Apply(state, {a_hi.data_ptr<int>(), std::size_t(a_hi.numel())});
    torch::Tensor o_lo = lo_obs_.slice(0, 0, rows);
    hier_.BuildLower(model, state, {o_lo.data_ptr<float>(), std::size_t(o_lo.numel())});
    nets::LstmState none;
    const torch::Tensor lg_lo = nets_.lo->Step(o_lo, starts_.slice(0, 0, rows), none);
    // Robot control samples its command as in training (learned_team.h says why), from the
    // env's episode stream, robot by robot.
    const torch::Tensor probs =
        nets::CategoricalProbabilities(lg_lo, lo_mask_.slice(0, 0, rows)).contiguous();
    const float* p = probs.data_ptr<float>();
    const auto width = static_cast<std::size_t>(probs.size(1));
    for (int e = 0; e < state.num_envs(); ++e) {
      for (int i = 0; i < N_; ++i) {
        const float* row = p + (static_cast<std::size_t>(e) * N_ + i) * width;
        actions.SetDiscrete(e, i, streams_.Draw(e, {row, width}));
      }
    }
  }

  int Target(int env, int robot) const override { return hier_.target(env, robot); }
  bool HasInternals() const override { return HigherIsBernoulli(info_.config.method); }
  void GetInternals(int env, int robot, policy::RobotInternals& out) const override {
    out = policy::RobotInternals{};
    out.target = hier_.target(env, robot);
    if (!HasInternals()) return;
    const auto phi = hier_.phi(env, robot);
    out.priority.assign(phi.begin(), phi.end());
    out.alpha = hier_.alpha(env, robot);
    out.beta = hier_.beta(env, robot);
    out.c = hier_.commands(env, robot);
  }

 private:
  PolicyInfo info_;
  nets::PolicyNetworks nets_;
  Hierarchy hier_;
  int N_;
  torch::Tensor hi_obs_, hi_mask_, lo_obs_, lo_mask_, starts_;
  nets::LstmState lstm_;
  torch::Generator gen_;  // unused by the higher layer's most likely actions; Sample needs one
  ActionStreams streams_;  // the lower layer's draws, one stream per env and episode
};

}  // namespace

std::unique_ptr<TeamPolicy> torch_backend::MakeLearnedTeam(const TeamSpec& spec,
                                                           const model::Model& model,
                                                           int num_envs) {
  PolicyInfo info;
  nets::PolicyNetworks nets;
  if (spec.policy != nullptr) {
    // Loaded once by the caller (loaded_policy.h): the weights are copied, the file not opened.
    const nets::PolicyNetworks* loaded = nets::NetworksOf(*spec.policy);
    if (loaded == nullptr) {
      throw std::logic_error("MakeLearnedTeam: TeamSpec::policy was not made by this backend");
    }
    info = spec.policy->info();
    nets = nets::CopyActors(info, *loaded);
  } else {
    try {
      nets = nets::ReadPolicy(spec.policy_file, info);
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument(e.what());
    } catch (const c10::Error& e) {
      throw std::invalid_argument("policy file '" + spec.policy_file + "': malformed (" +
                                  std::string(e.what_without_backtrace()) + ")");
    }
  }
  // The per-step batches of a team are small: OpenMP's threads beside the simulator's made
  // them many times slower on this 2-core machine (TrainConfig::torch_threads). Process-wide.
  torch::set_num_threads(1);
  const std::string why = NotApplicable(info, model);
  if (!why.empty()) throw std::invalid_argument("not applicable: " + why);
  return std::make_unique<LearnedTeam>(spec, model, num_envs, std::move(nets), info);
}

}  // namespace policy
