// A scratch folder per test process. ctest runs every test case as its own process, in
// parallel, so a folder shared by name between cases is a race (one case truncating a file
// another is reading; seen in CI). Each process gets /tmp/mmx_test_<pid>/, removed at exit.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace mmx::test {

inline const std::filesystem::path& processTempRoot() {
  struct Root {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("mmx_test_" + std::to_string(::getpid()));
    ~Root() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Root root;
  return root.path;
}

// `name` under this process's root, created; emptied first when `fresh`.
inline std::filesystem::path tempDir(const std::string& name, bool fresh = false) {
  const std::filesystem::path d = processTempRoot() / name;
  if (fresh) std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace mmx::test
