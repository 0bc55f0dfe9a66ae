// MAPPO for the learned TIHDP policies and baselines (trainer.h).
//
// An iteration is one full episode of every environment (episode_steps control steps), its
// layouts drawn from (seed, iteration, env): a checkpoint between iterations holds no
// simulator state, and a resumed run replays exactly what the uninterrupted run would have.
// Recurrent training runs on chunks of chunk_length steps (MAPPO: 10) whose LSTM state at the
// chunk start is stored during the rollout; the lower (feed-forward) layer uses the same chunk
// layout, so both layers share one update routine.
#include "policy/learned/trainer.h"

#include <ATen/CPUGeneratorImpl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "policy/learned/gae.h"
#include "policy/learned/hierarchy.h"
#include "policy/learned/rewards.h"
#include "policy/learned/imitation.h"
#include "policy/learned/torch_backend/nets.h"
#include "policy/learned/value_norm.h"
#include "policy/shield.h"
#include "sim/rng.h"
#include "sim/provenance.h"
#include "sim/transport.h"
#include "sim/step.h"
#include "sim/thread_pool.h"

namespace policy {
namespace {

constexpr const char* kCheckpointFormat = "tihdp-checkpoint-v1";
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

template <typename T>
std::span<T> Span(torch::Tensor& t) {
  return {t.data_ptr<T>(), static_cast<std::size_t>(t.numel())};
}

// [T, B, ...] -> [L, C * B, ...] with C = T / L chunks: sequence s = c * B + b.
torch::Tensor ToChunks(const torch::Tensor& x, int L) {
  const int64_t T = x.size(0), B = x.size(1), C = T / L;
  std::vector<int64_t> shape = {C, L, B};
  for (int64_t d = 2; d < x.dim(); ++d) shape.push_back(x.size(d));
  torch::Tensor y = x.reshape(shape).transpose(0, 1);
  std::vector<int64_t> out = {L, C * B};
  for (int64_t d = 2; d < x.dim(); ++d) out.push_back(x.size(d));
  return y.reshape(out);
}

// "[256, 128, 64]": a list of sizes for error messages.
std::string SizeList(const std::vector<int>& v) {
  std::string s = "[";
  for (std::size_t q = 0; q < v.size(); ++q) s += (q ? ", " : "") + std::to_string(v[q]);
  return s + "]";
}

// A policy or checkpoint file that starts a run (`what`: "init_from 'FILE'", ...); a file
// that cannot be read is bad input (std::invalid_argument) naming `what`.
nets::PolicyNetworks ReadStartFile(const std::string& file, const std::string& what,
                                   PolicyInfo& info) {
  try {
    return nets::ReadPolicy(file, info);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(what + ": " + e.what());
  } catch (const c10::Error& e) {
    throw std::invalid_argument(what + ": malformed (" + std::string(e.what_without_backtrace()) +
                                ")");
  }
}

double ExplainedVariance(const torch::Tensor& pred, const torch::Tensor& target) {
  const double var = target.var().item<double>();
  if (!(var > 0)) return 0;
  return 1.0 - (target - pred).var().item<double>() / var;
}

}  // namespace

struct TrainerState {
  model::Model model;
  TrainConfig cfg;
  int E, N, M, T, B, L;
  PolicyInfo shapes;
  int d_crit;
  sim::BatchState state;
  std::unique_ptr<sim::ThreadPool> pool;
  sim::Actions actions;
  /// TrainConfig::shield: the environment runs the shielded commands (policy/shield.h).
  std::unique_ptr<Shield> shield;
  ShieldMemory shield_memory;
  std::vector<int> shield_targets;
  std::vector<ShieldDecision> shield_decisions;
  Hierarchy hier;
  nets::PolicyNetworks actors;
  nets::Critic critic[2] = {nullptr, nullptr};
  std::unique_ptr<torch::optim::Adam> actor_opt[2], critic_opt[2];
  ValueNorm value_norm[2];
  torch::Generator gen;
  int iteration = 0;
  long long env_steps = 0;
  double last_cor = 0, last_tocr = 0;

  // Rollout buffers, [T, B, ...] (rows b = env * N + robot).
  torch::Tensor obs[2], mask[2], act[2], logp[2], reward[2];
  torch::Tensor crit;    // [T, E, d_crit]
  // TrainConfig::bootstrap_time_limit: the critics' inputs at the state the time limit cut
  // each episode at (after step T - 1), [E, d_crit] and [B, d] per layer.
  torch::Tensor crit_end, obs_end[2];
  torch::Tensor h0, c0;  // [T / L, B, H] higher LSTM state at chunk starts
  torch::Tensor starts;  // [T, B]
  torch::Tensor env_of_row;
  std::vector<float> push_before;  // [B] push-point distance at the last target (ShapeLastStep)
  FirstDeliveries deliveries;      // the delivery bonus: once per object and episode
  std::unique_ptr<Teacher> teacher;       // TrainConfig::imitation_iterations > 0
  std::vector<int> teach_hi;              // its higher labels of one step, [B x (K + 2)]

  TrainerState(const model::Model& m, const TrainConfig& c)
      : model(m),
        cfg(c),
        E(c.num_envs),
        N(m.num_robots),
        M(m.num_objects),
        T(m.episode_steps),
        B(c.num_envs * m.num_robots),
        L(c.chunk_length),
        shapes(ExpectedShapes(c, m.num_robots, m.num_objects)),
        d_crit(CriticStateSize(m.num_robots, m.num_objects)),
        state(m, {.num_envs = c.num_envs, .seed = c.seed}),
        actions(state),
        hier(c.method, c.obs, PriorityConfig{.k_phi = c.k_phi}, c.num_envs, m.num_robots,
             m.num_objects),
        gen(at::make_generator<at::CPUGeneratorImpl>(c.seed)),
        deliveries(c.num_envs, m.num_objects) {
    ValidateTrainConfig(cfg);
    if (T % L != 0) {
      throw std::invalid_argument("chunk_length = " + std::to_string(L) +
                                  " must divide the scenario's episode_steps = " +
                                  std::to_string(T));
    }
    if (cfg.minibatches > E) {
      throw std::invalid_argument("minibatches = " + std::to_string(cfg.minibatches) +
                                  " exceeds num_envs = " + std::to_string(E));
    }
    if (cfg.sim_threads > 1) pool = std::make_unique<sim::ThreadPool>(cfg.sim_threads);
    if (cfg.shield) {
      shield = std::make_unique<Shield>(model, ShieldConfig{.enabled = true});
      shield_targets.assign(static_cast<std::size_t>(E) * N, -1);
    }
    // Initial weights from the run's seed (torch's module initializers draw from its default
    // generator; seeding it here makes the initial networks a function of the config).
    torch::manual_seed(cfg.seed);
    actors = nets::BuildActors(shapes);
    critic[0] = nets::Critic(d_crit + shapes.higher_obs, cfg.critic_hidden);
    critic[1] = nets::Critic(d_crit + shapes.lower_obs, cfg.critic_hidden);
    const auto opts = torch::optim::AdamOptions(cfg.lr).eps(cfg.adam_eps);
    actor_opt[0] = std::make_unique<torch::optim::Adam>(actors.hi->parameters(), opts);
    actor_opt[1] = std::make_unique<torch::optim::Adam>(actors.lo->parameters(), opts);
    for (int k = 0; k < 2; ++k) {
      critic_opt[k] = std::make_unique<torch::optim::Adam>(critic[k]->parameters(), opts);
    }
    const int dims[2] = {shapes.higher_obs, shapes.lower_obs};
    const int outs[2] = {shapes.higher_outputs, shapes.lower_outputs};
    const int widths[2] = {HigherActionWidth(cfg.method, cfg.obs), 1};
    for (int k = 0; k < 2; ++k) {
      obs[k] = torch::zeros({T, B, dims[k]});
      mask[k] = torch::ones({T, B, outs[k]});
      act[k] = torch::zeros({T, B, widths[k]}, torch::kInt);
      logp[k] = torch::zeros({T, B});
      reward[k] = torch::zeros({T, B});
    }
    crit = torch::zeros({T, E, d_crit});
    crit_end = torch::zeros({E, d_crit});
    for (int k = 0; k < 2; ++k) obs_end[k] = torch::zeros({B, dims[k]});
    h0 = torch::zeros({T / L, B, cfg.lstm_size});
    c0 = torch::zeros({T / L, B, cfg.lstm_size});
    starts = torch::zeros({T, B});
    starts[0].fill_(1.0f);
    env_of_row = torch::arange(B, torch::kLong).div(N, "floor");
    push_before.assign(B, 0.0f);
    if (cfg.imitation_iterations > 0) {
      teacher = std::make_unique<Teacher>(model, cfg.method, cfg.k_phi, state);
      teach_hi.assign(std::size_t(B) * HigherActionWidth(cfg.method, cfg.obs), 0);
    }
  }

  nets::Actor& actor(int k) { return k == 0 ? actors.hi : actors.lo; }

  // TrainConfig::init_lower_from: the file's lower actor, checked against this run's shape
  // (in place: the optimizers hold the same parameter tensors, with no state yet).
  void InitLowerFrom(const std::string& file) {
    const std::string what = "init_lower_from '" + file + "'";
    PolicyInfo src;
    nets::PolicyNetworks from = ReadStartFile(file, what, src);
    if (src.config.actor_hidden != cfg.actor_hidden) {
      throw std::invalid_argument(what + ": its actors are " + SizeList(src.config.actor_hidden) +
                                  ", this run's " + SizeList(cfg.actor_hidden));
    }
    if (src.lower_obs != shapes.lower_obs || src.lower_outputs != shapes.lower_outputs) {
      throw std::invalid_argument(what + ": its lower layer maps " + std::to_string(src.lower_obs) +
                                  " inputs to " + std::to_string(src.lower_outputs) +
                                  ", this run's " + std::to_string(shapes.lower_obs) + " to " +
                                  std::to_string(shapes.lower_outputs));
    }
    if (src.config.obs.pos_scale != cfg.obs.pos_scale) {
      throw std::invalid_argument(what + ": trained with obs.pos_scale = " +
                                  std::to_string(src.config.obs.pos_scale) + ", this run has " +
                                  std::to_string(cfg.obs.pos_scale));
    }
    torch::NoGradGuard no_grad;
    const auto dst = actors.lo->named_parameters(), got = from.lo->named_parameters();
    for (const auto& p : dst) p.value().copy_(got[p.key()]);
    const auto dbuf = actors.lo->named_buffers(), gbuf = from.lo->named_buffers();
    for (const auto& b : dbuf) b.value().copy_(gbuf[b.key()]);
  }

  // The push shaping of step t - 1 (PushShaping), once the targets of step t are known:
  // F = w_s (d(s_{t-1}, l_{t-1}) - d(s_t, l_t)) / dt, with l_t the targets just applied (t = T:
  // the last ones). Measured from target to target, the terms of an episode telescope to
  // d(s_0, l_0) - d(s_T, l_T), so no loop of states and targets earns anything: a version that
  // measured both ends with the step's own target paid a robot for re-approaching its object
  // after pushing it out of its goal while it had no target.
  void ShapeLastStep(int t) {
    float* r = t > 0 ? reward[1][t - 1].data_ptr<float>() : nullptr;
    for (int e = 0; e < E; ++e) {
      for (int i = 0; i < N; ++i) {
        const std::size_t b = std::size_t(e) * N + i;
        const float d = PushPointDistance(model, state, e, i, hier.target(e, i));
        if (r != nullptr) {
          r[b] += PushShaping(cfg.obs, push_before[b], d, model.control_dt_s,
                              static_cast<float>(cfg.gamma));
        }
        push_before[b] = d;
      }
    }
  }

  struct Outcome {
    double return_hi = 0, return_lo = 0, cor = 0, tocr = 0;
    double agreement = 0;  // imitation: share of robot-steps with the teacher's target
  };

  // One episode of every environment. With `imitate` the teacher chooses the higher actions
  // (stored as the actions taken; policy/learned/imitation.h) and the lower actor pushes.
  Outcome Rollout(bool imitate) {
    torch::NoGradGuard no_grad;
    torch::set_num_threads(1);  // see TrainConfig::torch_threads
    sim::ResetAll(model, state);
    const std::uint64_t it_seed = sim::DeriveSeed(cfg.seed, static_cast<std::uint64_t>(iteration));
    std::vector<int> all(E);
    for (int e = 0; e < E; ++e) {
      all[e] = e;
      sim::ResetEnvWithSeed(model, state, e, sim::DeriveSeed(it_seed, e));
      deliveries.Reset(state, e);
      shield_memory.ResetEnv(e);
    }
    hier.Reset(state, all);
    if (imitate) teacher->Reset(model, state, all);
    long long agree = 0;
    nets::LstmState hs = actors.hi->Zero(B);
    const torch::Tensor lo_mask = torch::ones({B, sim::kNumDiscreteActions});
    const bool bern = HigherIsBernoulli(cfg.method);
    for (int t = 0; t < T; ++t) {
      if (t % L == 0) {
        h0[t / L].copy_(hs.h);
        c0[t / L].copy_(hs.c);
      }
      torch::Tensor crit_t = crit[t];
      std::span<float> cs = Span<float>(crit_t);
      for (int e = 0; e < E; ++e) {
        BuildCriticState(model, state, cfg.obs, e, cs.subspan(std::size_t(e) * d_crit, d_crit));
      }
      torch::Tensor o_hi = obs[0][t], m_hi = mask[0][t];
      hier.BuildHigher(model, state, Span<float>(o_hi), Span<float>(m_hi));
      // The higher actor steps in imitation too: its LSTM state at the chunk starts must be
      // the one it has on these observations.
      const torch::Tensor lg_hi = actors.hi->Step(o_hi, starts[t], hs);
      torch::Tensor a_hi;
      if (imitate) {
        a_hi = act[0][t];
        teacher->Act(model, state, hier, teach_hi);
        std::copy(teach_hi.begin(), teach_hi.end(), a_hi.data_ptr<int>());
      } else {
        a_hi = nets::Sample(bern, lg_hi, m_hi, false, gen).contiguous();
        logp[0][t].copy_(nets::Evaluate(bern, lg_hi, m_hi, a_hi).log_prob);
        act[0][t].copy_(a_hi);
      }
      hier.Apply(state, Span<int>(a_hi));
      if (imitate) {
        for (int e = 0; e < E; ++e) {
          for (int i = 0; i < N; ++i) agree += hier.target(e, i) == teacher->target(e, i);
        }
      }
      ShapeLastStep(t);

      torch::Tensor o_lo = obs[1][t];
      hier.BuildLower(model, state, Span<float>(o_lo));
      nets::LstmState none;
      const torch::Tensor lg_lo = actors.lo->Step(o_lo, starts[t], none);
      torch::Tensor a_lo = nets::Sample(false, lg_lo, lo_mask, false, gen).contiguous();
      logp[1][t].copy_(nets::Evaluate(false, lg_lo, lo_mask, a_lo).log_prob);
      act[1][t].copy_(a_lo);
      const int* a = a_lo.data_ptr<int>();
      for (int e = 0; e < E; ++e) {
        for (int i = 0; i < N; ++i) actions.SetDiscrete(e, i, a[e * N + i]);
      }
      if (shield) {
        // The shield is part of the environment: the actors learn from what they chose.
        for (int e = 0; e < E; ++e) {
          for (int i = 0; i < N; ++i) shield_targets[e * N + i] = hier.target(e, i);
        }
        shield->Filter(state, shield_targets, actions, &shield_decisions, shield_memory);
      }
      sim::Step(model, state, actions, pool.get(), {.auto_reset = false});
      float* r_hi = reward[0][t].data_ptr<float>();
      float* r_lo = reward[1][t].data_ptr<float>();
      for (int e = 0; e < E; ++e) {
        const float team = HigherReward(state, e);
        deliveries.Update(state, e);
        for (int i = 0; i < N; ++i) {
          r_hi[e * N + i] = team;
          const int target = hier.target(e, i);
          const bool delivered = target >= 0 && deliveries.first(e, target);
          r_lo[e * N + i] = LowerStepReward(state, cfg.obs, e, i, target, delivered);
          if (shield && cfg.shield_penalty > 0) {
            const ShieldDecision& d = shield_decisions[static_cast<std::size_t>(e) * N + i];
            r_lo[e * N + i] -= static_cast<float>(cfg.shield_penalty *
                                                  ShieldDistance(model, d.chosen, d.sent));
          }
        }
      }
    }
    ShapeLastStep(T);
    if (cfg.bootstrap_time_limit) {
      // What the critics see at the state the episode was cut at: the higher observation of
      // the decision that would come next, the lower one for the targets of the last step.
      std::span<float> cs = Span<float>(crit_end);
      for (int e = 0; e < E; ++e) {
        BuildCriticState(model, state, cfg.obs, e, cs.subspan(std::size_t(e) * d_crit, d_crit));
      }
      torch::Tensor lo_end = obs_end[1];
      hier.BuildLower(model, state, Span<float>(lo_end));
      torch::Tensor m_end = torch::ones({B, shapes.higher_outputs});
      torch::Tensor hi_end = obs_end[0];
      hier.BuildHigher(model, state, Span<float>(hi_end), Span<float>(m_end));
    }
    Outcome out;
    out.return_hi = reward[0].sum(0).mean().item<double>();
    out.return_lo = reward[1].sum(0).mean().item<double>();
    // The one definition of COR and TOCR (sim/transport.h); MakeTrainer refused scenarios
    // without a transportable object.
    for (int e = 0; e < E; ++e) {
      const sim::TransportCount count = sim::CountTransport(model, state, e);
      out.cor += sim::EpisodeCor(count);
      out.tocr += count.complete() ? 1.0 : 0.0;
    }
    out.cor /= E;
    out.tocr /= E;
    out.agreement = imitate ? double(agree) / (double(T) * B) : 0.0;
    return out;
  }

  torch::Tensor CriticInput(int k) const {
    return torch::cat({crit.index_select(1, env_of_row), obs[k]}, 2);  // [T, B, d]
  }

  // The minibatch orders of both layers' updates (one permutation of the (chunk, robot)
  // sequences per epoch), drawn from `gen` in the order the updates use them, so that the two
  // layers can then update side by side without sharing the generator.
  std::vector<torch::Tensor> perms[2];
  void DrawPermutations() {
    const int64_t S = static_cast<int64_t>(T / L) * B;
    for (auto& p : perms) {
      p.clear();
      for (int epoch = 0; epoch < cfg.epochs; ++epoch) {
        p.push_back(torch::randperm(S, gen, torch::kLong));
      }
    }
  }

  // One layer's update data, in chunk layout [L, S] with S = (T / L) * B sequences: what
  // Prepare computes once and the layer's actor and critic updates then only read.
  struct Prepared {
    torch::Tensor x, mk, ac, lp, st, cx, av, tg, ov, hh, cc;
  };
  Prepared prepared[2];

  // The advantages (GAE, normalized) and value targets of layer k from the critic's values
  // before the update; updates the layer's value normalizer and log.explained_variance[k].
  void Prepare(int k, IterationLog& log) {
    const torch::Tensor cin = CriticInput(k);
    torch::Tensor old_v_norm, adv, targets;
    {
      torch::NoGradGuard no_grad;
      old_v_norm = critic[k]->forward(cin.reshape({T * B, -1})).reshape({T, B});
      const double mu = value_norm[k].mean(), sd = std::sqrt(value_norm[k].variance());
      torch::Tensor values = torch::zeros({T + 1, B});
      values.slice(0, 0, T).copy_(cfg.value_norm ? old_v_norm * sd + mu : old_v_norm);
      torch::Tensor dones = torch::zeros({T, B});
      if (cfg.bootstrap_time_limit) {  // a truncation: V(s_T) continues the returns
        const torch::Tensor end_in =
            torch::cat({crit_end.index_select(0, env_of_row), obs_end[k]}, 1);
        const torch::Tensor v_end = critic[k]->forward(end_in).reshape({B});
        values[T].copy_(cfg.value_norm ? v_end * sd + mu : v_end);
      } else {
        dones[T - 1].fill_(1.0f);
      }
      torch::Tensor r = reward[k].contiguous();
      const GaeResult g = ComputeGae(Span<float>(r), Span<float>(values), Span<float>(dones), B,
                                     cfg.gamma, cfg.gae_lambda);
      adv = torch::from_blob(const_cast<float*>(g.advantages.data()), {T, B}).clone();
      torch::Tensor ret = torch::from_blob(const_cast<float*>(g.returns.data()), {T, B}).clone();
      log.explained_variance[k] = ExplainedVariance(values.slice(0, 0, T), ret);
      if (cfg.value_norm) {
        value_norm[k].Update(g.returns);
        const double mu2 = value_norm[k].mean(), sd2 = std::sqrt(value_norm[k].variance());
        targets = (ret - mu2) / sd2;
      } else {
        targets = ret;
      }
      // Population std: defined for a single row too (T * B = 1), where the unbiased one is NaN.
      adv = (adv - adv.mean()) / (adv.std(/*unbiased=*/false) + 1e-5);
    }
    Prepared& p = prepared[k];
    p.x = ToChunks(obs[k], L);
    p.mk = ToChunks(mask[k], L);
    p.ac = ToChunks(act[k], L);
    p.lp = ToChunks(logp[k], L);
    p.st = ToChunks(starts, L);
    p.cx = ToChunks(cin, L);
    p.av = ToChunks(adv, L);
    p.tg = ToChunks(targets, L);
    p.ov = ToChunks(old_v_norm, L);
    p.hh = h0.reshape({-1, cfg.lstm_size});
    p.cc = c0.reshape({-1, cfg.lstm_size});
  }

  // Calls f(idx) for every minibatch of every epoch of layer k, in perms[k]'s order.
  template <typename F>
  void ForEachMinibatch(int k, F&& f) const {
    const int64_t S = prepared[k].x.size(1);
    const int64_t per = (S + cfg.minibatches - 1) / cfg.minibatches;
    for (int epoch = 0; epoch < cfg.epochs; ++epoch) {
      const torch::Tensor& perm = perms[k][epoch];
      for (int64_t lo = 0; lo < S; lo += per) f(perm.slice(0, lo, std::min(S, lo + per)));
    }
  }

  // PPO on layer k's actor (0 higher, 1 lower), or (imitate, the higher layer in an imitation
  // iteration) maximum likelihood of the stored actions. Prepare(k) first; touches only that
  // actor, its optimizer and its log fields, so it can run beside any other layer's or
  // network's update (DrawPermutations first).
  void UpdateActor(int k, bool imitate, IterationLog& log) {
    const bool bern = k == 0 && HigherIsBernoulli(cfg.method);
    const Prepared& p = prepared[k];
    nets::Actor& a = actor(k);
    double sums[4] = {0, 0, 0, 0};  // policy, entropy, kl, clip
    int updates = 0;
    ForEachMinibatch(k, [&](const torch::Tensor& idx) {
      nets::LstmState s0;
      if (a->recurrent()) s0 = {p.hh.index_select(0, idx), p.cc.index_select(0, idx)};
      const torch::Tensor logits =
          a->Sequence(p.x.index_select(1, idx), p.st.index_select(1, idx), s0);
      const int64_t rows = logits.size(0) * logits.size(1);
      const nets::Dist d = nets::Evaluate(bern, logits.reshape({rows, -1}),
                                          p.mk.index_select(1, idx).reshape({rows, -1}),
                                          p.ac.index_select(1, idx).reshape({rows, -1}));
      const torch::Tensor entropy = d.entropy.mean();
      nets::PolicyLoss pl;
      torch::Tensor actor_loss;
      if (imitate) {
        pl.loss = -d.log_prob.mean();
        actor_loss = pl.loss;
      } else {
        pl = nets::ClippedSurrogate(d.log_prob, p.lp.index_select(1, idx).reshape({rows}),
                                    p.av.index_select(1, idx).reshape({rows}), cfg.clip);
        actor_loss = pl.loss - cfg.entropy_coef * entropy;
      }
      actor_opt[k]->zero_grad();
      actor_loss.backward();
      torch::nn::utils::clip_grad_norm_(a->parameters(), cfg.max_grad_norm);
      actor_opt[k]->step();
      sums[0] += pl.loss.item<double>();
      sums[1] += entropy.item<double>();
      sums[2] += pl.approx_kl;
      sums[3] += pl.clip_fraction;
      ++updates;
    });
    log.policy_loss[k] = sums[0] / updates;
    log.entropy[k] = sums[1] / updates;
    log.approx_kl[k] = sums[2] / updates;
    log.clip_fraction[k] = sums[3] / updates;
  }

  // Layer k's critic learns the value targets (clipped value loss). Prepare(k) first; touches
  // only that critic, its optimizer and log.value_loss[k].
  void UpdateCritic(int k, IterationLog& log) {
    const Prepared& p = prepared[k];
    double sum = 0;
    int updates = 0;
    ForEachMinibatch(k, [&](const torch::Tensor& idx) {
      const int64_t rows = idx.size(0) * L;
      const torch::Tensor v = critic[k]->forward(p.cx.index_select(1, idx).reshape({rows, -1}));
      const torch::Tensor vl = nets::ClippedValueLoss(
          v, p.ov.index_select(1, idx).reshape({rows}), p.tg.index_select(1, idx).reshape({rows}),
          cfg.value_clip, cfg.huber_delta);
      critic_opt[k]->zero_grad();
      (cfg.value_coef * vl).backward();
      torch::nn::utils::clip_grad_norm_(critic[k]->parameters(), cfg.max_grad_norm);
      critic_opt[k]->step();
      sum += vl.item<double>();
      ++updates;
    });
    log.value_loss[k] = sum / updates;
  }

  PolicyInfo Info() const {
    PolicyInfo info = shapes;
    info.scenario = model.spec.name;
    info.code_version = sim::ThisBuild().commit;
    info.iteration = iteration;
    info.env_steps = env_steps;
    return info;
  }
};

namespace {

class TorchTrainer final : public Trainer {
 public:
  explicit TorchTrainer(std::unique_ptr<TrainerState> state) : impl_(std::move(state)) {}
  IterationLog RunIteration() override;
  void SaveCheckpoint(const std::filesystem::path& path) const override;
  void SavePolicy(const std::filesystem::path& path) const override;
  const TrainConfig& config() const override { return impl_->cfg; }
  int iteration() const override { return impl_->iteration; }
  long long env_steps() const override { return impl_->env_steps; }

 private:
  std::unique_ptr<TrainerState> impl_;
};

}  // namespace

// Loads a checkpoint's networks, optimizers and value normalizers into `st`; unless `warm`
// (TrainConfig::init_from), also its counters and random stream, so the run continues exactly.
void ResumeInto(TrainerState& st, const std::filesystem::path& checkpoint,
                const std::string& what, const nets::PolicyNetworks& actors,
                const PolicyInfo& info, bool warm = false);

namespace {

// TrainConfig::init_from: the checkpoint must match this run in scenario, method and every
// shape; it is bad input (std::invalid_argument) otherwise, naming what differs.
void WarmStart(TrainerState& st, const std::string& file) {
  const std::string what = "init_from '" + file + "'";
  PolicyInfo info;
  const nets::PolicyNetworks actors = ReadStartFile(file, what, info);
  const TrainConfig& a = info.config;
  const TrainConfig& b = st.cfg;
  auto differs = [&](const std::string& field, const std::string& theirs,
                     const std::string& ours) {
    throw std::invalid_argument(what + ": its " + field + " is " + theirs + ", this run's " + ours);
  };
  if (info.scenario != st.model.spec.name) differs("scenario", info.scenario, st.model.spec.name);
  if (a.method != b.method) {
    differs("method", std::string(ToString(a.method)), std::string(ToString(b.method)));
  }
  if (a.actor_hidden != b.actor_hidden) {
    differs("actor_hidden", SizeList(a.actor_hidden), SizeList(b.actor_hidden));
  }
  if (a.lstm_size != b.lstm_size) {
    differs("lstm_size", std::to_string(a.lstm_size), std::to_string(b.lstm_size));
  }
  if (a.critic_hidden != b.critic_hidden) {
    differs("critic_hidden", SizeList(a.critic_hidden), SizeList(b.critic_hidden));
  }
  const std::pair<const char*, std::pair<double, double>> obs[] = {
      {"j_robots", {a.obs.j_robots, b.obs.j_robots}},
      {"k_objects", {a.obs.k_objects, b.obs.k_objects}},
      {"pos_scale", {a.obs.pos_scale, b.obs.pos_scale}},
      {"near_m", {a.obs.near_m, b.obs.near_m}},
      {"approach_bonus", {a.obs.approach_bonus, b.obs.approach_bonus}},
      {"push_shaping", {a.obs.push_shaping, b.obs.push_shaping}},
      {"delivery_bonus", {a.obs.delivery_bonus, b.obs.delivery_bonus}}};
  for (const auto& [name, v] : obs) {  // observations and rewards: the critics' meaning
    if (v.first != v.second) {
      differs(std::string("obs.") + name, std::to_string(v.first), std::to_string(v.second));
    }
  }
  try {
    ResumeInto(st, file, what, actors, info, /*warm=*/true);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  } catch (const c10::Error& e) {
    throw std::invalid_argument(what + ": an entry is missing or malformed (a policy file, or "
                                "written by another version?): " +
                                std::string(e.what_without_backtrace()));
  }
}

}  // namespace

std::unique_ptr<Trainer> torch_backend::MakeTrainer(const model::Model& model,
                                                    const TrainConfig& config) {
  auto impl = std::make_unique<TrainerState>(model, config);
  // A new run only: a resumed one takes every weight from its checkpoint, and its start file
  // need not exist any more.
  // The warm start first, so that init_lower_from replaces its lower actor (the optimizer
  // keeps the checkpoint's moments for it: the same parameter tensors, overwritten in place).
  if (!config.init_from.empty()) WarmStart(*impl, config.init_from);
  if (!config.init_lower_from.empty()) impl->InitLowerFrom(config.init_lower_from);
  return std::make_unique<TorchTrainer>(std::move(impl));
}

namespace {

// Runs `jobs` on two threads (this one and one more), each with `intra_op` torch threads: each
// thread takes the next job not yet taken until none is left. Rethrows the first job's
// exception (in job order) after both threads are done.
void RunOnTwoWorkers(int intra_op, const std::vector<std::function<void()>>& jobs) {
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(jobs.size());
  const auto work = [&] {
    torch::set_num_threads(intra_op);
    for (std::size_t j = next++; j < jobs.size(); j = next++) {
      try {
        jobs[j]();
      } catch (...) {
        errors[j] = std::current_exception();
      }
    }
  };
  std::thread other(work);
  work();
  other.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace

IterationLog TorchTrainer::RunIteration() {
  TrainerState& m = *impl_;
  const auto t0 = Clock::now();
  const bool imitate = m.iteration < m.cfg.imitation_iterations;
  const TrainerState::Outcome out = m.Rollout(imitate);
  const auto t1 = Clock::now();
  IterationLog log;
  m.DrawPermutations();
  if (m.cfg.torch_threads == 1) {
    torch::set_num_threads(1);
    for (int k = 0; k < 2; ++k) {
      m.Prepare(k, log);
      m.UpdateActor(k, imitate && k == 0, log);
      m.UpdateCritic(k, log);
    }
  } else {
    // Two workers, each on torch_threads / 2 intra-op threads: first both layers' Prepare, then
    // the four networks' updates, longest first (the higher actor with its LSTM, then the lower
    // actor, then the critics), each taken by the next free worker. The jobs touch disjoint
    // networks, so the result is the same as one after the other.
    const int each = m.cfg.torch_threads / 2;
    RunOnTwoWorkers(each, {[&] { m.Prepare(0, log); }, [&] { m.Prepare(1, log); }});
    RunOnTwoWorkers(each, {[&] { m.UpdateActor(0, imitate, log); },
                           [&] { m.UpdateActor(1, false, log); },
                           [&] { m.UpdateCritic(0, log); }, [&] { m.UpdateCritic(1, log); }});
  }
  for (auto& p : m.prepared) p = {};  // the next rollout overwrites what they point into
  const auto t2 = Clock::now();
  ++m.iteration;
  m.env_steps += static_cast<long long>(m.E) * m.T;
  m.last_cor = out.cor;
  m.last_tocr = out.tocr;
  log.iteration = m.iteration;
  log.env_steps = m.env_steps;
  log.return_hi = out.return_hi;
  log.return_lo = out.return_lo;
  log.episodes = m.E;
  log.cor = out.cor;
  log.tocr = out.tocr;
  log.rollout_s = Seconds(t0, t1);
  log.update_s = Seconds(t1, t2);
  log.imitation = imitate;
  log.teacher_agreement = out.agreement;
  log.env_steps_per_s = static_cast<double>(m.E) * m.T / std::max(1e-9, Seconds(t0, t2));
  return log;
}

void TorchTrainer::SavePolicy(const std::filesystem::path& path) const {
  torch::serialize::OutputArchive archive;
  nets::WritePolicy(archive, impl_->Info(), impl_->actors);
  nets::SaveArchiveAtomically(archive, path);
}

void TorchTrainer::SaveCheckpoint(const std::filesystem::path& path) const {
  const TrainerState& m = *impl_;
  torch::serialize::OutputArchive archive;
  nets::WritePolicy(archive, m.Info(), m.actors);
  archive.write("checkpoint_format", c10::IValue(std::string(kCheckpointFormat)));
  archive.write("model_fingerprint", c10::IValue(static_cast<int64_t>(m.model.fingerprint)));
  const char* names[2] = {"hi", "lo"};
  for (int k = 0; k < 2; ++k) {
    torch::serialize::OutputArchive c, ao, co;
    m.critic[k]->save(c);
    m.actor_opt[k]->save(ao);
    m.critic_opt[k]->save(co);
    archive.write(std::string("critic_") + names[k], c);
    archive.write(std::string("actor_opt_") + names[k], ao);
    archive.write(std::string("critic_opt_") + names[k], co);
    const auto s = m.value_norm[k].state();
    archive.write(std::string("value_norm_") + names[k],
                  torch::tensor({s[0], s[1], s[2]}, torch::kDouble));
  }
  archive.write("generator", m.gen.get_state());
  archive.write("last_cor", torch::tensor({m.last_cor, m.last_tocr}, torch::kDouble));
  nets::SaveArchiveAtomically(archive, path);
}

std::unique_ptr<Trainer> torch_backend::ResumeTrainer(const model::Model& model,
                                                      const std::filesystem::path& checkpoint) {
  const std::string what = "checkpoint '" + checkpoint.string() + "'";
  PolicyInfo info;
  nets::PolicyNetworks actors = nets::ReadPolicy(checkpoint, info, "checkpoint");
  if (info.scenario != model.spec.name || info.num_robots != model.num_robots ||
      info.num_objects != model.num_objects) {
    throw std::runtime_error(what + ": trained on scenario '" + info.scenario + "' (N = " +
                             std::to_string(info.num_robots) + ", M = " +
                             std::to_string(info.num_objects) + "), not on '" + model.spec.name +
                             "' (N = " + std::to_string(model.num_robots) + ", M = " +
                             std::to_string(model.num_objects) + ")");
  }
  auto impl = std::make_unique<TrainerState>(model, info.config);
  try {
    ResumeInto(*impl, checkpoint, what, actors, info);
  } catch (const c10::Error& e) {
    throw std::runtime_error(what + ": an entry is missing or malformed (written by another "
                             "version?): " + std::string(e.what_without_backtrace()));
  }
  return std::make_unique<TorchTrainer>(std::move(impl));
}

void ResumeInto(TrainerState& st, const std::filesystem::path& checkpoint,
                const std::string& what, const nets::PolicyNetworks& actors,
                const PolicyInfo& info, bool warm) {
  TrainerState* impl = &st;
  torch::serialize::InputArchive archive;
  archive.load_from(checkpoint.string());
  c10::IValue v;
  if (!archive.try_read("checkpoint_format", v) || !v.isString() ||
      v.toStringRef() != kCheckpointFormat) {
    throw std::runtime_error(what + ": a policy file, not a training checkpoint");
  }
  archive.read("model_fingerprint", v);
  if (static_cast<std::uint64_t>(v.toInt()) != st.model.fingerprint) {
    throw std::runtime_error(what + ": scenario '" + st.model.spec.name +
                             "' differs from the one the run was trained on (another file " +
                             "with the same name and sizes)");
  }
  impl->actors = actors;
  impl->actor_opt[0] =
      std::make_unique<torch::optim::Adam>(impl->actors.hi->parameters(),
                                           torch::optim::AdamOptions(st.cfg.lr)
                                               .eps(st.cfg.adam_eps));
  impl->actor_opt[1] =
      std::make_unique<torch::optim::Adam>(impl->actors.lo->parameters(),
                                           torch::optim::AdamOptions(st.cfg.lr)
                                               .eps(st.cfg.adam_eps));
  const char* names[2] = {"hi", "lo"};
  for (int k = 0; k < 2; ++k) {
    torch::serialize::InputArchive c, ao, co;
    archive.read(std::string("critic_") + names[k], c);
    archive.read(std::string("actor_opt_") + names[k], ao);
    archive.read(std::string("critic_opt_") + names[k], co);
    nets::LoadChecked(*impl->critic[k], c, what, std::string("critic_") + names[k]);
    impl->actor_opt[k]->load(ao);
    impl->critic_opt[k]->load(co);
    torch::Tensor s;
    archive.read(std::string("value_norm_") + names[k], s);
    if (s.numel() != 3 || s.scalar_type() != torch::kDouble) {
      throw std::runtime_error(what + ": value_norm_" + names[k] + " is malformed");
    }
    impl->value_norm[k].set_state({s[0].item<double>(), s[1].item<double>(), s[2].item<double>()});
  }
  // A warm start keeps this run's lr and eps: libtorch's Optimizer::load restores the
  // per-parameter state only, not the options the optimizer was built with (tested).
  if (warm) return;
  torch::Tensor g;
  archive.read("generator", g);
  impl->gen.set_state(g);
  torch::Tensor last;
  archive.read("last_cor", last);
  impl->last_cor = last[0].item<double>();
  impl->last_tocr = last[1].item<double>();
  impl->iteration = info.iteration;
  impl->env_steps = info.env_steps;
}

}  // namespace policy
