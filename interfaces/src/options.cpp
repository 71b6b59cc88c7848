#include "slict/interfaces/options.hpp"

#include <cmath>
#include <sstream>

namespace slict {

std::string Range::to_string() const {
  std::ostringstream os;
  os << (open_lo ? "(" : "[");
  if (std::isinf(lo)) os << "-inf"; else os << lo;
  os << ", ";
  if (std::isinf(hi)) os << "inf"; else os << hi;
  os << "]";
  return os.str();
}

}  // namespace slict
