#include "core/types.hpp"

namespace spa {

const char* outcome_name(Outcome outcome) {
  switch (outcome) {
    case Outcome::kRunning: return "running";
    case Outcome::kSuccess: return "success";
    case Outcome::kCollision: return "collision";
    case Outcome::kCrossing: return "crossing";
    case Outcome::kTimeout: return "timeout";
  }
  return "unknown";
}

}  // namespace spa
