#include "hosts/deployment.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <thread>

#include <nlohmann/json.hpp>

#include "hosts/tool.hpp"

extern char** environ;

namespace dcalnet::hosts {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

fs::path guardian_program(const fs::path& bin_dir) {
  constexpr const char* kName = "dcalnet-hosts-guardian";
  if (!bin_dir.empty()) return bin_dir / kName;
  if (const char* env = std::getenv("DCALNET_BIN_DIR"); env && *env) return fs::path(env) / kName;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return (ec ? fs::current_path() : exe.parent_path()) / kName;
}

namespace {

/// Reads one '\n'-terminated line from fd within the deadline ("" on EOF or timeout).
std::string read_line(int fd, Clock::time_point deadline, bool* timed_out) {
  std::string line;
  *timed_out = false;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) {
      *timed_out = true;
      return line;
    }
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left.count()));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    char c = 0;
    const ssize_t got = ::read(fd, &c, 1);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return line;
    if (c == '\n') return line;
    line += c;
  }
}

struct Spawned {
  pid_t pid = -1;
  int watch_w = -1;   ///< ours: the guardian's watch pipe (write end), -1 if standalone
  int report_r = -1;  ///< ours: the guardian's report pipe (read end)
};

/// Spawns the guardian in a new session, its watch pipe on fd 3 and its report pipe on fd 4.
Spawned spawn_guardian(const HostsFile& h, const fs::path& bin_dir, bool standalone,
                       const std::string& log) {
  const fs::path prog = guardian_program(bin_dir);
  if (::access(prog.c_str(), X_OK) != 0)
    throw HostsError(prog.string() + ": not found or not executable (build the target "
                     "dcalnet_hosts_guardian, or set --bin-dir)");
  int watch[2] = {-1, -1}, rep[2] = {-1, -1};
  if ((!standalone && ::pipe2(watch, O_CLOEXEC) != 0) || ::pipe2(rep, O_CLOEXEC) != 0)
    throw HostsError(std::string("pipe2: ") + std::strerror(errno));
  std::vector<std::string> args{prog.string(), "--hosts", h.source.string(), "--owner",
                                standalone ? "0" : std::to_string(::getpid()), "--report-fd", "4"};
  if (!standalone) args.insert(args.end(), {"--watch-fd", "3"});
  if (!log.empty()) args.insert(args.end(), {"--log", log});
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!standalone) posix_spawn_file_actions_adddup2(&fa, watch[0], 3);
  posix_spawn_file_actions_adddup2(&fa, rep[1], 4);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  // Nothing of ours kept open in it: whoever reads our stdout (a test, `| tee`) must see EOF
  // when we exit, not when the guardian does. Its messages go to the log (standalone) or to our
  // stderr (a launch: they belong in the launcher's log, and it exits right after us).
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  if (!log.empty()) {
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  }
  posix_spawnattr_t attr;
  // A session of its own from the first instruction: a Ctrl-C in the owner's terminal, or a
  // kill of the owner's process group, never reaches it.
  init_child_spawnattr(attr, POSIX_SPAWN_SETSID);
  std::vector<char*> av;
  for (auto& a : args) av.push_back(a.data());
  av.push_back(nullptr);
  Spawned s;
  const int rc = ::posix_spawn(&s.pid, prog.c_str(), &fa, &attr, av.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  if (!standalone) ::close(watch[0]);
  ::close(rep[1]);
  if (rc != 0) {
    if (!standalone) ::close(watch[1]);
    ::close(rep[0]);
    throw HostsError(prog.string() + ": cannot start: " + std::strerror(rc));
  }
  s.watch_w = standalone ? -1 : watch[1];
  s.report_r = rep[0];
  return s;
}

/// Reads the guardian's "up" report; throws HostsError with its message on failure.
json read_up_report(const Spawned& s, std::chrono::milliseconds timeout, std::vector<std::string>* cleaned) {
  bool timed_out = false;
  const std::string line = read_line(s.report_r, Clock::now() + timeout, &timed_out);
  if (timed_out)
    throw HostsError("dcalnet-hosts-guardian (pid " + std::to_string(s.pid) + ") did not report within " +
                     std::to_string(timeout.count()) + " ms");
  json j = json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw HostsError("dcalnet-hosts-guardian (pid " + std::to_string(s.pid) + ") ended without a report" +
                     (line.empty() ? std::string() : ": " + line));
  if (cleaned && j.contains("cleaned"))
    for (const auto& c : j["cleaned"]) cleaned->push_back(c.get<std::string>());
  if (!j.value("ok", false)) throw HostsError(j.value("error", std::string("the hosts could not be made")));
  return j;
}

void reap(pid_t pid, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  for (;;) {
    int st = 0;
    const pid_t r = ::waitpid(pid, &st, WNOHANG);
    if (r == pid || (r < 0 && errno == ECHILD)) return;
    if (Clock::now() >= end) {
      // It could not finish: kill it; the next up() cleans what it left.
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &st, 0);
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

const DeploymentState* standalone_of(const std::vector<DeploymentState>& states, const HostsFile& h) {
  for (const auto& s : states)
    if (s.standalone && s.hosts_file == h.source.string() && s.alive()) return &s;
  return nullptr;
}

}  // namespace

std::unique_ptr<Deployment> Deployment::up(const HostsFile& h, const UpOptions& o) {
  std::unique_ptr<Deployment> d(new Deployment(h));
  if (h.kind != HostsKind::Netns) return d;
  if (o.attach) {
    const auto states = read_states();
    if (const auto* s = standalone_of(states, h)) {
      d->state_ = *s;
      d->attached_ = true;
      return d;
    }
  }
  Spawned s = spawn_guardian(h, o.bin_dir, /*standalone=*/false, "");
  d->guardian_ = s.pid;
  d->watch_fd_ = s.watch_w;
  d->report_fd_ = s.report_r;
  try {
    const json j = read_up_report(s, o.timeout, &d->cleaned_);
    d->state_ = state_from_json(j.at("state"));
  } catch (...) {
    d->down();
    throw;
  }
  return d;
}

Deployment::~Deployment() {
  if (!attached_) down();
}

std::vector<std::string> Deployment::down() {
  std::vector<std::string> problems;
  if (std::string p = leave_launcher_host(); !p.empty()) problems.push_back(p);
  if (down_ || attached_ || guardian_ < 0) {
    down_ = true;
    return problems;
  }
  down_ = true;
  ::close(watch_fd_);  // the guardian's cue
  watch_fd_ = -1;
  bool timed_out = false;
  // The "up" line was read already; the next one is the "down" report.
  const std::string line = read_line(report_fd_, Clock::now() + std::chrono::seconds(30), &timed_out);
  const json j = json::parse(line, nullptr, false);
  if (timed_out) problems.push_back("dcalnet-hosts-guardian did not finish removing the hosts in 30 s");
  else if (j.is_discarded() || !j.is_object())
    problems.push_back("dcalnet-hosts-guardian ended without a report (the next `up` removes what is left)");
  else
    for (const auto& p : j.value("problems", json::array())) problems.push_back(p.get<std::string>());
  ::close(report_fd_);
  report_fd_ = -1;
  reap(guardian_, std::chrono::seconds(5));
  guardian_ = -1;
  return problems;
}

const std::string& Deployment::namespace_of(const std::string& host) const {
  const NetnsHost* n = state_.plan.find(host);
  if (!n) throw HostsError(file_.source.string() + ": no namespace host '" + host + "'");
  return n->ns;
}

const Host& Deployment::host_of(const std::string& service) const {
  const Host* h = file_.host_of(service);
  if (!h) throw HostsError(file_.source.string() + ": service '" + service + "' is placed on no host");
  return *h;
}

fs::path Deployment::transport_file(const std::string& host) const {
  if (!netns()) throw HostsError(file_.source.string() + ": transport files are made for netns hosts only");
  (void)namespace_of(host);
  return hosts::transport_file(state_.owner, host);
}

std::vector<std::string> Deployment::command_for(const std::string& service,
                                                 const std::vector<std::string>& argv) const {
  const Host& h = host_of(service);
  if (!netns())
    throw HostsError(file_.source.string() + ": ssh commands are built by ssh_command() (ssh.hpp)");
  std::vector<std::string> cmd{find_tool("ip"), "netns", "exec", namespace_of(h.name)};
  if (cmd[0].empty()) throw HostsError("ip (iproute2) not found: deploy/setup.sh installs it");
  cmd.insert(cmd.end(), argv.begin(), argv.end());
  return cmd;
}

void Deployment::enter_launcher_host() {
  if (!netns()) return;
  if (home_ns_fd_ < 0) {
    home_ns_fd_ = ::open("/proc/thread-self/ns/net", O_RDONLY | O_CLOEXEC);
    if (home_ns_fd_ < 0) throw HostsError(std::string("cannot open /proc/thread-self/ns/net: ") + std::strerror(errno));
  }
  enter_namespace(namespace_of(host_of("launcher").name));
}

std::string Deployment::leave_launcher_host() {
  if (home_ns_fd_ < 0) return "";
  std::string problem;
  if (::setns(home_ns_fd_, CLONE_NEWNET) != 0)
    problem = std::string("cannot return to the launcher's own network namespace: ") + std::strerror(errno);
  ::close(home_ns_fd_);
  home_ns_fd_ = -1;
  return problem;
}

DeploymentState up_standalone(const HostsFile& h, const fs::path& bin_dir, std::vector<std::string>* cleaned) {
  if (h.kind != HostsKind::Netns)
    throw HostsError(h.source.string() + ": kind ssh: real machines are not brought up by dcalnet");
  const auto states = read_states();
  if (const auto* s = standalone_of(states, h))
    throw HostsError(h.source.string() + ": already up (guardian pid " + std::to_string(s->guardian) +
                     "; `dcalnet hosts down " + h.source.string() + "` first)");
  std::error_code ec;
  fs::create_directories(state_dir(), ec);
  const std::string log = (state_dir() / ("standalone-" + h.name + ".log")).string();
  Spawned s = spawn_guardian(h, bin_dir, /*standalone=*/true, log);
  try {
    const json j = read_up_report(s, std::chrono::seconds(30), cleaned);
    ::close(s.report_r);
    // Not reaped by us: it outlives this process (init adopts it).
    return state_from_json(j.at("state"));
  } catch (...) {
    ::close(s.report_r);
    ::kill(s.pid, SIGTERM);
    reap(s.pid, std::chrono::seconds(10));
    throw;
  }
}

bool down_standalone(const HostsFile& h, std::vector<std::string>* lines) {
  bool found = false;
  for (const auto& s : read_states()) {
    if (!s.standalone || s.hosts_file != h.source.string()) continue;
    found = true;
    if (same_process_alive(s.guardian, s.guardian_start)) {
      ::kill(s.guardian, SIGTERM);
      const auto end = Clock::now() + std::chrono::seconds(30);
      while (same_process_alive(s.guardian, s.guardian_start) && Clock::now() < end)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (lines) lines->push_back("stopped guardian " + std::to_string(s.guardian));
    }
    // Whatever the guardian could not remove (or all of it, if it was gone already).
    std::vector<std::string> left;
    for (const auto& ns : s.plan.namespaces())
      for (const auto& have : list_namespaces())
        if (have == ns) left.push_back(ns);
    if (!left.empty() || fs::exists(state_file(s.owner))) {
      Leftover l;
      l.owner = s.owner;
      l.namespaces = left;
      l.has_state = fs::exists(state_file(s.owner));
      l.why = "`hosts down` of " + s.hosts_file;
      for (auto& line : clean_leftovers({l}))
        if (lines) lines->push_back(line);
    }
    if (lines)
      for (const auto& ns : s.plan.namespaces()) lines->push_back("removed " + ns);
  }
  return found;
}

}  // namespace dcalnet::hosts
