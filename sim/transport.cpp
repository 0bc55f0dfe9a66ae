#include "sim/transport.h"

#include <stdexcept>
#include <string>

namespace sim {

TransportCount CountTransport(const model::Model& m, std::span<const model::WeightClass> classes,
                              std::span<const unsigned char> delivered) {
  if (classes.size() != delivered.size()) {
    throw std::invalid_argument("CountTransport: " + std::to_string(classes.size()) +
                                " classes but " + std::to_string(delivered.size()) +
                                " delivered flags");
  }
  TransportCount c;
  for (std::size_t l = 0; l < classes.size(); ++l) {
    if (!m.class_transportable[static_cast<int>(classes[l])]) continue;
    ++c.transportable;
    c.delivered += delivered[l] != 0 ? 1 : 0;
  }
  return c;
}

TransportCount CountTransport(const model::Model& m, const BatchState& s, int env) {
  TransportCount c;
  for (int l = 0; l < m.num_objects; ++l) {
    if (!m.class_transportable[static_cast<int>(s.true_class(env, l))]) continue;
    ++c.transportable;
    c.delivered += s.delivered(env, l) ? 1 : 0;
  }
  return c;
}

double EpisodeCor(const TransportCount& c) {
  if (c.transportable <= 0) {
    throw std::invalid_argument("no transportable object: COR is undefined (0/0)");
  }
  return static_cast<double>(c.delivered) / c.transportable;
}

std::string NoCorReason(const model::Model& m) {
  if (m.num_transportable > 0) return {};
  return "scenario '" + m.spec.name + "' has no transportable object (every class needs more " +
         "robots than its " + std::to_string(m.num_robots) + "): COR is undefined";
}

}  // namespace sim
