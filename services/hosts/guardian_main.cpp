// dcalnet-hosts-guardian: makes the namespace hosts of a hosts file, and removes them when its
// owner is done — however the owner ends (deployment.hpp explains the protocol).
//
//   dcalnet-hosts-guardian --hosts FILE --owner PID [--watch-fd N] --report-fd M [--log FILE]
//
//   --owner 0      standalone (`dcalnet hosts up`): the guardian owns the deployment itself and
//                  removes it on SIGTERM (`dcalnet hosts down`).
//   --watch-fd N   the read end of a pipe only the owner holds the write end of: EOF (the owner
//                  closed it or died) means remove everything and exit.
//   --report-fd M  one JSON line when the hosts are up ({"ok":true,"state":…,"cleaned":[…]} or
//                  {"ok":false,"error":"…"}), one when they are removed ({"down":true,"problems":[…]}).
//
// SIGINT and SIGHUP are ignored (a terminal's Ctrl-C goes to the launcher, which ends its run in
// order and then closes the pipe); SIGTERM removes everything and exits.
// Exit codes: 0 removed cleanly, 1 something could not be made or removed, 2 bad command line.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/exit_codes.hpp"
#include "hosts/hosts_file.hpp"
#include "hosts/netns.hpp"
#include "hosts/transport_profile.hpp"

namespace {

using namespace dcalnet::hosts;
using json = nlohmann::json;

int g_term_pipe[2] = {-1, -1};

extern "C" void on_term(int) {
  const char c = 't';
  [[maybe_unused]] const auto w = ::write(g_term_pipe[1], &c, 1);
}

void report(int fd, const json& j) {
  if (fd < 0) return;
  const std::string line = j.dump() + "\n";
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t w = ::write(fd, line.data() + done, line.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return;  // nobody listens any more (standalone, or the owner died)
    done += static_cast<std::size_t>(w);
  }
}

std::string iso_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S%z", &tm);
  return buf;
}

void log_line(const std::string& s) { std::fprintf(stderr, "dcalnet-hosts-guardian[%d]: %s\n", ::getpid(), s.c_str()); }

int parse_int(const char* s, const char* what) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v < 0 || v > 1 << 30) {
    std::fprintf(stderr, "dcalnet-hosts-guardian: %s = '%s': expected a non-negative integer\n", what, s);
    std::exit(2);
  }
  return static_cast<int>(v);
}

}  // namespace

int main(int argc, char** argv) {
  std::string hosts_path, log_path;
  int owner = -1, watch_fd = -1, report_fd = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--help" || a == "-h") {
      std::printf("dcalnet-hosts-guardian --hosts FILE --owner PID [--watch-fd N] --report-fd M "
                  "[--log FILE]\n(started by dcalnet: `dcalnet hosts up`, `dcalnet launch --hosts`)\n%s\n",
                  dcalnet::kExitCodeHelp);
      return 0;
    }
    if (!v) {
      std::fprintf(stderr, "dcalnet-hosts-guardian: %s needs a value (or is unknown)\n", a.c_str());
      return 2;
    }
    if (a == "--hosts") hosts_path = v;
    else if (a == "--owner") owner = parse_int(v, "--owner");
    else if (a == "--watch-fd") watch_fd = parse_int(v, "--watch-fd");
    else if (a == "--report-fd") report_fd = parse_int(v, "--report-fd");
    else if (a == "--log") log_path = v;
    else {
      std::fprintf(stderr, "dcalnet-hosts-guardian: unknown option %s\n", a.c_str());
      return 2;
    }
    ++i;
  }
  if (hosts_path.empty() || owner < 0 || report_fd < 0) {
    std::fprintf(stderr, "dcalnet-hosts-guardian: --hosts, --owner and --report-fd are required\n");
    return 2;
  }
  if (!log_path.empty() && !std::freopen(log_path.c_str(), "a", stderr)) return 1;
  ::setsid();  // out of the owner's session and process group (no terminal signals)
  struct sigaction ign {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  for (int s : {SIGINT, SIGHUP, SIGPIPE, SIGQUIT, SIGTSTP}) ::sigaction(s, &ign, nullptr);
  if (::pipe2(g_term_pipe, O_CLOEXEC) != 0) return 1;
  struct sigaction term {};
  term.sa_handler = on_term;
  sigemptyset(&term.sa_mask);
  ::sigaction(SIGTERM, &term, nullptr);

  const bool standalone = owner == 0;
  DeploymentState st;
  st.owner = standalone ? ::getpid() : owner;
  st.owner_start = process_start_time(st.owner).value_or(0);
  st.guardian = ::getpid();
  st.guardian_start = process_start_time(st.guardian).value_or(0);
  st.standalone = standalone;
  st.created = iso_now();
  if (!standalone && st.owner_start == 0) {
    report(report_fd, {{"ok", false}, {"error", "owner " + std::to_string(owner) + " is not running"}});
    return 1;
  }

  json cleaned = json::array();
  try {
    const HostsFile h = load_hosts(hosts_path);
    st.hosts_file = h.source.string();
    st.plan = make_plan(h, st.owner);
    for (const auto& line : clean_leftovers(find_leftovers())) {
      log_line(line);
      cleaned.push_back(line);
    }
    // The state first: a crash while making the namespaces still leaves a record of them.
    write_state(st);
    create_netns(st.plan);
    for (const auto& host : h.hosts) {
      const auto f = transport_file(st.owner, host.name);
      std::filesystem::create_directories(f.parent_path());
      std::ofstream(f) << to_yaml(transport_profile(h, host.name),
                                  "DDS transport of namespace host '" + host.name + "' (" +
                                      st.plan.find(host.name)->ns + "), generated from " +
                                      st.hosts_file);
    }
  } catch (const std::exception& e) {
    std::error_code ec;
    std::filesystem::remove_all(state_dir() / std::to_string(st.owner), ec);
    std::filesystem::remove(state_file(st.owner), ec);
    log_line(std::string("cannot make the hosts: ") + e.what());
    report(report_fd, {{"ok", false}, {"error", e.what()}, {"cleaned", cleaned}});
    return 1;
  }
  log_line("hosts of " + st.hosts_file + " up for owner " + std::to_string(st.owner));
  report(report_fd, {{"ok", true}, {"state", to_json(st)}, {"cleaned", cleaned}});

  // Wait for the owner to let go (EOF on the watch pipe) or for SIGTERM.
  for (;;) {
    pollfd p[2];
    nfds_t n = 0;
    p[n++] = {g_term_pipe[0], POLLIN, 0};
    if (watch_fd >= 0) p[n++] = {watch_fd, POLLIN, 0};
    const int r = ::poll(p, n, -1);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) break;
    if (p[0].revents) break;
    if (n > 1 && p[1].revents) {
      char buf[64];
      const ssize_t got = ::read(watch_fd, buf, sizeof buf);
      if (got == 0 || (got < 0 && errno != EINTR && errno != EAGAIN)) break;
    }
  }
  const auto problems = destroy_netns(st.plan, st.owner > 0 ? static_cast<pid_t>(st.owner) : 0);
  std::error_code ec;
  std::filesystem::remove_all(state_dir() / std::to_string(st.owner), ec);
  std::filesystem::remove(state_file(st.owner), ec);
  for (const auto& p : problems) log_line(p);
  log_line(problems.empty() ? "hosts removed" : "hosts removed with problems");
  report(report_fd, {{"down", true}, {"problems", problems}});
  return problems.empty() ? 0 : 1;
}
