// Tests of the rollout file format (analysis/trace/jsonl.h, specified in analysis/trace/format.md):
// round trips, streaming, truncation, and the exact error for each kind of corruption.

#include "analysis/trace/jsonl.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <streambuf>
#include <string>
#include <vector>

namespace analysis::trace {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

RolloutHeader MakeHeader(int n, int m) {
  RolloutHeader h;
  h.scenario_name = "two_heavy";
  h.scenario_yaml = "robots: 2\nobjects: [heavy]\n# \"quoted\" \\ and ünïcödé\n";
  h.team.name = "tihdp";
  h.team.seed = 99;
  h.team.priority = policy::PriorityConfig{policy::PriorityVariant::kPaper, 0.25, false};
  h.team_priority = RecordedPriority{.layer = true, .k_phi = true, .communication = true};
  h.producer = sim::Provenance{"tihdp 0.1.0", "abc123-dirty", "Release", "Some CPU @ 2 GHz"};
  h.seed = 1234567890123456789ull;
  h.num_robots = n;
  h.num_objects = m;
  h.control_period_s = 0.1;
  h.goal_radius_m = 0.25;
  h.robot_radius_m = 0.15;
  h.object_radius_m = 0.3;
  h.arena_half_extent_m = 5;
  return h;
}

EpisodeInfo MakeInfo(int env, int episode, int m) {
  EpisodeInfo info;
  info.env = env;
  info.episode = episode;
  info.seed = 1000u + static_cast<unsigned>(episode);
  for (int l = 0; l < m; ++l) {
    info.classes.push_back(l % 2 == 0 ? "heavy" : "light");
    info.masses_kg.push_back(2.5 + l);
    info.goal_x.push_back(1.0 / 3 + l);
    info.goal_y.push_back(-0.1 * l);
  }
  return info;
}

// Values vary with every index so that a swapped column or robot shows up as a difference.
StepRecord MakeStep(int t, int n, int m, bool internals, double base = 0) {
  StepRecord s;
  s.t = t;
  for (int i = 0; i < n; ++i) {
    const double v = base + t + 0.01 * i;
    s.robots.push_back({v, v + 0.1, 0.2, 0.3 * v, -0.4, 0.5, 0.6, -0.7, (t + i) % 9 - 1});
    if (internals) {
      policy::RobotInternals in;
      for (int l = 0; l < m; ++l) in.priority.push_back(0.1 * l - 0.05 * i);
      in.target = i % (m + 1) - 1;
      in.alpha = i % 2;
      in.beta = (i + 1) % 2;
      in.c = {1, -1, 1};
      s.internals.push_back(in);
    }
  }
  for (int l = 0; l < m; ++l) {
    const double v = base - t - 0.01 * l;
    s.objects.push_back({v, 2 * v, 0.1, 0.0, -0.0, 1e-300, l % 2 == 1, 0.125 * t});
  }
  return s;
}

// Two environments written the way a batched recorder writes them: step t of env 0 and env 1,
// then t + 1, with episodes 7 (env 0) and 3 (env 1).
std::string WriteInterleaved(bool internals, Rollout* expected) {
  const int n = 3, m = 2, steps = 4;
  std::ostringstream out;
  expected->header = MakeHeader(n, m);
  expected->episodes.clear();
  RolloutWriter w(out, expected->header);
  for (const auto& [env, ep] : {std::pair{0, 7}, std::pair{1, 3}}) {
    w.BeginEpisode(MakeInfo(env, ep, m));
    expected->episodes.push_back({MakeInfo(env, ep, m), {}, true});
  }
  for (int t = 0; t < steps; ++t) {
    for (int e = 0; e < 2; ++e) {
      const StepRecord s = MakeStep(t, n, m, internals, 10.0 * e);
      w.WriteStep(expected->episodes[e].info.env, expected->episodes[e].info.episode, s);
      expected->episodes[e].steps.push_back(s);
    }
  }
  w.EndEpisode(1, 3, steps);
  w.EndEpisode(0, 7, steps);
  w.Flush();
  return out.str();
}

// A path of its own per process, so that concurrent test runs (ctest -j, two build trees) do
// not share files.
std::filesystem::path ScratchPath(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("rollout_io_test_" + std::to_string(::getpid()) + "_" + name);
}

Rollout ReadString(const std::string& text, const RolloutReaderOptions& options = {}) {
  std::istringstream in(text);
  return ReadRollout(in, "mem", options);
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// Reads `text`, expecting a RolloutError at `line` whose reason contains `reason`.
void ExpectError(const std::string& text, std::int64_t line, const std::string& reason,
                 const RolloutReaderOptions& options = {}) {
  try {
    ReadString(text, options);
    ADD_FAILURE() << "no error; expected line " << line << ": " << reason;
  } catch (const RolloutError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.source(), "mem");
    EXPECT_THAT(e.reason(), HasSubstr(reason));
    EXPECT_EQ(std::string(e.what()), "mem:" + std::to_string(line) + ": " + e.reason());
  }
}

// A valid file (N = 2, M = 1) whose lines the corruption tests replace one at a time.
// Lines: 1 header, 2 episode (0, 0), 3 step t=0, 4 step t=1, 5 episode_end.
std::vector<std::string> BaseLines() {
  Rollout r;
  r.header = MakeHeader(2, 1);
  Episode ep{MakeInfo(0, 0, 1), {MakeStep(0, 2, 1, true), MakeStep(1, 2, 1, true)}, true};
  r.episodes.push_back(ep);
  std::ostringstream out;
  WriteRollout(out, r);
  return Lines(out.str());
}

const std::string kHeader21 =
    R"({"type":"header","format":"tihdp-rollout","version":1,"scenario_name":"s",)"
    R"("scenario_yaml":"","team":"","priority_variant":"","seed":0,"num_robots":2,)"
    R"("num_objects":1,"control_period_s":0.1,"goal_radius_m":0,"robot_radius_m":0,)"
    R"("object_radius_m":0,"arena_half_extent_m":0})";
// A version 2 header with the given team and producer objects (N = 2, M = 1).
std::string V2Header(const std::string& team, const std::string& producer) {
  return R"({"type":"header","format":"tihdp-rollout","version":2,"scenario_name":"s",)"
         R"("scenario_yaml":"","team":)" + team + R"(,"producer":)" + producer +
         R"(,"seed":0,"num_robots":2,"num_objects":1,"control_period_s":0.1,"goal_radius_m":0,)"
         R"("robot_radius_m":0,"object_radius_m":0,"arena_half_extent_m":0})";
}
const std::string kGreedyTeam = R"({"name":"greedy","seed":1,"priority":null,"policy_file":""})";
const std::string kProducer = R"({"tool":"t","commit":"c","build_type":"b","cpu":"x"})";
const std::string kEpisode00 =
    R"({"type":"episode","env":0,"episode":0,"seed":1,"classes":["heavy"],"masses_kg":[1],)"
    R"("goals":[[0,0]]})";
std::string Step(int t, const std::string& robots = "[[0,0,0,0,0,0,0,0,-1],[0,0,0,0,0,0,0,0,-1]]",
                 const std::string& objects = "[[0,0,0,0,0,0,0,0]]", int env = 0, int ep = 0) {
  return R"({"type":"step","env":)" + std::to_string(env) + R"(,"episode":)" + std::to_string(ep) +
         R"(,"t":)" + std::to_string(t) + R"(,"robots":)" + robots + R"(,"objects":)" + objects +
         "}";
}

// ---------------------------------------------------------------------------------------------
// Round trips.

TEST(RolloutIoTest, RoundTripTwoEnvsInterleavedWithInternals) {
  Rollout expected;
  const std::string text = WriteInterleaved(/*internals=*/true, &expected);
  const Rollout got = ReadString(text);
  std::string why;
  EXPECT_TRUE(SameRolloutData(expected, got, &why)) << why;
  EXPECT_TRUE(got.warnings.empty());
  ASSERT_EQ(got.episodes.size(), 2u);
  EXPECT_EQ(got.episodes[0].info.episode, 7);  // Order of first appearance, not of the key.
  EXPECT_EQ(got.episodes[1].info.env, 1);
  EXPECT_EQ(got.episodes[1].steps[2].internals[1].c, (std::vector<int>{1, -1, 1}));
}

// A shielded team: the header's shield settings and each robot's decision (chosen and sent
// command, action, condition) survive the file, and a bad one names its field.
TEST(RolloutIoTest, RoundTripOfAShieldedTeam) {
  Rollout r;
  r.header = MakeHeader(2, 1);
  r.header.team.shield.enabled = true;
  r.header.team.shield.gamma = 0.25;
  r.header.team.shield.clearance_robot_m = 0.07;
  Episode ep{MakeInfo(0, 0, 1), {MakeStep(0, 2, 1, true), MakeStep(1, 2, 1, true)}, true};
  policy::ShieldDecision d;
  d.chosen = {0.26f, -1.82f};
  d.chosen_discrete = 7;
  d.sent = {0.0625f, 0.5f};
  d.action = policy::ShieldAction::kReplaced;
  d.condition = policy::ShieldCondition::kPushedObject;
  ep.steps[1].internals[1].shield = d;
  ep.steps[1].internals[0].shield = policy::ShieldDecision{};
  r.episodes.push_back(ep);
  std::ostringstream out;
  WriteRollout(out, r);
  const Rollout got = ReadString(out.str());
  std::string why;
  EXPECT_TRUE(SameRolloutData(r, got, &why)) << why;
  EXPECT_TRUE(got.header.team.shield.enabled);
  EXPECT_DOUBLE_EQ(got.header.team.shield.gamma, 0.25);
  ASSERT_TRUE(got.episodes[0].steps[1].internals[1].shield.has_value());
  EXPECT_EQ(got.episodes[0].steps[1].internals[1].shield->condition,
            policy::ShieldCondition::kPushedObject);
  EXPECT_FALSE(got.episodes[0].steps[0].internals[0].shield.has_value());
  // A changed decision is a difference.
  Rollout other = got;
  other.episodes[0].steps[1].internals[1].shield->sent.v_mps = 0.1f;
  EXPECT_FALSE(SameRolloutData(r, other, &why));
  EXPECT_THAT(why, HasSubstr("internals[1].shield.sent_v"));

  std::vector<std::string> lines = Lines(out.str());
  std::string bad = lines[3];
  const std::size_t at = bad.find("\"shield\":[");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, bad.find(']', at) - at + 1, "\"shield\":[0,0,-1,0,0,5,0]");
  std::string text;
  for (std::size_t k = 0; k < lines.size(); ++k) text += (k == 3 ? bad : lines[k]) + "\n";
  EXPECT_THAT([&] { ReadString(text); },
              ::testing::ThrowsMessage<RolloutError>(HasSubstr("mem:4: ")));
  std::string header = lines[0];
  const std::size_t g = header.find("\"gamma\":0.25");
  ASSERT_NE(g, std::string::npos);
  header.replace(g, 12, "\"gamma\":2.00");
  text.clear();
  for (std::size_t k = 0; k < lines.size(); ++k) text += (k == 0 ? header : lines[k]) + "\n";
  EXPECT_THAT([&] { ReadString(text); },
              ::testing::ThrowsMessage<RolloutError>(HasSubstr("gamma = 2")));
}

TEST(RolloutIoTest, RoundTripWithoutInternals) {
  Rollout expected;
  const std::string text = WriteInterleaved(/*internals=*/false, &expected);
  EXPECT_THAT(text, Not(HasSubstr("internals")));
  const Rollout got = ReadString(text);
  std::string why;
  EXPECT_TRUE(SameRolloutData(expected, got, &why)) << why;
  EXPECT_TRUE(got.episodes[0].steps[0].internals.empty());
}

TEST(RolloutIoTest, WriteReadWriteGivesTheSameBytes) {
  Rollout expected;
  const std::string text = WriteInterleaved(true, &expected);
  std::ostringstream again;
  WriteRollout(again, ReadString(text));
  // Not equal to `text` (that one is interleaved), but stable from then on.
  std::ostringstream third;
  WriteRollout(third, ReadString(again.str()));
  EXPECT_EQ(again.str(), third.str());
}

TEST(RolloutIoTest, NonFiniteValuesSurviveAsTheValues) {
  Rollout r;
  r.header = MakeHeader(1, 1);
  r.header.control_period_s = kNaN;
  Episode ep{MakeInfo(0, 0, 1), {MakeStep(0, 1, 1, true)}, true};
  ep.info.masses_kg[0] = kInf;
  ep.info.goal_y[0] = -kInf;
  ep.steps[0].robots[0].x = kNaN;
  ep.steps[0].robots[0].cmd_omega = -kInf;
  ep.steps[0].objects[0].reward = kNaN;
  ep.steps[0].internals[0].priority[0] = kInf;
  r.episodes.push_back(ep);
  std::ostringstream out;
  WriteRollout(out, r);
  EXPECT_THAT(out.str(), HasSubstr(R"("control_period_s":"nan")"));
  EXPECT_THAT(out.str(), HasSubstr(R"("masses_kg":["inf"])"));
  EXPECT_THAT(out.str(), Not(HasSubstr("null")));

  const Rollout got = ReadString(out.str());
  std::string why;
  EXPECT_TRUE(SameRolloutData(r, got, &why)) << why;
  EXPECT_TRUE(std::isnan(got.header.control_period_s));
  EXPECT_EQ(got.episodes[0].info.masses_kg[0], kInf);
  EXPECT_EQ(got.episodes[0].info.goal_y[0], -kInf);
  EXPECT_TRUE(std::isnan(got.episodes[0].steps[0].robots[0].x));
  EXPECT_EQ(got.episodes[0].steps[0].robots[0].cmd_omega, -kInf);
  EXPECT_TRUE(std::isnan(got.episodes[0].steps[0].objects[0].reward));
  EXPECT_EQ(got.episodes[0].steps[0].internals[0].priority[0], kInf);
}

TEST(RolloutIoTest, HugeSeedsRoundTripExactly) {
  Rollout r;
  r.header = MakeHeader(1, 0);
  r.header.seed = std::numeric_limits<std::uint64_t>::max();
  Episode ep{MakeInfo(0, 0, 0), {}, false};
  ep.info.seed = (std::uint64_t{1} << 63) + 1;  // Not representable as a double.
  r.episodes.push_back(ep);
  std::ostringstream out;
  WriteRollout(out, r);
  EXPECT_THAT(out.str(), HasSubstr("18446744073709551615"));
  const Rollout got = ReadString(out.str());
  EXPECT_EQ(got.header.seed, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(got.episodes[0].info.seed, (std::uint64_t{1} << 63) + 1);
}

TEST(RolloutIoTest, DoublesRoundTripBitForBit) {
  const std::vector<double> values = {0.1,
                                      1.0 / 3,
                                      -0.0,
                                      std::numeric_limits<double>::denorm_min(),
                                      std::numeric_limits<double>::min(),
                                      std::numeric_limits<double>::max(),
                                      -std::numeric_limits<double>::max(),
                                      1e20,
                                      std::ldexp(1.0, 60),
                                      std::ldexp(1.0, 64) * 3,
                                      123456789.0,
                                      -9007199254740993.0,
                                      std::nextafter(1.0, 2.0)};
  Rollout r;
  r.header = MakeHeader(1, static_cast<int>(values.size()));
  Episode ep{MakeInfo(0, 0, r.header.num_objects), {}, true};
  ep.info.masses_kg = values;
  StepRecord s = MakeStep(0, 1, r.header.num_objects, true);
  s.internals[0].priority = values;
  ep.steps.push_back(s);
  r.episodes.push_back(ep);
  std::ostringstream out;
  WriteRollout(out, r);
  const Rollout got = ReadString(out.str());
  for (std::size_t i = 0; i < values.size(); ++i) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(got.episodes[0].info.masses_kg[i]),
              std::bit_cast<std::uint64_t>(values[i]))
        << "value " << i << " = " << values[i];
  }
  std::string why;
  EXPECT_TRUE(SameRolloutData(r, got, &why)) << why;
}

// Property: any rollout, including NaN/inf/-0 (which rc's arbitrary<double> never generates),
// survives write + read.
RC_GTEST_PROP(RolloutIoProperty, WriteThenReadIsIdentity, ()) {
  const auto special = rc::gen::element(kNaN, kInf, -kInf, -0.0, 0.0, 1e-310, 0.1);
  const auto value = rc::gen::oneOf(rc::gen::arbitrary<double>(), special);
  const int n = *rc::gen::inRange(0, 4);
  const int m = *rc::gen::inRange(0, 4);
  Rollout r;
  r.header = MakeHeader(n, m);
  r.header.seed = *rc::gen::arbitrary<std::uint64_t>();
  r.header.goal_radius_m = *value;
  const int episodes = *rc::gen::inRange(0, 3);
  for (int e = 0; e < episodes; ++e) {
    Episode ep{MakeInfo(e % 2, e, m), {}, *rc::gen::arbitrary<bool>()};
    ep.info.seed = *rc::gen::arbitrary<std::uint64_t>();
    for (double& x : ep.info.masses_kg) x = *value;
    const bool internals = *rc::gen::arbitrary<bool>();
    const int steps = *rc::gen::inRange(0, 4);
    for (int t = 0; t < steps; ++t) {
      StepRecord s = MakeStep(2 * t, n, m, internals);
      for (RobotFrame& f : s.robots) {
        f.x = *value;
        f.omega = *value;
        f.cmd_discrete = *rc::gen::arbitrary<int>();
      }
      for (ObjectFrame& o : s.objects) o.reward = *value;
      for (policy::RobotInternals& in : s.internals) {
        for (double& p : in.priority) p = *value;
        in.alpha = *rc::gen::arbitrary<int>();
      }
      ep.steps.push_back(s);
    }
    r.episodes.push_back(ep);
  }
  std::ostringstream out;
  WriteRollout(out, r);
  std::string why;
  RC_ASSERT(SameRolloutData(r, ReadString(out.str()), &why));
}

// ---------------------------------------------------------------------------------------------
// Streaming.

TEST(RolloutIoTest, StreamingReaderYieldsRecordsInFileOrder) {
  Rollout expected;
  std::istringstream in(WriteInterleaved(true, &expected));
  RolloutReader reader(in, "mem");
  EXPECT_EQ(reader.header().num_robots, 3);
  EXPECT_EQ(reader.lines_read(), 1);
  using K = RolloutRecord::Kind;
  RolloutRecord rec;
  std::vector<std::string> seen;
  while (reader.Next(&rec)) {
    std::string s = rec.kind == K::kEpisodeBegin ? "B" : rec.kind == K::kStep ? "S" : "E";
    s += std::to_string(rec.env) + "/" + std::to_string(rec.episode);
    if (rec.kind == K::kStep) s += "@" + std::to_string(rec.step.t);
    s += "#" + std::to_string(rec.episode_ordinal) + ":" + std::to_string(rec.line);
    seen.push_back(s);
  }
  const std::vector<std::string> want = {"B0/7#0:2",    "B1/3#1:3",    "S0/7@0#0:4", "S1/3@0#1:5",
                                         "S0/7@1#0:6",  "S1/3@1#1:7",  "S0/7@2#0:8", "S1/3@2#1:9",
                                         "S0/7@3#0:10", "S1/3@3#1:11", "E1/3#1:12",  "E0/7#0:13"};
  EXPECT_EQ(seen, want);
  EXPECT_FALSE(reader.has_partial_line());
  EXPECT_TRUE(reader.EndOfInputWarnings().empty());
}

TEST(RolloutIoTest, StreamingReaderFollowsAGrowingStream) {
  const std::vector<std::string> lines = BaseLines();
  std::stringstream io;
  io << lines[0] << "\n" << lines[1] << "\n";
  RolloutReader reader(io, "mem");
  RolloutRecord rec;
  ASSERT_TRUE(reader.Next(&rec));
  EXPECT_EQ(rec.kind, RolloutRecord::Kind::kEpisodeBegin);
  EXPECT_FALSE(reader.Next(&rec));  // Nothing more yet.

  io << lines[2].substr(0, 20);  // The writer is mid-line.
  EXPECT_FALSE(reader.Next(&rec));
  EXPECT_TRUE(reader.has_partial_line());
  EXPECT_THAT(reader.EndOfInputWarnings()[0], HasSubstr("mem:3: truncated"));

  io << lines[2].substr(20) << "\n";
  ASSERT_TRUE(reader.Next(&rec));
  EXPECT_EQ(rec.kind, RolloutRecord::Kind::kStep);
  EXPECT_EQ(rec.line, 3);
  EXPECT_FALSE(reader.has_partial_line());
}

TEST(RolloutIoTest, StreamingReaderFollowsAFileBeingWritten) {
  const std::string path = ScratchPath("follow.jsonl").string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  RolloutWriter writer(out, MakeHeader(2, 1));  // Flushes the header.
  std::ifstream in(path, std::ios::binary);
  RolloutReader reader(in, path);
  RolloutRecord rec;
  EXPECT_FALSE(reader.Next(&rec));
  writer.BeginEpisode(MakeInfo(0, 0, 1));
  writer.WriteStep(0, 0, MakeStep(0, 2, 1, false));
  writer.Flush();
  ASSERT_TRUE(reader.Next(&rec));
  EXPECT_EQ(rec.kind, RolloutRecord::Kind::kEpisodeBegin);
  ASSERT_TRUE(reader.Next(&rec));
  EXPECT_EQ(rec.kind, RolloutRecord::Kind::kStep);
  EXPECT_FALSE(reader.Next(&rec));
  writer.EndEpisode(0, 0, 1);
  ASSERT_TRUE(reader.Next(&rec));
  EXPECT_EQ(rec.kind, RolloutRecord::Kind::kEpisodeEnd);
  std::filesystem::remove(path);
}

// ---------------------------------------------------------------------------------------------
// Truncation.

TEST(RolloutIoTest, TruncatedLastLineIsIgnoredWithAWarning) {
  Rollout expected;
  const std::string text = WriteInterleaved(true, &expected);
  std::vector<std::string> lines = Lines(text);
  lines.resize(11);  // Drop both episode_end records: the last line is step t=3 of env 1.
  const std::string full = Join(lines);
  const std::size_t last_start = full.size() - lines.back().size() - 1;
  for (const std::size_t keep : {std::size_t{1}, std::size_t{17}, lines.back().size() / 2,
                                 lines.back().size() - 1, lines.back().size()}) {
    SCOPED_TRACE("kept " + std::to_string(keep) + " bytes of the last line");
    const Rollout got = ReadString(full.substr(0, last_start + keep));
    ASSERT_EQ(got.episodes.size(), 2u);
    EXPECT_EQ(got.episodes[0].steps.size(), 4u);
    EXPECT_EQ(got.episodes[1].steps.size(), 3u);  // Up to the last complete step.
    EXPECT_EQ(got.episodes[1].steps.back().t, 2);
    EXPECT_FALSE(got.episodes[0].complete);
    ASSERT_EQ(got.warnings.size(), 3u);
    EXPECT_EQ(got.warnings[0], "mem:11: truncated: last line incomplete, ignored");
    EXPECT_EQ(got.warnings[1],
              "mem:2: episode env=0 episode=7 incomplete: no episode_end record (4 steps read), "
              "complete=false");
    EXPECT_EQ(got.warnings[2],
              "mem:3: episode env=1 episode=3 incomplete: no episode_end record (3 steps read), "
              "complete=false");
  }
  // Cut exactly after a '\n': nothing is truncated, the episodes are just incomplete.
  const Rollout got = ReadString(full);
  EXPECT_EQ(got.episodes[1].steps.size(), 4u);
  ASSERT_EQ(got.warnings.size(), 2u);
  EXPECT_THAT(got.warnings[0], StartsWith("mem:2: episode env=0 episode=7 incomplete"));
}

TEST(RolloutIoTest, TruncatedCorruptLookingLastLineIsStillTruncation) {
  // A partial line is never parsed, whatever it holds.
  const Rollout got = ReadString(kHeader21 + "\n" + kEpisode00 + "\n{\"type\":\"st");
  EXPECT_EQ(got.episodes.size(), 1u);
  EXPECT_EQ(got.warnings[0], "mem:3: truncated: last line incomplete, ignored");
}

TEST(RolloutIoTest, CompleteButBrokenLastLineIsCorruption) {
  ExpectError(kHeader21 + "\n" + kEpisode00 + "\n{\"type\":\"st\n", 3, "invalid JSON at column");
}

TEST(RolloutIoTest, EmptyFileAndTruncatedHeader) {
  ExpectError("", 1, "empty file, no header");
  ExpectError(kHeader21.substr(0, 30), 1, "truncated: header line incomplete");
  ExpectError(kHeader21, 1, "truncated: header line incomplete");  // Valid JSON, but no '\n'.
}

// ---------------------------------------------------------------------------------------------
// Corruption: each case replaces one line of BaseLines() and checks the line and the message.

struct CorruptCase {
  const char* name;
  std::size_t line_index;  // 0-based index into BaseLines(); the error is on line_index + 1.
  std::string replacement;
  std::string reason;
};

class RolloutCorruptionTest : public ::testing::TestWithParam<CorruptCase> {};

TEST_P(RolloutCorruptionTest, ThrowsWithLineAndReason) {
  const CorruptCase& c = GetParam();
  std::vector<std::string> lines = BaseLines();
  ASSERT_LT(c.line_index, lines.size());
  lines[c.line_index] = c.replacement;
  ExpectError(Join(lines), static_cast<std::int64_t>(c.line_index) + 1, c.reason);
}

const std::string kRobots2 = "[[0,0,0,0,0,0,0,0,-1],[0,0,0,0,0,0,0,0,-1]]";

INSTANTIATE_TEST_SUITE_P(
    AllKinds, RolloutCorruptionTest,
    ::testing::Values(
        CorruptCase{"BadJson", 2, R"({"type":"step","env":0,)", "invalid JSON at column"},
        CorruptCase{"NotAnObject", 2, "[1,2,3]", "expected a JSON object, got array"},
        CorruptCase{"BlankLine", 2, "  ", "blank line"},
        CorruptCase{"MissingType", 2, R"({"env":0})", R"(record: missing field "type")"},
        CorruptCase{"UnknownType", 2, R"({"type":"stop"})", R"(unknown record type "stop")"},
        CorruptCase{"SecondHeader", 2, kHeader21, "unexpected second header record"},
        CorruptCase{"MissingT", 2, R"({"type":"step","env":0,"episode":0,"robots":[]})",
                    R"(step: missing field "t")"},
        CorruptCase{"FloatT", 2, R"({"type":"step","env":0,"episode":0,"t":1.5})",
                    R"(step: field "t": expected an integer, got float)"},
        CorruptCase{"NegativeEnv", 2, R"({"type":"step","env":-1,"episode":0,"t":0})",
                    R"(step: field "env": -1 out of range [0, 2147483647])"},
        CorruptCase{"HugeEpisode", 2, R"({"type":"step","env":0,"episode":99999999999,"t":0})",
                    R"(step: field "episode": 99999999999 out of range)"},
        CorruptCase{"MistypedDouble", 2,
                    Step(0, R"([[0,0,0,0,0,0,0,0,-1],[0,0,0,"NaN",0,0,0,0,-1]])"),
                    R"m(step: field "robots[1][3] (vx)": expected a number or "nan", "inf", )m"
                    R"("-inf", got string "NaN")"},
        CorruptCase{"NullDouble", 2, Step(0, kRobots2, "[[0,0,null,0,0,0,0,0]]"),
                    R"m(field "objects[0][2] (theta)": expected a number or "nan", "inf", )m"
                    R"("-inf", got null)"},
        CorruptCase{"FloatDiscreteAction", 2,
                    Step(0, R"([[0,0,0,0,0,0,0,0,2.0],[0,0,0,0,0,0,0,0,-1]])"),
                    R"m(field "robots[0][8] (cmd_discrete)": expected an integer, got float)m"},
        CorruptCase{"TooFewRobots", 2, Step(0, "[[0,0,0,0,0,0,0,0,-1]]"),
                    R"(step: field "robots": has 1 entries, expected 2 (num_robots))"},
        CorruptCase{"ShortRobotFrame", 2, Step(0, "[[0,0,0,0,0,0,0,0,-1],[0,0,0,0,0,0,0,0]]"),
                    R"(field "robots[1]": has 8 entries, expected 9 ([x, y, theta, vx, vy, )"
                    R"(omega, cmd_v, cmd_omega, cmd_discrete]))"},
        CorruptCase{"TooManyObjects", 2, Step(0, kRobots2, "[[0,0,0,0,0,0,0,0],[0,0,0,0,0,0,0,0]]"),
                    R"(field "objects": has 2 entries, expected 1 (num_objects))"},
        CorruptCase{"DeliveredTwo", 2, Step(0, kRobots2, "[[0,0,0,0,0,0,2,0]]"),
                    R"m(field "objects[0][6] (delivered)": expected 0 or 1, got 2)m"},
        CorruptCase{"RobotsNotArray", 2, Step(0, R"({"a":1})"),
                    R"(field "robots": expected an array, got object)"},
        CorruptCase{
            "InternalsWrongCount", 2,
            Step(0).substr(0, Step(0).size() - 1) +
                R"(,"internals":[{"priority":[],"target":0,"alpha":0,"beta":0,"c":[]}]})",
            R"(field "internals": has 1 entries, expected 2 (num_robots, or omit the field))"},
        CorruptCase{"InternalsMissingField", 2,
                    Step(0).substr(0, Step(0).size() - 1) +
                        R"(,"internals":[{"priority":[],"target":0,"alpha":0,"beta":0,"c":[]},)"
                        R"({"priority":[],"target":0,"alpha":0,"c":[]}]})",
                    R"(step: missing field "internals[1].beta")"},
        CorruptCase{
            "PriorityWrongSize", 2,
            Step(0).substr(0, Step(0).size() - 1) +
                R"(,"internals":[{"priority":[1,2],"target":0,"alpha":0,"beta":0,"c":[]},)"
                R"({"priority":[],"target":0,"alpha":0,"beta":0,"c":[]}]})",
            R"(field "internals[0].priority": has 2 entries, expected 0 or 1 (num_objects))"},
        CorruptCase{"CommandNotInt", 2,
                    Step(0).substr(0, Step(0).size() - 1) +
                        R"(,"internals":[{"priority":[],"target":0,"alpha":0,"beta":0,"c":[1]},)"
                        R"({"priority":[],"target":0,"alpha":0,"beta":0,"c":[1,true]}]})",
                    R"(field "internals[1].c[1]": expected an integer, got boolean)"},
        CorruptCase{"StepForUnstartedEpisode", 2, Step(0, kRobots2, "[[0,0,0,0,0,0,0,0]]", 1, 0),
                    "step: episode env=1 episode=0 was never started (no \"episode\" record before "
                    "this one)"},
        CorruptCase{"TimeGoesBackwards", 3, Step(0),
                    R"(step: field "t": 0 does not increase (the previous step of env=0 )"
                    R"(episode=0 has t = 0, line 3))"},
        CorruptCase{
            "DuplicateEpisodeStart", 2, kEpisode00,
            "episode: duplicate start of episode env=0 episode=0 (first started at line 2)"},
        CorruptCase{
            "EndStepCountMismatch", 4, R"({"type":"episode_end","env":0,"episode":0,"steps":3})",
            R"(episode_end: field "steps": 3 but episode env=0 episode=0 has 2 step records)"},
        CorruptCase{"EndForUnstartedEpisode", 4,
                    R"({"type":"episode_end","env":0,"episode":5,"steps":0})",
                    "episode_end: episode env=0 episode=5 was never started"},
        CorruptCase{"WrongClassCount", 1,
                    R"({"type":"episode","env":0,"episode":0,"seed":1,"classes":[],)"
                    R"("masses_kg":[1],"goals":[[0,0]]})",
                    R"(episode: field "classes": has 0 entries, expected 1 (num_objects))"},
        CorruptCase{"GoalNotPair", 1,
                    R"({"type":"episode","env":0,"episode":0,"seed":1,"classes":["a"],)"
                    R"("masses_kg":[1],"goals":[[0]]})",
                    R"(episode: field "goals[0]": has 1 entries, expected 2 ([x, y]))"},
        CorruptCase{"NegativeSeed", 1,
                    R"({"type":"episode","env":0,"episode":0,"seed":-1,"classes":["a"],)"
                    R"("masses_kg":[1],"goals":[[0,0]]})",
                    R"(episode: field "seed": expected an unsigned 64-bit integer, got negative)"},
        CorruptCase{"SeedTooBig", 1,
                    R"({"type":"episode","env":0,"episode":0,"seed":18446744073709551616,)"
                    R"("classes":["a"],"masses_kg":[1],"goals":[[0,0]]})",
                    R"(field "seed": expected an unsigned 64-bit integer, got float)"},
        CorruptCase{"HeaderMissing", 0, kEpisode00,
                    R"(header missing: the first record has type "episode")"},
        CorruptCase{"WrongFormat", 0, R"({"type":"header","format":"tihdp-rollouts","version":1})",
                    R"(header: field "format": expected "tihdp-rollout", got "tihdp-rollouts")"},
        CorruptCase{"UnsupportedVersion", 0,
                    R"({"type":"header","format":"tihdp-rollout","version":3,"whatever":1})",
                    "header: field \"version\": unsupported version 3 (this reader supports "
                    "versions 1 to 2)"},
        CorruptCase{"VersionZero", 0,
                    R"({"type":"header","format":"tihdp-rollout","version":0})",
                    "unsupported version 0 (this reader supports versions 1 to 2)"},
        CorruptCase{"StringVersion", 0,
                    R"({"type":"header","format":"tihdp-rollout","version":"1"})",
                    R"(unsupported version string "1" (this reader supports versions 1 to 2))"},
        CorruptCase{"V2TeamNotAnObject", 0, V2Header(R"("greedy")", kProducer),
                    R"(header: field "team": expected an object, got string "greedy")"},
        CorruptCase{"V2TeamMissingSeed", 0,
                    V2Header(R"({"name":"greedy","priority":null,"policy_file":""})", kProducer),
                    R"(header.team: missing field "seed")"},
        CorruptCase{"V2PriorityCommunicationNotBool", 0,
                    V2Header(R"({"name":"p","seed":1,"priority":{"variant":"paper","k_phi":0.1,)"
                             R"("communication":1},"policy_file":""})",
                             kProducer),
                    R"(header.team.priority: field "communication": expected true or false, got integer)"},
        CorruptCase{"V2ProducerMissingCpu", 0,
                    V2Header(kGreedyTeam, R"({"tool":"t","commit":"c","build_type":"b"})"),
                    R"(header.producer: missing field "cpu")"},
        CorruptCase{"HeaderMissingField", 0,
                    R"({"type":"header","format":"tihdp-rollout","version":1,"scenario_name":"s"})",
                    R"(header: missing field "scenario_yaml")"},
        CorruptCase{"HeaderHugeRobotCount", 0,
                    [] {
                      std::string h = kHeader21;
                      h.replace(h.find(R"("num_robots":2)"), 14,
                                R"("num_robots":1000000000000000000)");
                      return h;
                    }(),
                    R"(header: field "num_robots": 1000000000000000000 out of range [0, 4096])"},
        CorruptCase{"HeaderFloatRobotCount", 0,
                    [] {
                      std::string h = kHeader21;
                      h.replace(h.find(R"("num_robots":2)"), 14, R"("num_robots":1e18)");
                      return h;
                    }(),
                    R"(header: field "num_robots": expected an integer, got float)"},
        CorruptCase{"InvalidUtf8", 1, "{\"type\":\"episode\",\"x\":\"\xff\"}", "invalid JSON"},
        CorruptCase{"DeepNesting", 2, std::string(100000, '[') + std::string(100000, ']'),
                    "nesting deeper than 16 levels"},
        CorruptCase{"DeepNestingInObject", 2,
                    R"({"type":"step","x":)" + std::string(5000, '[') + "}",
                    "nesting deeper than 16 levels"},
        CorruptCase{"NumberOverflow", 2, Step(0, kRobots2, "[[1e400,0,0,0,0,0,0,0]]"),
                    "invalid JSON"}),
    [](const ::testing::TestParamInfo<CorruptCase>& info) { return info.param.name; });

TEST(RolloutIoTest, StepAfterEpisodeEndIsCorruption) {
  std::vector<std::string> lines = BaseLines();
  lines.push_back(Step(5));
  ExpectError(Join(lines), 6,
              "step: episode env=0 episode=0 already ended (episode_end at line 5)");
}

TEST(RolloutIoTest, TimeGoingBackwardsIsCorruption) {
  ExpectError(kHeader21 + "\n" + kEpisode00 + "\n" + Step(5) + "\n" + Step(4) + "\n", 4,
              R"(step: field "t": 4 does not increase (the previous step of env=0 episode=0 has )"
              R"(t = 5, line 3))");
}

TEST(RolloutIoTest, OverlongLinesAreRejectedWithoutReadingThemWhole) {
  RolloutReaderOptions small;
  small.max_line_bytes = 500;
  const std::string head = kHeader21 + "\n" + kEpisode00 + "\n";
  const std::string big = R"({"type":"step","pad":")" + std::string(1000, 'x') + "\"}";
  ExpectError(head + big + "\n", 3, "line longer than the limit of 500 bytes", small);
  ExpectError(head + big, 3, "line longer than the limit of 500 bytes", small);  // No '\n'.
  ExpectError(std::string(1000, ' '), 1, "line longer than the limit of 500 bytes", small);
  // The default limit (64 MiB) is far above real lines but well below memory exhaustion.
  EXPECT_EQ(RolloutReaderOptions{}.max_line_bytes, std::size_t{64} << 20);
}

// An endless line (a hostile or broken producer) fails at the default 64 MiB cap instead of
// exhausting memory; if the cap did not hold, this test would never end.
class EndlessBuf : public std::streambuf {
 public:
  EndlessBuf() : chunk_(1 << 16, 'x') {}

 protected:
  int_type underflow() override {
    setg(chunk_.data(), chunk_.data(), chunk_.data() + chunk_.size());
    return traits_type::to_int_type(chunk_[0]);
  }

 private:
  std::string chunk_;
};

TEST(RolloutIoTest, DefaultLineCapStopsAnEndlessLine) {
  EndlessBuf buf;
  std::istream in(&buf);
  try {
    ReadRollout(in, "endless");
    ADD_FAILURE() << "no error";
  } catch (const RolloutError& e) {
    EXPECT_EQ(std::string(e.what()), "endless:1: line longer than the limit of 67108864 bytes");
  }
}

TEST(RolloutIoTest, DeepNestingInATruncatedLineIsJustTruncation) {
  const Rollout got = ReadString(kHeader21 + "\n" + std::string(100000, '['));
  EXPECT_EQ(got.warnings.at(0), "mem:2: truncated: last line incomplete, ignored");
}

TEST(RolloutIoTest, UnknownFieldsAreIgnored) {
  std::string step = Step(0);
  step.insert(1, R"("future_field":[1,{"a":2}],)");
  const Rollout got = ReadString(kHeader21 + "\n" + kEpisode00 + "\n" + step + "\n");
  EXPECT_EQ(got.episodes.at(0).steps.size(), 1u);
}

TEST(RolloutIoTest, CrlfLineEndingsAreAccepted) {
  const Rollout got = ReadString(kHeader21 + "\r\n" + kEpisode00 + "\r\n" + Step(0) + "\r\n");
  EXPECT_EQ(got.episodes.at(0).steps.size(), 1u);
}

// A stream buffer that fails the way a broken disk does.
class ThrowingBuf : public std::streambuf {
 protected:
  int_type underflow() override { throw std::runtime_error("disk on fire"); }
};

TEST(RolloutIoTest, OnlyRolloutErrorEscapesTheReader) {
  ThrowingBuf buf;
  std::istream in(&buf);
  try {
    ReadRollout(in, "disk");
    ADD_FAILURE() << "no error";
  } catch (const RolloutError& e) {
    EXPECT_EQ(std::string(e.what()), "disk:1: read failed: disk on fire");
  }
}

TEST(RolloutIoTest, MissingFileIsARolloutErrorAtLineZero) {
  try {
    ReadRolloutFile("/nonexistent/dir/r.jsonl");
    ADD_FAILURE() << "no error";
  } catch (const RolloutError& e) {
    EXPECT_EQ(e.line(), 0);
    EXPECT_EQ(std::string(e.what()),
              "/nonexistent/dir/r.jsonl:0: cannot open file: No such file or directory");
  }
  EXPECT_THROW(ReadRolloutFile(std::filesystem::temp_directory_path().string()), RolloutError);
}

// ---------------------------------------------------------------------------------------------
// Files and the writer's own checks.

TEST(RolloutIoTest, WriterRejectsWhatTheReaderWouldReject) {
  std::ostringstream out;
  RolloutHeader h = MakeHeader(2, 1);
  h.version = 1;  // the writer writes the current version only
  EXPECT_THROW((RolloutWriter{out, h}), std::invalid_argument);
  h.version = 3;
  EXPECT_THROW((RolloutWriter{out, h}), std::invalid_argument);
  h = MakeHeader(kMaxRolloutRobots + 1, 1);
  EXPECT_THROW((RolloutWriter{out, h}), std::invalid_argument);
  h = MakeHeader(2, 1);
  h.team.name = "\xff\xfe";
  EXPECT_THROW((RolloutWriter{out, h}), std::invalid_argument);

  RolloutWriter w(out, MakeHeader(2, 1));
  EXPECT_THROW(w.WriteStep(0, 0, MakeStep(0, 2, 1, false)), std::invalid_argument);
  EXPECT_THROW(w.BeginEpisode(MakeInfo(0, 0, 2)), std::invalid_argument);  // 2 objects.
  EXPECT_THROW(w.BeginEpisode(MakeInfo(-1, 0, 1)), std::invalid_argument);
  w.BeginEpisode(MakeInfo(0, 0, 1));
  EXPECT_THROW(w.BeginEpisode(MakeInfo(0, 0, 1)), std::invalid_argument);
  w.WriteStep(0, 0, MakeStep(3, 2, 1, false));
  try {
    w.WriteStep(0, 0, MakeStep(3, 2, 1, false));
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("t does not increase (previous t=3)"));
  }
  EXPECT_THROW(w.WriteStep(0, 0, MakeStep(4, 1, 1, false)), std::invalid_argument);
  StepRecord s = MakeStep(4, 2, 1, true);
  s.internals[0].priority.push_back(1);
  EXPECT_THROW(w.WriteStep(0, 0, s), std::invalid_argument);
  EXPECT_THROW(w.EndEpisode(0, 0, 2), std::invalid_argument);
  w.EndEpisode(0, 0, 1);
  EXPECT_THROW(w.WriteStep(0, 0, MakeStep(9, 2, 1, false)), std::invalid_argument);
  EXPECT_THROW(w.EndEpisode(0, 0, 1), std::invalid_argument);
  // Every failed call above wrote nothing: the output still reads back cleanly.
  const Rollout got = ReadString(out.str());
  ASSERT_EQ(got.episodes.size(), 1u);
  EXPECT_EQ(got.episodes[0].steps.size(), 1u);
  EXPECT_TRUE(got.episodes[0].complete);
}

TEST(RolloutIoTest, SameRolloutDataTreatsNaNsAsEqualAndNamesTheDifference) {
  Rollout a;
  WriteInterleaved(true, &a);
  Rollout b = a;
  a.episodes[1].steps[2].robots[0].vy = kNaN;
  b.episodes[1].steps[2].robots[0].vy = -kNaN;
  std::string why;
  EXPECT_TRUE(SameRolloutData(a, b, &why)) << why;
  b.episodes[1].steps[2].objects[1].vy = 0.0;  // Was -0.0.
  EXPECT_FALSE(SameRolloutData(a, b, &why));
  EXPECT_THAT(why, HasSubstr("episodes[1].steps[2].objects[1].vy"));
}


// ---------------------------------------------------------------------------------------------
// Versions.

// A version 1 file (written by the toolkit before the team spec was recorded) still reads: the
// team's name, the run seed as its seed, the variant without k_phi and communication, no
// producer.
TEST(RolloutVersionTest, ReadsAVersionOneFixture) {
  const Rollout r = ReadRolloutFile(std::string(TIHDP_SOURCE_DIR) +
                                    "/tests/fuzz/corpus/rollout_reader/valid_interleaved.jsonl");
  EXPECT_EQ(r.header.version, 1);
  EXPECT_EQ(r.header.team.name, "tihdp");
  EXPECT_EQ(r.header.team.seed, std::numeric_limits<std::uint64_t>::max());
  ASSERT_TRUE(r.header.team_priority.layer);
  EXPECT_EQ(r.header.team.priority.variant, policy::PriorityVariant::kPaper);
  EXPECT_FALSE(r.header.team_priority.k_phi);
  EXPECT_FALSE(r.header.team_priority.communication);
  EXPECT_EQ(r.header.producer.tool, "");
  EXPECT_FALSE(r.episodes.empty());

  // Converted to version 2 it round-trips, the unknown settings as null.
  Rollout v2 = r;
  v2.header.version = kRolloutFormatVersion;
  std::ostringstream out;
  WriteRollout(out, v2);
  EXPECT_THAT(out.str(), HasSubstr(R"("priority":{"variant":"paper","k_phi":null,"communication":null})"));
  std::istringstream in(out.str());
  std::string why;
  EXPECT_TRUE(SameRolloutData(v2, ReadRollout(in, "v2"), &why)) << why;
}

// Version 2 keeps the whole team spec and the producer, so a --no-com run is told apart from a
// normal one by its header alone.
TEST(RolloutVersionTest, VersionTwoHeaderKeepsTeamSpecAndProducer) {
  Rollout r;
  r.header = MakeHeader(2, 1);
  std::ostringstream out;
  WriteRollout(out, r);
  const std::string line = out.str().substr(0, out.str().find('\n'));
  EXPECT_THAT(line, HasSubstr(R"("version":2)"));
  EXPECT_THAT(line, HasSubstr(R"("team":{"name":"tihdp","seed":99,"priority":{"variant":"paper",)"
                              R"("k_phi":0.25,"communication":false},"policy_file":""})"));
  EXPECT_THAT(line, HasSubstr(R"("producer":{"tool":"tihdp 0.1.0","commit":"abc123-dirty",)"
                              R"("build_type":"Release","cpu":"Some CPU @ 2 GHz"})"));
  std::istringstream in(out.str());
  const Rollout back = ReadRollout(in, "mem");
  EXPECT_EQ(back.header.version, 2);
  ASSERT_TRUE(back.header.team_priority.layer);
  EXPECT_EQ(back.header.team.priority.communication, false);
  EXPECT_EQ(back.header.team.priority.k_phi, 0.25);
  EXPECT_EQ(back.header.producer.cpu, "Some CPU @ 2 GHz");
  std::string why;
  EXPECT_TRUE(SameRolloutData(r, back, &why)) << why;
  Rollout other = back;
  other.header.team.priority.communication = true;
  EXPECT_FALSE(SameRolloutData(r, other, &why));
  EXPECT_THAT(why, HasSubstr("communication"));
}

// The header names the real team spec: a variant that is neither "paper" nor "projected" is a
// corrupt header, named with its field, not a string that travels on.
TEST(RolloutVersionTest, AnUnknownPriorityVariantIsAnErrorNamingTheField) {
  Rollout r;
  r.header = MakeHeader(2, 1);
  std::ostringstream out;
  WriteRollout(out, r);
  std::string text = out.str();
  const std::string from = R"("variant":"paper")";
  text.replace(text.find(from), from.size(), R"("variant":"papr")");
  std::istringstream in(text);
  try {
    ReadRollout(in, "bad.jsonl");
    FAIL() << "read a header with priority variant 'papr'";
  } catch (const RolloutError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_THAT(e.what(), HasSubstr("header.team.priority"));
    EXPECT_THAT(e.what(), HasSubstr("papr"));
  }
}

}  // namespace
}  // namespace analysis::trace
