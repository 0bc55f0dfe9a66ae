#include "analysis/run/observers.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace analysis {

FanOut::FanOut(std::vector<RunObserver*> observers) : observers_(std::move(observers)) {
  for (RunObserver* o : observers_) {
    if (o == nullptr) throw std::invalid_argument("FanOut: null observer");
  }
}

void FanOut::BeginEpisode(const sim::EpisodeInfo& info) {
  for (RunObserver* o : observers_) o->BeginEpisode(info);
}

void FanOut::Step(int env, int episode, const sim::StepRecord& step) {
  for (RunObserver* o : observers_) o->Step(env, episode, step);
}

void FanOut::EndEpisode(int env, int episode, int steps) {
  for (RunObserver* o : observers_) o->EndEpisode(env, episode, steps);
}

EpisodeRecorder::EpisodeRecorder(std::set<int> episodes, int stride)
    : wanted_(std::move(episodes)), stride_(stride) {
  if (stride < 1) {
    throw std::invalid_argument("EpisodeRecorder: stride must be >= 1 (got " +
                                std::to_string(stride) + ")");
  }
}

void EpisodeRecorder::BeginEpisode(const sim::EpisodeInfo& info) {
  if (!wanted_.contains(info.episode)) return;
  sim::Episode e;
  e.info = info;
  episodes_.push_back(std::move(e));
  last_.emplace_back();
}

void EpisodeRecorder::Step(int /*env*/, int episode, const sim::StepRecord& step) {
  if (!wanted_.contains(episode)) return;
  for (std::size_t k = 0; k < episodes_.size(); ++k) {
    if (episodes_[k].info.episode != episode || episodes_[k].complete) continue;
    if (step.t % stride_ == 0) {
      episodes_[k].steps.push_back(step);
    } else {
      last_[k] = step;
    }
  }
}

void EpisodeRecorder::EndEpisode(int /*env*/, int episode, int /*steps*/) {
  for (std::size_t k = 0; k < episodes_.size(); ++k) {
    sim::Episode& e = episodes_[k];
    if (e.info.episode != episode || e.complete) continue;
    // The final record, if the stride skipped it.
    if (!last_[k].robots.empty() && (e.steps.empty() || last_[k].t > e.steps.back().t)) {
      e.steps.push_back(last_[k]);
    }
    e.complete = true;
  }
}

std::vector<sim::Episode> EpisodeRecorder::Episodes() const {
  std::vector<sim::Episode> out;
  for (const sim::Episode& e : episodes_) {
    if (e.complete) out.push_back(e);
  }
  std::sort(out.begin(), out.end(),
            [](const sim::Episode& a, const sim::Episode& b) { return a.info.episode < b.info.episode; });
  return out;
}

}  // namespace analysis
