// The networks' pieces (policy/learned/torch_backend/networks.cpp): PPO's clipped surrogate and
// value loss against hand-computed values, the masked action distributions, and the recurrent
// actor's reset and chunk invariants that recurrent PPO relies on.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "policy/learned/torch_backend/nets.h"

namespace policy::nets {
namespace {

torch::Tensor T(std::vector<float> v) { return torch::tensor(v); }
torch::Tensor Row(std::vector<float> v) { return torch::tensor(v).unsqueeze(0); }

// ---- Clipped surrogate -----------------------------------------------------------------------

// clip 0.2. (ratio, advantage) and the term the min must pick:
//  1.1, +2: inside the clip           -> r A = 2.2
//  1.5, +1: above, positive advantage -> clipped 1.2 A = 1.2 (no credit past the clip)
//  0.5, -1: below, negative advantage -> clipped 0.8 A = -0.8 (the pessimistic one)
//  1.5, -1: above, negative advantage -> unclipped r A = -1.5 (the pessimistic one)
//  0.5, +1: below, positive advantage -> unclipped r A = 0.5
TEST(ClippedSurrogateTest, MinPicksThePessimisticTermAndDiagnosticsMatchByHand) {
  const std::vector<float> r = {1.1f, 1.5f, 0.5f, 1.5f, 0.5f};
  std::vector<float> logr;
  for (float x : r) logr.push_back(std::log(x));
  torch::Tensor new_lp = T(logr).requires_grad_(true);
  const torch::Tensor old_lp = torch::zeros({5});
  const torch::Tensor adv = T({2, 1, -1, -1, 1});
  const PolicyLoss pl = ClippedSurrogate(new_lp, old_lp, adv, 0.2);
  EXPECT_NEAR(pl.loss.item<double>(), -(2.2 + 1.2 - 0.8 - 1.5 + 0.5) / 5, 1e-6);
  EXPECT_NEAR(pl.clip_fraction, 4.0 / 5, 1e-7);  // all but the 1.1
  double kl = 0;
  for (float x : r) kl += (double(x) - 1) - std::log(double(x));
  EXPECT_NEAR(pl.approx_kl, kl / 5, 1e-6);  // 0.11601
  EXPECT_NEAR(pl.approx_kl, 0.116011, 1e-5);
  // d loss / d log r = -r A / 5 where the unclipped term is picked, 0 where the clip is.
  pl.loss.backward();
  const torch::Tensor want = T({-1.1f * 2 / 5, 0, 0, 1.5f / 5, -0.5f / 5});
  EXPECT_TRUE(torch::allclose(new_lp.grad(), want, 1e-5, 1e-6)) << new_lp.grad();
}

TEST(ClippedSurrogateTest, RatioOneIsTheNegatedMeanAdvantageWithNoClippingAndNoKl) {
  const PolicyLoss pl = ClippedSurrogate(T({-0.3f, -2}), T({-0.3f, -2}), T({1, 3}), 0.1);
  EXPECT_NEAR(pl.loss.item<double>(), -2.0, 1e-6);
  EXPECT_EQ(pl.clip_fraction, 0.0);
  EXPECT_NEAR(pl.approx_kl, 0.0, 1e-9);
}

// ---- Clipped value loss ----------------------------------------------------------------------

double ValueLoss(float v, float old_v, float target, double clip, double delta) {
  return ClippedValueLoss(T({v}), T({old_v}), T({target}), clip, delta).item<double>();
}

TEST(ClippedValueLossTest, TakesTheLargerOfClippedAndUnclippedHuberErrors) {
  // old 0, clip 0.2, delta 1.
  // v 0.5 -> clipped 0.2; target 0.5: clipped error 0.3 (0.045) > unclipped 0.
  EXPECT_NEAR(ValueLoss(0.5f, 0, 0.5f, 0.2, 1.0), 0.5 * 0.3 * 0.3, 1e-6);
  // v 2 -> clipped 0.2; target 0: unclipped error 2 (linear: 1.5) > clipped 0.2 (0.02).
  EXPECT_NEAR(ValueLoss(2, 0, 0, 0.2, 1.0), 1.5, 1e-6);
  // v 3 -> clipped 0.2; target 3.5: clipped error 3.3 (linear: 2.8) > unclipped 0.5 (0.125).
  EXPECT_NEAR(ValueLoss(3, 0, 3.5f, 0.2, 1.0), 2.8, 1e-5);
  // v 0.1 inside the clip: both errors 2.9 (linear: 2.4).
  EXPECT_NEAR(ValueLoss(0.1f, 0, 3, 0.2, 1.0), 2.4, 1e-5);
  // The mean over a batch of the four.
  const torch::Tensor all = ClippedValueLoss(T({0.5f, 2, 3, 0.1f}), torch::zeros({4}),
                                             T({0.5f, 0, 3.5f, 3}), 0.2, 1.0);
  EXPECT_NEAR(all.item<double>(), (0.045 + 1.5 + 2.8 + 2.4) / 4, 1e-5);
}

TEST(ClippedValueLossTest, HuberIsQuadraticUpToDeltaAndLinearBeyond) {
  // No clipping in effect (value unchanged): loss = Huber(target - v).
  EXPECT_NEAR(ValueLoss(0, 0, 0.9f, 0.2, 1.0), 0.5 * 0.81, 1e-6);        // quadratic
  EXPECT_NEAR(ValueLoss(0, 0, 1.0f, 0.2, 1.0), 0.5, 1e-6);               // the joint
  EXPECT_NEAR(ValueLoss(0, 0, -1.1f, 0.2, 1.0), 1.0 * (1.1 - 0.5), 1e-6);  // linear
  EXPECT_NEAR(ValueLoss(0, 0, 7, 0.2, 2.0), 2.0 * (7 - 1.0), 1e-5);      // delta 2
  EXPECT_NEAR(ValueLoss(0, 0, 2.9f, 0.2, 10.0), 0.5 * 2.9 * 2.9, 1e-5);  // default delta 10
}

// ---- Masked distributions --------------------------------------------------------------------

TEST(EvaluateTest, MaskedCategoriesHaveProbabilityZero) {
  const torch::Tensor logits = Row({1, 2, 3, 4}).expand({4, 4});
  const torch::Tensor mask = Row({1, 0, 1, 0}).expand({4, 4});
  const torch::Tensor actions = torch::tensor({0, 1, 2, 3}).unsqueeze(1);
  const Dist d = Evaluate(false, logits, mask, actions);
  const torch::Tensor p = d.log_prob.exp();
  const double z = std::exp(1.0) + std::exp(3.0);
  EXPECT_NEAR(p[0].item<double>(), std::exp(1.0) / z, 1e-6);
  EXPECT_EQ(p[1].item<double>(), 0.0);
  EXPECT_NEAR(p[2].item<double>(), std::exp(3.0) / z, 1e-6);
  EXPECT_EQ(p[3].item<double>(), 0.0);
  EXPECT_TRUE(torch::isfinite(d.entropy).all().item<bool>());
}

TEST(EvaluateTest, UniformMaskedCategoricalHasEntropyLogOfTheValidCount) {
  const torch::Tensor logits = torch::zeros({3, 5});
  const torch::Tensor mask = T({1, 1, 1, 1, 1, 1, 0, 1, 0, 1, 0, 0, 0, 1, 0})
                                 .reshape({3, 5});
  const Dist d = Evaluate(false, logits, mask, torch::tensor({0, 2, 3}).unsqueeze(1));
  EXPECT_NEAR(d.entropy[0].item<double>(), std::log(5.0), 1e-6);
  EXPECT_NEAR(d.entropy[1].item<double>(), std::log(3.0), 1e-6);
  EXPECT_NEAR(d.entropy[2].item<double>(), 0.0, 1e-6);
  EXPECT_NEAR(d.log_prob[1].item<double>(), -std::log(3.0), 1e-6);
  EXPECT_NEAR(d.log_prob[2].item<double>(), 0.0, 1e-6);
}

double H(double p) { return -(p * std::log(p) + (1 - p) * std::log(1 - p)); }
double Sig(double x) { return 1 / (1 + std::exp(-x)); }

TEST(EvaluateTest, BernoulliSumsOnlyOverUnmaskedOutputs) {
  const torch::Tensor logits = Row({0.5f, -1, 2});
  const torch::Tensor mask = Row({1, 0, 1});
  const Dist d = Evaluate(true, logits, mask, Row({1, 1, 0}));
  EXPECT_NEAR(d.log_prob.item<double>(), std::log(Sig(0.5)) + std::log(1 - Sig(2)), 1e-6);
  EXPECT_NEAR(d.entropy.item<double>(), H(Sig(0.5)) + H(Sig(2)), 1e-6);
  // The masked output's bit changes nothing.
  const Dist d0 = Evaluate(true, logits, mask, Row({1, 0, 0}));
  EXPECT_EQ(d0.log_prob.item<double>(), d.log_prob.item<double>());
}

TEST(SampleTest, DeterministicTakesTheModeAndMaskedBitsAreZero) {
  torch::Generator gen = at::detail::createCPUGenerator(1);
  // The largest logit is masked: the mode is the best valid one.
  const torch::Tensor c = Sample(false, Row({5, 1, 0}), Row({0, 1, 1}), true, gen);
  ASSERT_EQ(c.sizes(), (std::vector<int64_t>{1, 1}));
  EXPECT_EQ(c.item<int>(), 1);
  const torch::Tensor b = Sample(true, Row({2, -2, 3, 0.1f}), Row({1, 1, 0, 1}), true, gen);
  EXPECT_TRUE(torch::equal(b, torch::tensor({1, 0, 0, 1}, torch::kInt).unsqueeze(0))) << b;
}

TEST(SampleTest, SampledFrequenciesMatchTheProbabilities) {
  constexpr int kRows = 60000;
  torch::Generator gen = at::detail::createCPUGenerator(7);
  // Categorical: p = 1/6, 2/6, 3/6 and a masked category with the largest logit.
  const torch::Tensor logits =
      Row({0, float(std::log(2.0)), float(std::log(3.0)), 10}).expand({kRows, 4});
  const torch::Tensor mask = Row({1, 1, 1, 0}).expand({kRows, 4});
  const torch::Tensor a = Sample(false, logits, mask, false, gen).to(torch::kLong).squeeze(1);
  const torch::Tensor counts = torch::bincount(a, {}, 4).to(torch::kDouble) / kRows;
  // Binomial standard deviation <= 0.5 / sqrt(60000) = 0.002: 0.01 is 5 sigma.
  EXPECT_NEAR(counts[0].item<double>(), 1.0 / 6, 0.01);
  EXPECT_NEAR(counts[1].item<double>(), 2.0 / 6, 0.01);
  EXPECT_NEAR(counts[2].item<double>(), 3.0 / 6, 0.01);
  EXPECT_EQ(counts[3].item<double>(), 0.0);
  // Bernoulli: p = 0.5, 0.75 and a masked output with p ~ 1.
  const torch::Tensor bl = Row({0, float(std::log(3.0)), 10}).expand({kRows, 3});
  const torch::Tensor bm = Row({1, 1, 0}).expand({kRows, 3});
  const torch::Tensor bits = Sample(true, bl, bm, false, gen).to(torch::kDouble).mean(0);
  EXPECT_NEAR(bits[0].item<double>(), 0.5, 0.01);
  EXPECT_NEAR(bits[1].item<double>(), 0.75, 0.01);
  EXPECT_EQ(bits[2].item<double>(), 0.0);
  // The same generator seed draws the same actions.
  torch::Generator g1 = at::detail::createCPUGenerator(3), g2 = at::detail::createCPUGenerator(3);
  EXPECT_TRUE(torch::equal(Sample(false, logits, mask, false, g1),
                           Sample(false, logits, mask, false, g2)));
}

// ---- Recurrent actor -------------------------------------------------------------------------

// A recurrent actor whose head has gain 1 (not 0.01), so that state differences show in the
// logits well above float rounding.
Actor MakeActor(int lstm) {
  torch::manual_seed(11);
  Actor a(5, std::vector<int>{16, 8}, lstm, 3);
  InitLinear(a->head, 1.0);
  return a;
}

TEST(ActorTest, StartResetsOnlyThatRowsState) {
  torch::NoGradGuard no_grad;
  Actor a = MakeActor(6);
  torch::manual_seed(5);
  LstmState s = a->Zero(3);
  a->Step(torch::randn({3, 5}), torch::ones({3}), s);
  for (int t = 0; t < 3; ++t) a->Step(torch::randn({3, 5}), torch::zeros({3}), s);
  const torch::Tensor x = torch::randn({3, 5});
  LstmState kept = {s.h.clone(), s.c.clone()};
  const torch::Tensor no_reset = a->Step(x, torch::zeros({3}), kept);
  const torch::Tensor out = a->Step(x, T({0, 1, 0}), s);
  LstmState fresh = a->Zero(3);
  const torch::Tensor from_zero = a->Step(x, torch::zeros({3}), fresh);
  // Row 1 acts as a fresh actor; rows 0 and 2 keep their memory.
  EXPECT_TRUE(torch::allclose(out[1], from_zero[1], 1e-5, 1e-6)) << out[1] << from_zero[1];
  EXPECT_FALSE(torch::allclose(out[1], no_reset[1], 1e-3, 1e-4));
  for (int r : {0, 2}) {
    EXPECT_TRUE(torch::allclose(out[r], no_reset[r], 1e-5, 1e-6)) << r;
    EXPECT_FALSE(torch::allclose(out[r], from_zero[r], 1e-3, 1e-4)) << r;
  }
  EXPECT_TRUE(torch::allclose(s.h[1], fresh.h[1], 1e-5, 1e-6));
}

TEST(ActorTest, SequenceOverAChunkEqualsSteppingThroughIt) {
  torch::NoGradGuard no_grad;
  for (int lstm : {6, 0}) {
    Actor a = MakeActor(lstm);
    torch::manual_seed(6);
    constexpr int L = 6, B = 4;
    const torch::Tensor x = torch::randn({L, B, 5});
    // Episode starts mid-chunk in rows 1 and 3, at the chunk start in row 2.
    torch::Tensor starts = torch::zeros({L, B});
    starts[2][1] = 1;
    starts[4][3] = 1;
    starts[0][2] = 1;
    LstmState s0;
    if (lstm > 0) s0 = {torch::randn({B, lstm}) * 0.5, torch::randn({B, lstm}) * 0.5};
    const torch::Tensor seq = a->Sequence(x, starts, s0);
    ASSERT_EQ(seq.sizes(), (std::vector<int64_t>{L, B, 3}));
    LstmState s;
    if (lstm > 0) s = {s0.h.clone(), s0.c.clone()};
    for (int t = 0; t < L; ++t) {
      const torch::Tensor step = a->Step(x[t], starts[t], s);
      EXPECT_TRUE(torch::allclose(seq[t], step, 1e-5, 1e-6)) << "lstm " << lstm << ", t " << t;
    }
  }
}

// Gradients flow through the chunk into the initial state's successors (training uses them).
TEST(ActorTest, SequenceIsDifferentiable) {
  Actor a = MakeActor(6);
  torch::manual_seed(8);
  const torch::Tensor out =
      a->Sequence(torch::randn({3, 2, 5}), torch::zeros({3, 2}), a->Zero(2));
  out.sum().backward();
  for (const auto& p : a->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
  }
  EXPECT_GT(a->lstm->weight_hh.grad().abs().sum().item<double>(), 0.0);
}

}  // namespace
}  // namespace policy::nets
