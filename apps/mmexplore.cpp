#include <iostream>

#include "mmx/version.hpp"

int main() {
  std::cout << "mmexplore " << mmx::versionString() << " (" << mmx::gitRevision() << ")\n";
  return 0;
}
