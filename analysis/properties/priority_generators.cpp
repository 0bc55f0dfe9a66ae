#include "analysis/properties/priority_generators.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <iomanip>
#include <limits>
#include <numeric>
#include <ostream>
#include <utility>

#include "analysis/properties/priority_properties.h"

namespace analysis::properties {
namespace {

namespace gen = rc::gen;
using policy::PriorityVariant;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDenormMin = std::numeric_limits<double>::denorm_min();  // 5e-324
constexpr double kDenormMax = DBL_MIN - kDenormMin;  // largest denormal, 2.2250738585072009e-308
constexpr double kBelowOne = 1.0 - DBL_EPSILON / 2;  // the largest double below 1

// A value from `values`, shrinking towards values[0]. gen::element does not shrink, and its
// distribution must not depend on RapidCheck's size (the special values matter at every
// size), hence the resize to the nominal size.
template <typename T>
rc::Gen<T> Pick(std::vector<T> values) {
  const std::size_t n = values.size();
  return gen::map(gen::resize(rc::kNominalSize, gen::inRange<std::size_t>(0, n)),
                  [values = std::move(values)](std::size_t i) { return values[i]; });
}

// One of `choices`, picked with the given weights; shrinks towards choices[0] (gen::oneOf
// and gen::weightedOneOf never shrink across alternatives).
template <typename T>
rc::Gen<T> Weighted(std::vector<std::pair<int, rc::Gen<T>>> choices) {
  int total = 0;
  for (const auto& c : choices) total += c.first;
  return gen::mapcat(gen::resize(rc::kNominalSize, gen::inRange(0, total)),
                     [choices = std::move(choices)](int r) {
                       for (const auto& [w, g] : choices) {
                         if (r < w) return g;
                         r -= w;
                       }
                       return choices.back().second;
                     });
}

// Uniform on the grid {i * 2^-53}: [0, 1), or (0, 1) with open_low. RapidCheck has no
// uniform real generator (arbitrary<double> is an integer plus a size-scaled fraction).
rc::Gen<double> Unit(bool open_low) {
  return gen::map(gen::resize(rc::kNominalSize, gen::inRange<std::uint64_t>(
                                                    open_low ? 1 : 0, std::uint64_t{1} << 53)),
                  [](std::uint64_t u) { return std::ldexp(static_cast<double>(u), -53); });
}

// 2^e * m with m in [1, 2) and e in [min_exp, max_exp]: log-uniform magnitudes, denormals
// included (ldexp rounds below DBL_MIN). The exponent shrinks towards 0 (zig-zag order).
rc::Gen<double> LogUniform(int min_exp, int max_exp) {
  const int span = 2 * std::max(-min_exp, max_exp) + 1;
  return gen::apply(
      [=](std::uint64_t mant, int z) {
        const int e = std::clamp(z % 2 == 0 ? z / 2 : -(z + 1) / 2, min_exp, max_exp);
        return std::ldexp(1.0 + std::ldexp(static_cast<double>(mant), -52), e);
      },
      gen::resize(rc::kNominalSize, gen::inRange<std::uint64_t>(0, std::uint64_t{1} << 52)),
      gen::resize(rc::kNominalSize, gen::inRange(0, span)));
}

rc::Gen<double> Signed(rc::Gen<double> g) {
  return gen::apply([](double x, bool neg) { return neg ? -x : x; }, std::move(g),
                    Pick<bool>({false, true}));
}

// The adversarial finite doubles.
rc::Gen<double> FiniteDouble() {
  std::vector<double> specials = {
      0.0,        1.0,         0.5,     -0.0,     -1.0,       2.0,         1e-300, -1e-300,
      kDenormMin, -kDenormMin, DBL_MIN, -DBL_MIN, kDenormMax, DBL_EPSILON, 1e300,  -1e300};
  // Sums of these overflow: the normalizer must cope (see PriorityLayerBugTest).
  for (double x : {DBL_MAX / 4, -DBL_MAX / 4, DBL_MAX, -DBL_MAX}) specials.push_back(x);
  return Weighted<double>({{4, Pick(std::move(specials))},
                           {3, gen::arbitrary<double>()},
                           {3, Signed(LogUniform(-1074, 1023))},
                           {2, Unit(false)}});
}

rc::Gen<std::vector<int>> Binary(int n) {
  return gen::container<std::vector<int>>(static_cast<std::size_t>(n), Pick<int>({0, 1}));
}

// A robot or object index other than `skip`, in [0, n), n >= 2.
rc::Gen<int> IndexOtherThan(int n, int skip) {
  return gen::map(gen::inRange(0, n - 1), [skip](int j) { return j < skip ? j : j + 1; });
}

rc::Gen<std::pair<int, int>> Dims(int min_robots, int min_objects) {
  return gen::pair(gen::inRange(min_robots, kMaxRobots + 1),
                   gen::inRange(min_objects, kMaxObjects + 1));
}

UpdateCase MakeUpdate(PriorityVariant variant, double k, bool com, PriorityState state,
                      StepSignals step) {
  UpdateCase c;
  c.config.variant = variant;
  c.config.k_phi = k;
  c.config.communication = com;
  c.state = std::move(state);
  c.step = std::move(step);
  return c;
}

rc::Gen<UpdateCase> UpdateFrom(PriorityVariant variant, rc::Gen<PriorityState> state, int N,
                               int M) {
  return gen::apply(
      [variant](double k, bool com, PriorityState s, StepSignals step) {
        return MakeUpdate(variant, k, com, std::move(s), std::move(step));
      },
      GenKPhi(), Pick<bool>({true, false}), std::move(state), GenStepSignals(N, M));
}

// Valid states for N robots and M objects with the mask fixed.
rc::Gen<PriorityState> SimplexStateWithMask(int N, int M, std::vector<unsigned char> mask) {
  return gen::map(gen::container<std::vector<double>>(static_cast<std::size_t>(N) * M, GenWeight()),
                  [N, mask = std::move(mask)](std::vector<double> w) {
                    return NormalizedState(N, std::move(w), mask);
                  });
}

void SetRow(PriorityState& s, int robot, const std::vector<double>& row) {
  std::copy(row.begin(), row.end(),
            s.phi.begin() + static_cast<std::ptrdiff_t>(robot) * s.num_objects);
  s.target[robot] = ReferenceArgmax(row, s.delivered);
}

std::vector<double> Row(const PriorityState& s, int robot) {
  const auto b = s.phi.begin() + static_cast<std::ptrdiff_t>(robot) * s.num_objects;
  return {b, b + s.num_objects};
}

// The start row of robot i for the two-support scenarios: x0 on l, 1 - x0 on m, 0 elsewhere.
std::vector<double> TwoSupportRow(int M, int l, int m, double x0) {
  std::vector<double> row(M, 0.0);
  row[l] = x0;
  row[m] = 1.0 - x0;
  return row;
}

// x0 in [0, 1/2): mostly the worst case 0, round and tiny values, uniform ones.
rc::Gen<double> StartShare() {
  return Weighted<double>({{3, Pick<double>({0.0})},
                           {2, Pick<double>({0.25, 0.1, 0.4, 0.49, 1e-300, kDenormMin})},
                           {3, gen::map(Unit(false), [](double u) { return 0.5 * u; })}});
}

template <typename T>
void PrintVec(std::ostream& os, const std::vector<T>& v) {
  os << '{';
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) os << ", ";
    if constexpr (std::is_same_v<T, unsigned char>) {
      os << static_cast<int>(v[i]);
    } else {
      os << v[i];
    }
  }
  os << '}';
}

// Prints an N x M matrix as one brace list per robot.
template <typename T>
void PrintRows(std::ostream& os, const std::vector<T>& v, int N, int M) {
  if (N <= 0 || M <= 0 || v.size() != static_cast<std::size_t>(N) * M) {
    PrintVec(os, v);
    return;
  }
  os << '{';
  for (int i = 0; i < N; ++i) {
    os << (i ? ", " : "");
    PrintVec(os, std::vector<T>(v.begin() + static_cast<std::ptrdiff_t>(i) * M,
                                v.begin() + static_cast<std::ptrdiff_t>(i + 1) * M));
  }
  os << '}';
}

// 17 significant digits in the default float format (round-trips a double), restoring the
// stream's format on scope exit (the caller's stream may have showpoint or fixed set).
struct PrecisionGuard {
  explicit PrecisionGuard(std::ostream& o) : os(o), flags(o.flags()), old(o.precision(17)) {
    os.unsetf(std::ios::floatfield | std::ios::showpoint | std::ios::showpos);
  }
  ~PrecisionGuard() {
    os.precision(old);
    os.flags(flags);
  }
  std::ostream& os;
  std::ios::fmtflags flags;
  std::streamsize old;
};

}  // namespace

std::ostream& operator<<(std::ostream& os, const PriorityState& s) {
  PrecisionGuard g(os);
  os << "{N=" << s.num_robots << ", M=" << s.num_objects << ", phi=";
  PrintRows(os, s.phi, s.num_robots, s.num_objects);
  os << ", target=";
  PrintVec(os, s.target);
  os << ", delivered=";
  PrintVec(os, s.delivered);
  return os << '}';
}

std::ostream& operator<<(std::ostream& os, const StepSignals& s) {
  os << "{cbar=";
  const int M = static_cast<int>(s.delivered.size());
  PrintRows(os, s.cbar, M > 0 ? static_cast<int>(s.cbar.size()) / M : 0, M);
  os << ", alpha=";
  PrintVec(os, s.alpha);
  os << ", beta=";
  PrintVec(os, s.beta);
  os << ", delivered=";
  PrintVec(os, s.delivered);
  return os << '}';
}

std::ostream& operator<<(std::ostream& os, const UpdateCase& c) {
  PrecisionGuard g(os);
  return os << "{variant=" << policy::ToString(c.config.variant) << ", k_phi=" << c.config.k_phi
            << ", communication=" << (c.config.communication ? "on" : "off")
            << ",\n  state=" << c.state << ",\n  step=" << c.step << '}';
}

std::ostream& operator<<(std::ostream& os, const TrajectoryCase& c) {
  PrecisionGuard g(os);
  os << "{variant=" << policy::ToString(c.config.variant) << ", k_phi=" << c.config.k_phi
     << ", communication=" << (c.config.communication ? "on" : "off") << ",\n  start=" << c.start;
  for (std::size_t t = 0; t < c.steps.size(); ++t) os << ",\n  step " << t + 1 << '=' << c.steps[t];
  return os << '}';
}

std::ostream& operator<<(std::ostream& os, const PermutationCase& c) {
  os << "{perm=";
  PrintVec(os, c.perm);
  return os << ", base=" << c.base << '}';
}

std::ostream& operator<<(std::ostream& os, const ResponseCase& c) {
  PrecisionGuard g(os);
  return os << "{k_phi=" << c.config.k_phi
            << ", communication=" << (c.config.communication ? "on" : "off")
            << ", robot=" << c.robot << ", object=" << c.object
            << ", expected_steps=" << c.expected_steps << (c.tight ? " (tight)" : " (bound)")
            << ",\n  start=" << c.start << ",\n  held=" << c.held << '}';
}

std::ostream& operator<<(std::ostream& os, const PoisonedCase& c) {
  PrecisionGuard g(os);
  if (c.poison_index < 0) {
    os << "{k_phi := " << c.poison;
  } else {
    os << "{phi[" << c.poison_index << "] := " << c.poison;
  }
  return os << ", base=" << c.base << '}';
}

std::ostream& operator<<(std::ostream& os, const NeighbourCommands& n) {
  os << "{M=" << n.num_objects << ", ids=";
  PrintVec(os, n.ids);
  os << ", c=";
  PrintVec(os, n.c);
  return os << '}';
}

policy::PriorityInput ToInput(const PriorityState& state, const StepSignals& step) {
  policy::PriorityInput in;
  in.num_robots = state.num_robots;
  in.num_objects = state.num_objects;
  in.phi = state.phi;
  in.target = state.target;
  in.cbar = step.cbar;
  in.alpha = step.alpha;
  in.beta = step.beta;
  in.delivered = step.delivered;
  return in;
}

int ReferenceArgmax(std::span<const double> row, std::span<const unsigned char> delivered) {
  int best = -1;
  double best_value = 0.0;
  for (std::size_t l = 0; l < row.size(); ++l) {
    if ((!delivered.empty() && delivered[l] != 0) || !std::isfinite(row[l])) continue;
    // Strictly greater: the first of equal maxima (lowest index) is kept.
    if (best == -1 || row[l] > best_value) {
      best = static_cast<int>(l);
      best_value = row[l];
    }
  }
  return best;
}

PriorityState NormalizedState(int N, std::vector<double> w, std::vector<unsigned char> delivered) {
  const int M = static_cast<int>(delivered.size());
  PriorityState s;
  s.num_robots = N;
  s.num_objects = M;
  s.phi.assign(static_cast<std::size_t>(N) * M, 0.0);
  s.target.assign(N, -1);
  s.delivered = std::move(delivered);
  int undelivered = 0;
  for (unsigned char d : s.delivered) undelivered += d == 0;
  if (undelivered == 0) return s;
  for (int i = 0; i < N; ++i) {
    std::vector<double> row(M, 0.0);
    double max_w = 0.0;
    for (int l = 0; l < M; ++l) {
      if (!s.delivered[l]) max_w = std::max(max_w, w[static_cast<std::size_t>(i) * M + l]);
    }
    double sum = 0.0;
    for (int l = 0; l < M; ++l) {
      if (s.delivered[l]) continue;
      // Scaled into [0, 1] first: the sum of at most 12 terms is then finite and >= 1.
      row[l] = max_w > 0 ? w[static_cast<std::size_t>(i) * M + l] / max_w : 1.0;
      sum += row[l];
    }
    for (double& x : row) x /= sum;
    SetRow(s, i, row);
  }
  return s;
}

rc::Gen<int> GenNumRobots() { return gen::inRange(1, kMaxRobots + 1); }
rc::Gen<int> GenNumObjects() { return gen::inRange(1, kMaxObjects + 1); }

rc::Gen<double> GenKPhi() {
  return Weighted<double>(
      {{4, Pick<double>({0.1, 0.5, 0.25, 0.9, 0.01, 0.3, 0.75})},
       {3, Pick<double>({1e-3, 1e-6, 1e-9, 1e-12, 1e-100, 1e-300, DBL_MIN, kDenormMin, DBL_EPSILON,
                         DBL_EPSILON / 2})},
       {3, Pick<double>({1 - 1e-3, 1 - 1e-6, 1 - 1e-9, 1 - 1e-12, kBelowOne, 1 - DBL_EPSILON})},
       {4, Unit(true)},
       {2, LogUniform(-1074, -1)},
       {2, gen::map(LogUniform(-53, -2), [](double x) { return 1.0 - x; })}});
}

rc::Gen<double> GenFiniteDouble() { return FiniteDouble(); }

rc::Gen<double> GenNonFinite() { return Pick<double>({kNaN, kInf, -kInf, -kNaN}); }

rc::Gen<double> GenWeight() {
  return Weighted<double>({{5, Pick<double>({1.0, 0.0, 0.5, 2.0, 1e-300, kDenormMin, DBL_MIN, 1e300,
                                             DBL_MAX / 4, DBL_MAX, 1e-17, 1 + DBL_EPSILON})},
                           {3, Pick<double>({0.0})},
                           {4, Unit(false)},
                           {2, LogUniform(-1074, 1023)}});
}

rc::Gen<std::vector<unsigned char>> GenDeliveredMask(int M) {
  using Mask = std::vector<unsigned char>;
  const auto n = static_cast<std::size_t>(M);
  return Weighted<Mask>({{4, gen::just(Mask(n, 0))},
                         {4, gen::container<Mask>(n, Pick<unsigned char>({0, 1}))},
                         {1, gen::just(Mask(n, 1))},
                         {1, gen::map(gen::inRange(0, M), [n](int keep) {
                            Mask m(n, 1);
                            m[keep] = 0;
                            return m;
                          })}});
}

rc::Gen<StepSignals> GenStepSignals(int N, int M) {
  using Cmd = std::vector<int>;
  const auto nm = static_cast<std::size_t>(N) * M;
  // Random commands mostly; all 0 (pure decay), all -1 and {-1, 0} stress the normalization.
  auto cbar = Weighted<Cmd>({{5, gen::container<Cmd>(nm, Pick<int>({0, 1, -1}))},
                             {1, gen::just(Cmd(nm, 0))},
                             {1, gen::just(Cmd(nm, -1))},
                             {1, gen::container<Cmd>(nm, Pick<int>({0, -1}))}});
  return gen::apply(
      [](Cmd c, Cmd a, Cmd b, std::vector<unsigned char> d) {
        return StepSignals{std::move(c), std::move(a), std::move(b), std::move(d)};
      },
      std::move(cbar), Binary(N), Binary(N), GenDeliveredMask(M));
}

rc::Gen<PriorityState> GenSimplexState(int N, int M) {
  return gen::apply(
      [N](std::vector<double> w, std::vector<unsigned char> mask) {
        return NormalizedState(N, std::move(w), std::move(mask));
      },
      gen::container<std::vector<double>>(static_cast<std::size_t>(N) * M, GenWeight()),
      GenDeliveredMask(M));
}

rc::Gen<PriorityState> GenArbitraryState(int N, int M) {
  return gen::apply(
      [N, M](std::vector<double> phi, std::vector<int> target, std::vector<unsigned char> mask) {
        return PriorityState{N, M, std::move(phi), std::move(target), std::move(mask)};
      },
      gen::container<std::vector<double>>(static_cast<std::size_t>(N) * M, FiniteDouble()),
      gen::container<std::vector<int>>(static_cast<std::size_t>(N), gen::inRange(-1, M)),
      GenDeliveredMask(M));
}

rc::Gen<UpdateCase> GenValidUpdate(PriorityVariant variant) {
  return gen::mapcat(Dims(1, 1), [variant](std::pair<int, int> d) {
    return UpdateFrom(variant, GenSimplexState(d.first, d.second), d.first, d.second);
  });
}

rc::Gen<UpdateCase> GenArbitraryUpdate(PriorityVariant variant) {
  return gen::mapcat(Dims(1, 1), [variant](std::pair<int, int> d) {
    return UpdateFrom(variant, GenArbitraryState(d.first, d.second), d.first, d.second);
  });
}

rc::Gen<TrajectoryCase> GenTrajectory(PriorityVariant variant, int max_steps) {
  return gen::mapcat(Dims(1, 1), [variant, max_steps](std::pair<int, int> d) {
    const int N = d.first, M = d.second;
    auto initial = gen::map(GenDeliveredMask(M), [N, M](std::vector<unsigned char> mask) {
      const policy::PriorityOutput o = policy::InitialPriorities(N, mask);
      return PriorityState{N, M, o.phi, o.target, std::move(mask)};
    });
    auto start = Weighted<PriorityState>({{1, std::move(initial)}, {2, GenSimplexState(N, M)}});
    auto steps = gen::mapcat(gen::inRange(1, max_steps + 1), [N, M](int len) {
      return gen::container<std::vector<StepSignals>>(static_cast<std::size_t>(len),
                                                      GenStepSignals(N, M));
    });
    return gen::apply(
        [variant](double k, bool com, PriorityState s, std::vector<StepSignals> st) {
          TrajectoryCase c;
          c.config = {variant, k, com};
          c.start = std::move(s);
          c.steps = std::move(st);
          return c;
        },
        GenKPhi(), Pick<bool>({true, false}), std::move(start), std::move(steps));
  });
}

rc::Gen<std::vector<int>> GenPermutation(int n) {
  // Sorting random keys gives a uniform permutation; equal keys keep their order, so keys
  // shrinking to 0 give the identity.
  return gen::map(
      gen::container<std::vector<int>>(static_cast<std::size_t>(n), gen::arbitrary<int>()),
      [](const std::vector<int>& keys) {
        std::vector<int> order(keys.size());
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(),
                         [&](int a, int b) { return keys[a] < keys[b]; });
        // order[r] is the old id placed at rank r: new id of old id order[r] is r.
        std::vector<int> perm(keys.size());
        for (std::size_t r = 0; r < order.size(); ++r) perm[order[r]] = static_cast<int>(r);
        return perm;
      });
}

rc::Gen<PermutationCase> GenPermutationCase(PriorityVariant variant, bool arbitrary) {
  return gen::mapcat(Dims(1, 1), [variant, arbitrary](std::pair<int, int> d) {
    const int N = d.first, M = d.second;
    auto state = arbitrary ? GenArbitraryState(N, M) : GenSimplexState(N, M);
    return gen::apply(
        [](UpdateCase c, std::vector<int> p) {
          return PermutationCase{std::move(c), std::move(p)};
        },
        UpdateFrom(variant, std::move(state), N, M), GenPermutation(M));
  });
}

rc::Gen<PoisonedCase> GenPoisonedCase() {
  auto base =
      gen::mapcat(Pick<PriorityVariant>({PriorityVariant::kProjected, PriorityVariant::kPaper}),
                  [](PriorityVariant v) { return GenArbitraryUpdate(v); });
  return gen::mapcat(std::move(base), [](UpdateCase c) {
    const int nm = c.state.num_robots * c.state.num_objects;
    return gen::apply(
        [c](int index, double poison) {
          return PoisonedCase{c, index, poison};
        },
        gen::resize(rc::kNominalSize, gen::inRange(-1, nm)), GenNonFinite());
  });
}

rc::Gen<double> GenResponseKPhi() {
  return Weighted<double>({{3, Pick<double>({0.1, 0.05, 0.3, 0.25, 0.125, 0.01, 0.5, 0.7, 0.9,
                                             0.999, 0.002, 1 - 1e-9, 0.45, 0.6})},
                           {4, gen::map(Unit(false), [](double u) { return 0.002 + 0.998 * u; })}});
}

namespace {

// The parts every responsiveness scenario shares: valid states for all robots over M
// undelivered objects, random commands and signals for the bystanders, k_phi.
struct Scene {
  double k = 0.1;
  int N = 0, M = 0, robot = 0, object = 0;
  PriorityState state;
  StepSignals held;
};

rc::Gen<Scene> GenScene(int min_robots, int min_objects, rc::Gen<double> k_gen) {
  return gen::mapcat(Dims(min_robots, min_objects), [k_gen](std::pair<int, int> d) {
    const int N = d.first, M = d.second;
    const std::vector<unsigned char> none(M, 0);
    auto step = gen::map(GenStepSignals(N, M), [none](StepSignals s) {
      s.delivered = none;  // the scenarios hold every object undelivered
      return s;
    });
    return gen::apply(
        [N, M](double k, int i, int l, PriorityState s, StepSignals st) {
          return Scene{k, N, M, i, l, std::move(s), std::move(st)};
        },
        k_gen, gen::inRange(0, N), gen::inRange(0, M), SimplexStateWithMask(N, M, none),
        std::move(step));
  });
}

// Robot i holds cbar = +1 on l and -1 elsewhere; no communication.
ResponseCase CommandCase(Scene sc, const std::vector<double>& row, bool tight) {
  ResponseCase c;
  c.config = {PriorityVariant::kProjected, sc.k, false};
  SetRow(sc.state, sc.robot, row);
  for (int l = 0; l < sc.M; ++l)
    sc.held.cbar[static_cast<std::size_t>(sc.robot) * sc.M + l] = l == sc.object ? 1 : -1;
  c.start = std::move(sc.state);
  c.held = std::move(sc.held);
  c.robot = sc.robot;
  c.object = sc.object;
  c.expected_steps = CommandResponseSteps(sc.k, row[sc.object]);
  c.tight = tight;
  return c;
}

}  // namespace

rc::Gen<ResponseCase> GenCommandResponseTwoSupport() {
  auto g = gen::mapcat(GenScene(1, 2, GenResponseKPhi()), [](Scene sc) {
    return gen::apply(
        [sc](int m, double x0) {
          return CommandCase(sc, TwoSupportRow(sc.M, sc.object, m, x0), true);
        },
        IndexOtherThan(sc.M, sc.object), StartShare());
  });
  return gen::suchThat(std::move(g), [](const ResponseCase& c) {
    return CommandTieDistance(
               c.config.k_phi,
               c.start.phi[static_cast<std::size_t>(c.robot) * c.start.num_objects + c.object]) >=
           kTieMargin;
  });
}

rc::Gen<ResponseCase> GenCommandResponseAnyStart() {
  auto g = gen::map(GenScene(1, 1, GenResponseKPhi()), [](Scene sc) {
    const std::vector<double> row = Row(sc.state, sc.robot);
    return CommandCase(std::move(sc), row, false);
  });
  return gen::suchThat(std::move(g), [](const ResponseCase& c) {
    const double x0 =
        c.start.phi[static_cast<std::size_t>(c.robot) * c.start.num_objects + c.object];
    return std::abs(x0 - 0.5) >= kTieMargin && CommandTieDistance(c.config.k_phi, x0) >= kTieMargin;
  });
}

rc::Gen<ResponseCase> GenCommandResponseUniform() {
  auto k = gen::suchThat(GenKPhi(), [](double x) { return x >= 1e-12; });
  return gen::map(GenScene(1, 1, std::move(k)), [](Scene sc) {
    const std::vector<double> row(sc.M, 1.0 / sc.M);
    ResponseCase c = CommandCase(std::move(sc), row, true);
    c.expected_steps = c.object == 0 ? 0 : 1;  // symmetry, see priority_properties.h
    return c;
  });
}

rc::Gen<ResponseCase> GenRequestResponse() {
  auto g = gen::mapcat(GenScene(2, 2, GenResponseKPhi()), [](Scene sc) {
    auto two_support = gen::apply(
        [M = sc.M, l = sc.object](int m, double x0) { return TwoSupportRow(M, l, m, x0); },
        IndexOtherThan(sc.M, sc.object), StartShare());
    auto row = Weighted<std::vector<double>>(
        {{2, std::move(two_support)}, {2, gen::just(Row(sc.state, sc.robot))}});
    return gen::apply(
        [scene = sc](int j, std::vector<double> row_i) {
          Scene sc = scene;  // the generator is called as const and may be called again
          const int N = sc.N, M = sc.M, i = sc.robot, l = sc.object;
          ResponseCase c;
          c.config = {PriorityVariant::kProjected, sc.k, true};
          SetRow(sc.state, i, row_i);
          std::vector<double> e_l(M, 0.0);
          e_l[l] = 1.0;
          SetRow(sc.state, j, e_l);  // robot j's target is l and stays l
          for (int r = 0; r < N; ++r) sc.held.alpha[r] = r == j ? 1 : 0;
          sc.held.beta[i] = 1;
          sc.held.beta[j] = 0;
          for (int o = 0; o < M; ++o) {
            sc.held.cbar[static_cast<std::size_t>(i) * M + o] = 0;
            sc.held.cbar[static_cast<std::size_t>(j) * M + o] = 0;
          }
          double y0 = 0.0;
          int m_star = -1;  // lowest-index strongest competitor
          for (int o = 0; o < M; ++o) {
            if (o != l && (m_star < 0 || row_i[o] > y0)) {
              y0 = row_i[o];
              m_star = o;
            }
          }
          c.expected_steps = RequestResponseSteps(sc.k, row_i[l], y0, l < m_star);
          c.start = std::move(sc.state);
          c.held = std::move(sc.held);
          c.robot = i;
          c.object = l;
          c.tight = true;
          return c;
        },
        IndexOtherThan(sc.N, sc.robot), std::move(row));
  });
  return gen::suchThat(std::move(g), [](const ResponseCase& c) {
    const int M = c.start.num_objects;
    const double* row = &c.start.phi[static_cast<std::size_t>(c.robot) * M];
    double y0 = 0.0;
    for (int o = 0; o < M; ++o) {
      if (o != c.object) y0 = std::max(y0, row[o]);
    }
    return RequestTieDistance(c.config.k_phi, row[c.object], y0) >= kTieMargin;
  });
}

rc::Gen<NeighbourCommands> GenNeighbourCommands() {
  return gen::mapcat(GenNumObjects(), [](int M) {
    return gen::mapcat(gen::inRange(0, M + 1), [M](int K) {
      const auto n = static_cast<std::size_t>(K);
      return gen::apply(
          [M](std::vector<int> perm, std::vector<int> pad, std::vector<int> c) {
            NeighbourCommands nc{M, {}, std::move(c)};
            for (std::size_t k = 0; k < pad.size(); ++k) nc.ids.push_back(pad[k] ? -1 : perm[k]);
            return nc;
          },
          GenPermutation(M), gen::container<std::vector<int>>(n, Pick<int>({0, 1})),
          gen::container<std::vector<int>>(n, Pick<int>({1, -1})));
    });
  });
}

}  // namespace analysis::properties
