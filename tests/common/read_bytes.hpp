// A whole file as bytes (empty if it cannot be read), for tests that compare files.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace mmx::test {

inline std::string readBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace mmx::test
