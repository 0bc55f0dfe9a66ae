#pragma once
// Errors for bad user input (Drake's third kind of check): thrown, never silent, and the
// message names the source, the field path and the reason, with the offending value.

#include <stdexcept>
#include <string>

namespace model {

/// A scenario spec that cannot be loaded or compiled.
/// what() reads "<source>:<line>: <field>: <reason>" (line omitted when unknown).
class SpecError : public std::runtime_error {
 public:
  SpecError(std::string source, int line, std::string field, std::string reason);

  const std::string& source() const { return source_; }
  int line() const { return line_; }  ///< 1-based, 0 if unknown.
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string source_;
  int line_;
  std::string field_;
  std::string reason_;
};

}  // namespace model
