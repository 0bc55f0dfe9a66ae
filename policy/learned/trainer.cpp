// The per-iteration log of a training run (trainer.h), torch-free.
#include "policy/learned/trainer.h"

#include <cstdio>
#include <limits>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace policy {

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
