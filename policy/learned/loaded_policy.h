#pragma once
// A policy file read once (MuJoCo's mjModel for policies): the description and both actors'
// weights, checked (format, shapes, finite weights) when it is loaded and immutable after.
// Every team built from it (policy::MakeTeam with TeamSpec::policy set) shares it and keeps
// only its own light per-run state (the higher layer's LSTM state, its draws, its buffers), so
// that a report, an eval or a falsifier that builds many teams opens the file once.
// Torch-free interface; the weights live in the torch backend (policy/learned/backend.h).
#include <filesystem>
#include <memory>
#include <string>

#include "policy/learned/policy_file.h"

namespace policy {

class LoadedPolicy {
 public:
  virtual ~LoadedPolicy() = default;
  LoadedPolicy(const LoadedPolicy&) = delete;
  LoadedPolicy& operator=(const LoadedPolicy&) = delete;

  /// The path it was loaded from, as given (the name rollouts and reports record).
  const std::string& file() const { return file_; }
  /// Its description (policy_file.h).
  const PolicyInfo& info() const { return info_; }

 protected:
  LoadedPolicy(std::string file, PolicyInfo info) : file_(std::move(file)), info_(std::move(info)) {}

 private:
  std::string file_;
  PolicyInfo info_;
};

/// Reads the policy file at `path` once: its format, description, both actors, and checks that
/// the actors have the shapes of the description and that every weight is finite.
/// @throws std::runtime_error "policy file 'P': ..." naming what is wrong: missing, a directory,
///   not a torch archive, another format, a field of the description, a parameter of another
///   shape, or "actor_hi parameter NAME holds N NaN ..." for weights that are not finite; also
///   if the torch backend cannot be loaded.
std::shared_ptr<const LoadedPolicy> LoadPolicy(const std::filesystem::path& path);

}  // namespace policy
