#include "model/error.h"

namespace model {
namespace {
std::string Format(const std::string& source, int line, const std::string& field,
                   const std::string& reason) {
  std::string out = source.empty() ? std::string("<spec>") : source;
  if (line > 0) {
    out += ':';
    out += std::to_string(line);
  }
  out += ": ";
  if (!field.empty()) out += field + ": ";
  out += reason;
  return out;
}
}  // namespace

SpecError::SpecError(std::string source, int line, std::string field, std::string reason)
    : std::runtime_error(Format(source, line, field, reason)),
      source_(std::move(source)),
      line_(line),
      field_(std::move(field)),
      reason_(std::move(reason)) {}

}  // namespace model
