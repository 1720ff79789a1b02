#pragma once
// The one error type of the protocol layer: what was wrong with the shared-memory segment or
// the core behind it, and what to do about it.
#include <stdexcept>

namespace archi {

class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace archi
