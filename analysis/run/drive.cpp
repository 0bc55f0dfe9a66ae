#include "analysis/run/drive.h"

#include <stdexcept>

#include "analysis/trace/observers.h"

namespace analysis {
namespace {

// Keeps the header, so that DriveResult can return it after the trace ended.
class HeaderKeeper final : public trace::TraceObserver {
 public:
  void BeginTrace(const trace::RolloutHeader& header, const model::Model&,
                  const std::string&) override {
    header_ = header;
  }
  void BeginEpisode(const trace::EpisodeInfo&, std::int64_t) override {}
  void Step(int, int, const trace::StepRecord&, std::int64_t) override {}
  void EndEpisode(int, int, int, std::int64_t) override {}
  void EndTrace(const trace::TraceEnd& end) override { end_ = end; }
  trace::RolloutHeader header_;
  trace::TraceEnd end_;
};

}  // namespace

DriveResult Drive(const TraceSource& source, const std::vector<trace::TraceObserver*>& observers) {
  HeaderKeeper keeper;
  std::vector<trace::TraceObserver*> all = observers;
  all.push_back(&keeper);
  trace::FanOut fan(all);  // throws for a null observer
  DriveResult result;
  if (const auto* fresh = std::get_if<FreshRun>(&source)) {
    if (fresh->model == nullptr) throw std::invalid_argument("Drive: FreshRun without a model");
    if (fresh->options.observer != nullptr) {
      throw std::invalid_argument("Drive: FreshRun options.observer must be null (Drive feeds "
                                  "the observers it is given)");
    }
    RunOptions o = fresh->options;
    o.observer = &fan;
    result.source = FreshSource(*fresh->model, fresh->team, o.seed);
    try {
      result.run = RunEpisodes(*fresh->model, fresh->team, o);
    } catch (const std::exception&) {
      // Before the trace began (bad options, a team that cannot be built): bad input, thrown.
      // After: the observers saw the stop in EndTrace, and so does the caller, below.
      if (!keeper.end_.failure) throw;
    }
  } else {
    const auto& file = std::get<RecordedTrace>(source);
    result.source = file.path;
    trace::FeedFile(file.path, fan, file.feed);
  }
  result.header = std::move(keeper.header_);
  result.end = std::move(keeper.end_);
  return result;
}

}  // namespace analysis
