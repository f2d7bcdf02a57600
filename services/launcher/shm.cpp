#include "launcher/shm.hpp"

#include <fstream>
#include <string_view>
#include <system_error>

namespace dcalnet::launcher {

namespace fs = std::filesystem;

namespace {
bool is_fastdds_name(std::string_view n) {
  for (std::string_view p : {"fast_datasharing_", "fastrtps_", "sem.fastrtps_", "fastdds_",
                             "sem.fastdds_"})
    if (n.substr(0, p.size()) == p) return true;
  return false;
}
}  // namespace

std::set<std::string> fastdds_shm_entries(const fs::path& dir) {
  std::set<std::string> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (is_fastdds_name(n)) out.insert(n);
  }
  return out;
}

std::set<std::string> shm_in_use(const fs::path& dir) {
  std::set<std::string> used;
  const std::string prefix = (dir / "").string();  // "/dev/shm/"
  auto take = [&](std::string_view path) {
    if (path.substr(0, prefix.size()) != prefix) return;
    std::string_view rest = path.substr(prefix.size());
    if (auto sp = rest.find(' '); sp != std::string_view::npos) rest = rest.substr(0, sp);  // " (deleted)"
    used.insert(std::string(rest));
  };
  std::error_code ec;
  for (fs::directory_iterator it("/proc", ec), end; !ec && it != end; it.increment(ec)) {
    const std::string pid = it->path().filename().string();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream maps(it->path() / "maps");
    for (std::string line; std::getline(maps, line);)
      if (auto p = line.find(prefix); p != std::string::npos) take(std::string_view(line).substr(p));
    std::error_code ec2;
    for (fs::directory_iterator fd(it->path() / "fd", ec2), fend; !ec2 && fd != fend;
         fd.increment(ec2)) {
      std::error_code ec3;
      const fs::path target = fs::read_symlink(fd->path(), ec3);
      if (!ec3) take(target.string());
    }
  }
  return used;
}

std::vector<std::string> clean_fastdds_shm(const std::set<std::string>& before, const fs::path& dir) {
  std::vector<std::string> removed;
  const auto now = fastdds_shm_entries(dir);
  std::set<std::string> fresh;
  for (const auto& n : now)
    if (!before.count(n)) fresh.insert(n);
  if (fresh.empty()) return removed;
  const auto used = shm_in_use(dir);
  for (const auto& n : fresh) {
    if (used.count(n)) continue;
    std::error_code ec;
    if (fs::remove(dir / n, ec)) removed.push_back(n);
  }
  return removed;
}

}  // namespace dcalnet::launcher
