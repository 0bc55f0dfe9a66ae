// libFuzzer target for the scenario loader (model/spec_yaml.h) and Compile().
//
// Contract under test: for any bytes, LoadSpecFromString either returns a spec or throws
// SpecError; a loaded spec either compiles or fails with SpecError; and
// SaveSpecToString -> LoadSpecFromString reproduces the loaded spec exactly. Anything else
// (another exception, a crash, a sanitizer report, a round-trip mismatch) is a bug.
//
// Run: fuzz_scenario_loader tests/fuzz/corpus/scenario_loader -max_total_time=120

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

#include "model/error.h"
#include "model/model.h"
#include "model/spec_yaml.h"

namespace {

template <typename T>
bool SameValue(const T& a, const T& b) {
  return a == b;
}
template <>
bool SameValue<double>(const double& a, const double& b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

/// The first serialized field in which `a` and `b` differ, or nullptr.
const char* SpecDiff(const model::ScenarioSpec& a, const model::ScenarioSpec& b) {
#define TIHDP_COMPARE(f) \
  if (!SameValue(a.f, b.f)) return #f;
  TIHDP_COMPARE(version) TIHDP_COMPARE(name) TIHDP_COMPARE(description)
  TIHDP_COMPARE(robots.count) TIHDP_COMPARE(robots.max_speed_mps)
  TIHDP_COMPARE(robots.max_yaw_rate_radps) TIHDP_COMPARE(robots.mass_kg)
  TIHDP_COMPARE(robots.footprint_length_m) TIHDP_COMPARE(robots.footprint_width_m)
  TIHDP_COMPARE(robots.collision_radius_m) TIHDP_COMPARE(robots.wheel_track_m)
  TIHDP_COMPARE(robots.max_push_force_n) TIHDP_COMPARE(objects.light)
  TIHDP_COMPARE(objects.medium) TIHDP_COMPARE(objects.heavy) TIHDP_COMPARE(objects.radius_m)
  TIHDP_COMPARE(objects.light_mass_kg) TIHDP_COMPARE(objects.medium_mass_kg)
  TIHDP_COMPARE(objects.heavy_mass_kg) TIHDP_COMPARE(objects.ground_friction)
  TIHDP_COMPARE(task.goal_radius_m) TIHDP_COMPARE(task.episode_steps)
  TIHDP_COMPARE(task.control_period_s) TIHDP_COMPARE(layout.robot_ring_radius_m)
  TIHDP_COMPARE(layout.robot_offset_max_m) TIHDP_COMPARE(layout.object_ring_radius_m)
  TIHDP_COMPARE(layout.object_offset_max_m) TIHDP_COMPARE(layout.goal_ring_radius_m)
  TIHDP_COMPARE(layout.arena_half_extent_m) TIHDP_COMPARE(layout.random_ring_phase)
  TIHDP_COMPARE(layout.random_heading) TIHDP_COMPARE(layout.shuffle_classes)
  TIHDP_COMPARE(physics.substeps) TIHDP_COMPARE(physics.solver_iterations)
  TIHDP_COMPARE(physics.relax_iterations) TIHDP_COMPARE(physics.gravity_mps2)
  TIHDP_COMPARE(physics.contact_friction) TIHDP_COMPARE(physics.contact_slop_m)
  TIHDP_COMPARE(physics.position_correction) TIHDP_COMPARE(physics.max_correction_speed_mps)
  TIHDP_COMPARE(physics.speculative_margin_m)
#undef TIHDP_COMPARE
  return nullptr;
}

[[noreturn]] void Bug(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_scenario_loader: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  model::ScenarioSpec spec;
  try {
    spec = model::LoadSpecFromString(input, "fuzz.yaml");
  } catch (const model::SpecError&) {
    return 0;  // Rejected cleanly: the expected outcome for most inputs.
  } catch (const std::exception& e) {
    Bug("LoadSpecFromString threw a non-SpecError", e.what());
  }

  try {
    (void)model::Compile(spec);
  } catch (const model::SpecError&) {
    // Loaded but semantically invalid: fine, the round trip below must still hold.
  } catch (const std::exception& e) {
    Bug("Compile threw a non-SpecError", e.what());
  }

  const std::string saved = model::SaveSpecToString(spec);
  model::ScenarioSpec reloaded;
  try {
    reloaded = model::LoadSpecFromString(saved, "saved.yaml");
  } catch (const std::exception& e) {
    Bug("a saved spec does not load again", std::string(e.what()) + "\n" + saved);
  }
  if (const char* field = SpecDiff(spec, reloaded)) {
    Bug("round trip changed a field", std::string(field) + "\n" + saved);
  }
  if (model::SaveSpecToString(reloaded) != saved) Bug("saving is not a fixed point", saved);
  return 0;
}
