// libFuzzer target for the rollout reader (sim/rollout_io.h).
//
// Properties checked on every input:
//  1. ReadRollout either returns or throws RolloutError (anything else escapes and is reported
//     as a crash by libFuzzer; ASan/UBSan catch memory errors and undefined behaviour).
//  2. Whatever the reader accepts, the writer accepts (WriteRollout must not throw).
//  3. Reading that output again gives the same data (NaN-aware), and writing it again gives the
//     same bytes: the format is a fixed point after one round trip.
//  4. Reading the same bytes through RolloutReader in two pieces, as a follower of a growing
//     file does, yields the same records as reading them at once.
// An input starting with 'H' is read as a canned header line (N = 2, M = 2) followed by the
// rest of the input, so that mutations spend their time on records instead of on breaking the
// header. Seed corpus: tests/fuzz/corpus/rollout_reader/ (files named records_* use it).

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "analysis/trace/jsonl.h"

namespace {

constexpr char kCannedHeader[] =
    R"({"type":"header","format":"tihdp-rollout","version":1,"scenario_name":"fuzz",)"
    R"("scenario_yaml":"","team":"","priority_variant":"","seed":1,"num_robots":2,)"
    R"("num_objects":2,"control_period_s":0.1,"goal_radius_m":0.2,"robot_radius_m":0.1,)"
    R"("object_radius_m":0.2,"arena_half_extent_m":5})"
    "\n";

[[noreturn]] void Die(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_rollout_reader: %s: %s\n", what, detail.c_str());
  std::abort();
}

// Streams `text` into a reader in two pieces (split at `cut`) and counts records; returns -1 if
// the reader throws.
long CountRecordsInTwoPieces(const std::string& text, std::size_t cut) {
  // The header line must be complete before a reader can be constructed.
  const std::size_t pos = std::max(cut, text.find('\n') + 1);
  std::stringstream io;
  io << text.substr(0, pos);
  try {
    analysis::trace::RolloutReader reader(io, "fuzz");
    analysis::trace::RolloutRecord rec;
    long n = 0;
    while (reader.Next(&rec)) ++n;
    io << text.substr(pos);
    while (reader.Next(&rec)) ++n;
    return n;
  } catch (const analysis::trace::RolloutError&) {
    return -1;
  }
}

long CountRecords(const analysis::trace::Rollout& r) {
  long n = 0;
  for (const analysis::trace::Episode& ep : r.episodes) {
    n += 1 + static_cast<long>(ep.steps.size()) + (ep.complete ? 1 : 0);
  }
  return n;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  if (!text.empty() && text[0] == 'H') text = kCannedHeader + text.substr(1);
  analysis::trace::Rollout first;
  try {
    std::istringstream in(text);
    first = analysis::trace::ReadRollout(in, "fuzz");
  } catch (const analysis::trace::RolloutError&) {
    return 0;  // Corrupt input, reported as such: the expected outcome for most inputs.
  }

  // The writer writes the current version only; a version 1 file converts to it without loss
  // (the fields version 1 lacks are written as null / empty).
  first.header.version = analysis::trace::kRolloutFormatVersion;
  std::ostringstream out;
  analysis::trace::WriteRollout(out, first);  // Must not throw (property 2).
  analysis::trace::Rollout second;
  try {
    std::istringstream in(out.str());
    second = analysis::trace::ReadRollout(in, "rewritten");
  } catch (const analysis::trace::RolloutError& e) {
    Die("re-reading the written rollout failed", e.what());
  }
  std::string why;
  if (!analysis::trace::SameRolloutData(first, second, &why)) Die("round trip changed the data", why);
  std::ostringstream again;
  analysis::trace::WriteRollout(again, second);
  if (again.str() != out.str()) Die("second write differs from the first", "");

  const long streamed = CountRecordsInTwoPieces(text, text.size() / 2);
  if (streamed != CountRecords(first)) {
    Die("reading in two pieces gave a different record count",
        std::to_string(streamed) + " vs " + std::to_string(CountRecords(first)));
  }
  return 0;
}
