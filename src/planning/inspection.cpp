#include "mmx/planning/inspection.hpp"

#include <cmath>

namespace mmx {

int bearingSector(const Vec3& d) {
  const double a = std::atan2(d.y(), d.x()) + kPi / 8.0;  // sector 0 spans -22.5..22.5 deg
  const int s = static_cast<int>(std::floor(a / (kPi / 4.0)));
  return ((s % 8) + 8) % 8;
}

int InspectionCandidate::sectorsSeen() const {
  int n = 0;
  for (int s = 0; s < 8; ++s) n += (seen >> s) & 1;
  return n;
}

}  // namespace mmx
