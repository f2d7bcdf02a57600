#pragma once
// A fresh temporary folder for a test, removed with everything in it at scope exit.
#include <stdlib.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace dcalnet::test {

struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& tag = "run") {
    std::string tmpl = (std::filesystem::temp_directory_path() / ("dcalnet-test-" + tag + "-XXXXXX")).string();
    path = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

}  // namespace dcalnet::test
