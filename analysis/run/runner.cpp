#include "analysis/run/runner.h"

#include <chrono>
#include <numeric>
#include <stdexcept>

#include "analysis/trace/capture.h"
#include "sim/step.h"
#include "sim/transport.h"

namespace analysis {

std::string FreshSource(const model::Model& m, const policy::TeamSpec& team, std::uint64_t seed) {
  return "fresh:" + team.name + "@" + m.spec.name + "/seed" + std::to_string(seed);
}

std::uint64_t EpisodeSeed(std::uint64_t run_seed, int episode) {
  return sim::DeriveSeed(run_seed, static_cast<std::uint64_t>(episode));
}

namespace {

// The batches of a run, after its checks; records go to `observer` (may be null).
void RunBatches(const model::Model& m, const RunOptions& o, policy::TeamPolicy& team_ref,
                int batch_size, trace::TraceObserver* observer, RunResult& result,
                trace::TraceEnd& counts) {
  policy::TeamPolicy* const team = &team_ref;
  sim::ThreadPool pool(o.num_threads);
  const int batches = (o.episodes + batch_size - 1) / batch_size;
  const double total_steps = static_cast<double>(batches) * m.episode_steps;
  const bool recording = observer != nullptr;
  for (int b = 0; b < batches; ++b) {
    const int envs = std::min(batch_size, o.episodes - b * batch_size);
    const int first = b * batch_size;
    // Padding environments (the lanes beyond `envs`) start from the batch seed inside Step;
    // they are never reported and do not influence the real ones.
    sim::BatchState state(m, {.num_envs = envs, .seed = EpisodeSeed(o.seed, first)});
    for (int e = 0; e < envs; ++e) sim::ResetEnvWithSeed(m, state, e, EpisodeSeed(o.seed, first + e));
    std::vector<int> all(envs);
    std::iota(all.begin(), all.end(), 0);
    team->OnEpisodeStart(m, state, all);
    sim::Actions actions(state);
    std::vector<double> returns(envs, 0.0);
    // Control steps until every transportable object was delivered at once; -1: not yet.
    std::vector<int> completed_at(envs, -1);
    const auto all_delivered = [&](int e) { return sim::CountTransport(m, state, e).complete(); };
    // Record t holds state t, the commands applied during step t (zero at t = 0), and the
    // policy internals after it observed state t (the decision for step t + 1). The terminal
    // state gets one more Act so that its internals are recorded too.
    auto record = [&](int e) {
      trace::StepRecord rec = trace::CaptureStep(state, e);
      rec.internals.resize(m.num_robots);
      for (int i = 0; i < m.num_robots; ++i) team->GetInternals(e, i, rec.internals[i]);
      observer->Step(e, first + e, rec, 0);
      ++counts.steps;
    };
    if (recording) {
      for (int e = 0; e < envs; ++e) {
        observer->BeginEpisode(trace::CaptureEpisodeInfo(m, state, e, first + e), 0);
        ++counts.episodes;
      }
    }
    const std::optional<policy::ShieldCounts> shield_before = team->Shielded();
    for (int t = 0; t < m.episode_steps; ++t) {
      team->Act(m, state, actions);
      if (recording) {
        for (int e = 0; e < envs; ++e) record(e);
      }
      sim::Step(m, state, actions, &pool, {.auto_reset = false});
      for (int e = 0; e < envs; ++e) {
        for (int l = 0; l < m.num_objects; ++l) returns[e] += state.reward(e, l);
        if (completed_at[e] < 0 && all_delivered(e)) completed_at[e] = t + 1;
      }
      if (o.progress) o.progress((static_cast<double>(b) * m.episode_steps + t + 1) / total_steps);
    }
    if (const std::optional<policy::ShieldCounts> after = team->Shielded()) {
      if (!result.shield) result.shield = policy::ShieldCounts{};
      *result.shield += *after - shield_before.value_or(policy::ShieldCounts{});
    }
    if (recording) {
      team->Act(m, state, actions);
      for (int e = 0; e < envs; ++e) record(e);
    }
    for (int e = 0; e < envs; ++e) {
      EpisodeOutcome out;
      const sim::TransportCount count = sim::CountTransport(m, state, e);
      out.transportable = count.transportable;
      out.delivered_transportable = count.delivered;
      for (int l = 0; l < m.num_objects; ++l) out.delivered_any += state.delivered(e, l);
      out.team_return = returns[e];
      if (completed_at[e] >= 0) out.completion_s = completed_at[e] * static_cast<double>(m.control_dt_s);
      result.outcomes.push_back(out);
      result.episode_seeds.push_back(state.episode_seed(e));
      result.layout_fallbacks += state.layout_fallbacks(e);
      if (recording) observer->EndEpisode(e, first + e, m.episode_steps + 1, 0);
    }
    result.env_steps += static_cast<long long>(envs) * m.episode_steps;
  }
}

}  // namespace

RunResult RunEpisodes(const model::Model& m, const policy::TeamSpec& spec,
                      const RunOptions& o) {
  if (o.episodes < 1) throw std::invalid_argument("episodes must be >= 1");
  if (o.max_batch < 1) throw std::invalid_argument("max_batch must be >= 1");
  if (o.num_threads < 1) throw std::invalid_argument("threads must be >= 1");
  const auto start = std::chrono::steady_clock::now();
  RunResult result;
  const int batch_size = std::min(o.episodes, o.max_batch);
  // One team for the whole run: OnEpisodeStart resets its per-environment memory (and seeds a
  // stochastic team's streams from the episode seeds) at the start of every batch. Built
  // before the trace begins: a team that cannot be built is bad input, not a stopped run.
  const std::unique_ptr<policy::TeamPolicy> team =
      o.make_team ? o.make_team(spec, m, batch_size) : policy::MakeTeam(spec, m, batch_size);
  if (!team) throw std::logic_error("RunEpisodes: the team factory returned no team");
  if (o.observer == nullptr) {
    trace::TraceEnd unused;
    RunBatches(m, o, *team, batch_size, nullptr, result, unused);
  } else {
    const std::string source = FreshSource(m, spec, o.seed);
    o.observer->BeginTrace(trace::MakeRolloutHeader(m, spec, o.seed), m, source);
    trace::TraceEnd end;
    try {
      RunBatches(m, o, *team, batch_size, o.observer, result, end);
    } catch (const std::exception& e) {
      end.error_kind = trace::TraceError::kRunStopped;
      end.error = source + ": the run stopped: " + e.what();
      end.failure = std::current_exception();
    }
    o.observer->EndTrace(end);
    if (end.failure) std::rethrow_exception(end.failure);
  }
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace analysis
