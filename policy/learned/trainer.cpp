// The per-iteration log of a training run (trainer.h), torch-free.
#include "policy/learned/trainer.h"

#include "policy/learned/hierarchy.h"
#include "policy/learned/observations.h"
#include "sim/actions.h"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <limits>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace policy {

double EstimateTrainingBytes(const TrainConfig& c, const model::Model& m) {
  // In doubles: the point is to refuse settings whose products overflow an int64 too.
  const double T = m.episode_steps, E = c.num_envs, B = E * m.num_robots;
  const double crit = CriticStateSize(m.num_robots, m.num_objects);
  const double dims[2] = {double(HigherObsSize(c.method, c.obs, m.num_robots, m.num_objects)),
                          double(LowerObsSize())};
  const double outs[2] = {double(HigherOutputs(c.method, c.obs, m.num_objects)),
                          double(sim::kNumDiscreteActions)};
  const double widths[2] = {double(HigherActionWidth(c.method, c.obs)), 1.0};
  const double chunks = T / std::max(1, c.chunk_length);
  const double actor = std::accumulate(c.actor_hidden.begin(), c.actor_hidden.end(), 0.0);
  const double critic = std::accumulate(c.critic_hidden.begin(), c.critic_hidden.end(), 0.0);
  double floats = T * E * crit + 2 * chunks * B * c.lstm_size + T * B;  // critic state, h0/c0, starts
  for (int k = 0; k < 2; ++k) {
    floats += T * B * (dims[k] + outs[k] + widths[k] + 2);  // obs, mask, actions, logp, reward
    // The update's chunk-layout copies (x, mask, actions, ...), the critic input built for it
    // (and its temporary), advantages, targets and old values.
    floats += T * B * (dims[k] + outs[k] + widths[k] + 2 * (crit + dims[k]) + 6);
  }
  // Activations of a minibatch kept for the backward pass (about 3 per unit: linear, ReLU,
  // LayerNorm; the LSTM's gates), on each of the two update workers at once.
  floats += 2 * T * B / std::max(1, c.minibatches) *
            std::max(3 * actor + 8.0 * c.lstm_size, 3 * critic);
  const double permutations = 2.0 * c.epochs * chunks * B * 8;  // int64 per sequence
  return floats * 4 + permutations;
}

std::string IterationLogCsvHeader() {
  return "iteration,env_steps,episodes,return_hi,return_lo,cor,tocr,"
         "policy_loss_hi,value_loss_hi,entropy_hi,approx_kl_hi,clip_fraction_hi,"
         "explained_variance_hi,policy_loss_lo,value_loss_lo,entropy_lo,approx_kl_lo,"
         "clip_fraction_lo,explained_variance_lo,env_steps_per_s,rollout_s,update_s,imitation,"
         "teacher_agreement";
}

std::string IterationLogCsvRow(const IterationLog& l) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "%d,%lld,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,"
                "%.6g,%.6g,%.6g,%.6g,%.4f,%.4f,%d,%.6g",
                l.iteration, l.env_steps, l.episodes, l.return_hi, l.return_lo, l.cor, l.tocr,
                l.policy_loss[0], l.value_loss[0], l.entropy[0], l.approx_kl[0],
                l.clip_fraction[0], l.explained_variance[0], l.policy_loss[1], l.value_loss[1],
                l.entropy[1], l.approx_kl[1], l.clip_fraction[1], l.explained_variance[1],
                l.env_steps_per_s, l.rollout_s, l.update_s, l.imitation ? 1 : 0,
                l.teacher_agreement);
  return buf;
}

bool KeepFreedMemoryForReuse() {
#if defined(__GLIBC__)
  // Setting either value also turns off glibc's own adjustment of both (which raises the mmap
  // threshold only after a large block has been unmapped once).
  constexpr int kMmapThreshold = 32 << 20;  // glibc refuses more than HEAP_MAX_SIZE / 2
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, kMmapThreshold) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max()) == 1;
  return mmap_ok && trim_ok;
#else
  return false;
#endif
}

}  // namespace policy
