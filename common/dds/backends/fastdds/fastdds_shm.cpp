#include "fastdds_shm.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>
#include <system_error>
#include <vector>

namespace dcalnet::dds::fastdds {
namespace fs = std::filesystem;

namespace {

constexpr const char* kShmDir = "/dev/shm";

bool ends_with(const std::string& s, const char* suffix) {
  return s.size() >= 3 && s.compare(s.size() - 3, 3, suffix) == 0;
}

// Fast DDS keeps an flock on a segment's/port's lock files ("<name>_el" exclusive, "<name>_sl"
// shared) for as long as a live process uses it; the kernel drops the lock when that process dies.
// So a lock file we can lock exclusively belongs to nobody. flock conflicts between open file
// descriptions even within one process, so our own live participants are safe too.
struct HeldLock {
  int fd = -1;
  ~HeldLock() {
    if (fd >= 0) ::close(fd);  // releases the flock
  }
};

}  // namespace

int clean_unused_shm(std::chrono::milliseconds min_age) {
  std::error_code ec;
  fs::directory_iterator it(kShmDir, ec);
  if (ec) return 0;

  // base name -> its lock files
  std::map<std::string, std::vector<fs::path>> locks;
  for (const auto& entry : it) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fastrtps_", 0) != 0) continue;
    if (ends_with(name, "_el") || ends_with(name, "_sl")) {
      locks[name.substr(0, name.size() - 3)].push_back(entry.path());
    }
  }

  const auto now = fs::file_time_type::clock::now();
  int removed = 0;
  for (const auto& [base, files] : locks) {
    std::vector<HeldLock> held(files.size());
    bool unused = true;
    for (std::size_t i = 0; i < files.size() && unused; ++i) {
      const auto mtime = fs::last_write_time(files[i], ec);
      if (ec || now - mtime < min_age) {
        unused = false;
        break;
      }
      held[i].fd = ::open(files[i].c_str(), O_RDWR | O_CLOEXEC);
      if (held[i].fd < 0 || ::flock(held[i].fd, LOCK_EX | LOCK_NB) != 0) unused = false;
    }
    if (!unused) continue;
    // Unlink while still holding the locks: a process opening the name now gets a fresh file.
    const fs::path dir(kShmDir);
    fs::remove(dir / base, ec);
    for (const auto& f : files) fs::remove(f, ec);
    if (base.rfind("fastrtps_port", 0) == 0) fs::remove(dir / ("sem." + base + "_mutex"), ec);
    ++removed;
  }
  return removed;
}

}  // namespace dcalnet::dds::fastdds
