#include "analysis/trace/observers.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace analysis::trace {

FanOut::FanOut(std::vector<TraceObserver*> observers) : observers_(std::move(observers)) {
  for (TraceObserver* o : observers_) {
    if (o == nullptr) throw std::invalid_argument("FanOut: null observer");
  }
}

void FanOut::BeginTrace(const RolloutHeader& header, const model::Model& model,
                        const std::string& source) {
  for (TraceObserver* o : observers_) o->BeginTrace(header, model, source);
}

void FanOut::BeginEpisode(const EpisodeInfo& info, std::int64_t line) {
  for (TraceObserver* o : observers_) o->BeginEpisode(info, line);
}

void FanOut::Step(int env, int episode, const StepRecord& step, std::int64_t line) {
  for (TraceObserver* o : observers_) o->Step(env, episode, step, line);
}

void FanOut::EndEpisode(int env, int episode, int steps, std::int64_t line) {
  for (TraceObserver* o : observers_) o->EndEpisode(env, episode, steps, line);
}

void FanOut::EndTrace(const TraceEnd& end) {
  for (TraceObserver* o : observers_) o->EndTrace(end);
}

EpisodeRecorder::EpisodeRecorder(std::set<int> episodes, int stride)
    : wanted_(std::move(episodes)), stride_(stride) {
  if (stride < 1) {
    throw std::invalid_argument("EpisodeRecorder: stride must be >= 1 (got " +
                                std::to_string(stride) + ")");
  }
}

void EpisodeRecorder::BeginEpisode(const EpisodeInfo& info, std::int64_t) {
  if (!wanted_.contains(info.episode)) return;
  Episode e;
  e.info = info;
  episodes_.push_back(std::move(e));
  last_.emplace_back();
}

void EpisodeRecorder::Step(int /*env*/, int episode, const StepRecord& step, std::int64_t) {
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

void EpisodeRecorder::EndEpisode(int /*env*/, int episode, int /*steps*/, std::int64_t) {
  for (std::size_t k = 0; k < episodes_.size(); ++k) {
    Episode& e = episodes_[k];
    if (e.info.episode != episode || e.complete) continue;
    // The final record, if the stride skipped it.
    if (!last_[k].robots.empty() && (e.steps.empty() || last_[k].t > e.steps.back().t)) {
      e.steps.push_back(last_[k]);
    }
    e.complete = true;
  }
}

std::vector<Episode> EpisodeRecorder::Episodes() const {
  std::vector<Episode> out;
  for (const Episode& e : episodes_) {
    if (e.complete) out.push_back(e);
  }
  std::sort(out.begin(), out.end(),
            [](const Episode& a, const Episode& b) { return a.info.episode < b.info.episode; });
  return out;
}

TraceWriter::TraceWriter(std::ostream& out) : out_(out) {}
TraceWriter::~TraceWriter() = default;

void TraceWriter::BeginTrace(const RolloutHeader& header, const model::Model&,
                             const std::string&) {
  writer_ = std::make_unique<RolloutWriter>(out_, header);
}

void TraceWriter::BeginEpisode(const EpisodeInfo& info, std::int64_t) {
  if (!writer_) throw std::logic_error("TraceWriter: BeginEpisode before BeginTrace");
  writer_->BeginEpisode(info);
}

void TraceWriter::Step(int env, int episode, const StepRecord& step, std::int64_t) {
  if (!writer_) throw std::logic_error("TraceWriter: Step before BeginTrace");
  writer_->WriteStep(env, episode, step);
}

void TraceWriter::EndEpisode(int env, int episode, int steps, std::int64_t) {
  if (!writer_) throw std::logic_error("TraceWriter: EndEpisode before BeginTrace");
  writer_->EndEpisode(env, episode, steps);
}

void TraceWriter::EndTrace(const TraceEnd&) {
  if (writer_) writer_->Flush();
}

}  // namespace analysis::trace
