// fork+exec with the safety a supervisor needs: process group, parent-death signal, logs, and an
// exec-failure report through a close-on-exec pipe (so "no such program" is an error, not exit 127).
#include "launcher/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <thread>

extern char** environ;

namespace dcalnet::launcher {

namespace fs = std::filesystem;

std::string ExitStatus::text() const {
  if (signaled) {
    const char* d = strsignal(signal);
    return "signal " + std::to_string(signal) + (d ? std::string(" (") + d + ")" : "");
  }
  return "exit " + std::to_string(code);
}

ExitStatus ExitStatus::from_wait_status(int status) {
  ExitStatus s;
  if (WIFSIGNALED(status)) {
    s.signaled = true;
    s.signal = WTERMSIG(status);
  } else {
    s.code = WEXITSTATUS(status);
  }
  return s;
}

namespace {
/// wait4 (retrying EINTR) with the child's resource usage folded into its status.
pid_t wait_child(pid_t pid, int options, std::optional<ExitStatus>& out) {
  int st = 0;
  rusage ru{};
  pid_t r;
  do {
    r = ::wait4(pid, &st, options, &ru);
  } while (r < 0 && errno == EINTR);
  if (r == pid) {
    ExitStatus s = ExitStatus::from_wait_status(st);
    s.max_rss_kb = ru.ru_maxrss;  // Linux: KiB
    s.user_s = static_cast<double>(ru.ru_utime.tv_sec) + 1e-6 * static_cast<double>(ru.ru_utime.tv_usec);
    s.system_s = static_cast<double>(ru.ru_stime.tv_sec) + 1e-6 * static_cast<double>(ru.ru_stime.tv_usec);
    out = s;
  }
  return r;
}
}  // namespace

fs::path find_program(const std::string& name) {
  if (name.empty()) return {};
  if (name.find('/') != std::string::npos) return fs::path(name);
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = std::min(p.find(':', start), p.size());
    const fs::path cand = fs::path(p.substr(start, end - start).empty() ? "." : p.substr(start, end - start)) / name;
    if (::access(cand.c_str(), X_OK) == 0) return cand;
    start = end + 1;
  }
  return {};
}

bool process_alive(pid_t pid) {
  if (pid <= 0) return false;
  if (::kill(pid, 0) != 0) return errno == EPERM;  // EPERM: alive but someone else's
  // A zombie still answers kill(0); /proc/<pid>/stat's state field tells.
  std::ifstream st("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(st, line)) return false;
  const auto rp = line.rfind(')');
  if (rp == std::string::npos || rp + 2 >= line.size()) return true;
  return line[rp + 2] != 'Z' && line[rp + 2] != 'X';
}

Child::Child(const SpawnSpec& spec) : name_(spec.name) {
  if (spec.argv.empty()) throw ProcessError(spec.name + ": empty command line");
  const fs::path exe = find_program(spec.argv[0]);
  if (exe.empty() || ::access(exe.c_str(), X_OK) != 0)
    throw ProcessError(spec.name + ": program not found or not executable: " + spec.argv[0]);

  // Everything the child needs is prepared here: between fork and exec only async-signal-safe
  // calls are allowed (the launcher has DDS threads).
  std::vector<char*> argv;
  for (const auto& a : spec.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> env_store;
  for (char** e = environ; e && *e; ++e) {
    const std::string kv = *e;
    const std::string key = kv.substr(0, kv.find('='));
    bool overridden = false;
    for (const auto& o : spec.env) overridden = overridden || o.substr(0, o.find('=')) == key;
    if (!overridden) env_store.push_back(kv);
  }
  for (const auto& o : spec.env) env_store.push_back(o);
  std::vector<char*> envp;
  for (auto& s : env_store) envp.push_back(s.data());
  envp.push_back(nullptr);

  int log_fd = -1;
  if (!spec.log_file.empty()) {
    log_fd = ::open(spec.log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0)
      throw ProcessError(spec.name + ": cannot open log " + spec.log_file.string() + ": " +
                         std::strerror(errno));
  }
  const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  int pipe_fd[2];
  if (::pipe2(pipe_fd, O_CLOEXEC) != 0) {
    if (log_fd >= 0) ::close(log_fd);
    if (null_fd >= 0) ::close(null_fd);
    throw ProcessError(spec.name + ": pipe2: " + std::strerror(errno));
  }
  const pid_t parent = ::getpid();
  const std::string exe_s = exe.string();

  const pid_t pid = ::fork();
  if (pid == 0) {
    // Child: async-signal-safe calls only.
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the launcher died before prctl took effect
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    for (int s : {SIGINT, SIGTERM, SIGPIPE, SIGHUP, SIGCHLD}) ::sigaction(s, &dfl, nullptr);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    if (log_fd >= 0) {
      ::dup2(log_fd, STDOUT_FILENO);
      ::dup2(log_fd, STDERR_FILENO);
    }
    ::execve(exe_s.c_str(), argv.data(), envp.data());
    const int err = errno;
    [[maybe_unused]] auto w = ::write(pipe_fd[1], &err, sizeof err);
    ::_exit(127);
  }
  const int fork_errno = errno;
  ::close(pipe_fd[1]);
  if (log_fd >= 0) ::close(log_fd);
  if (null_fd >= 0) ::close(null_fd);
  if (pid < 0) {
    ::close(pipe_fd[0]);
    throw ProcessError(spec.name + ": fork: " + std::strerror(fork_errno));
  }
  ::setpgid(pid, pid);  // also from here, so the group exists before we ever signal it
  pid_ = pid;

  int child_errno = 0;
  ssize_t got;
  do {
    got = ::read(pipe_fd[0], &child_errno, sizeof child_errno);
  } while (got < 0 && errno == EINTR);
  ::close(pipe_fd[0]);
  if (got == static_cast<ssize_t>(sizeof child_errno)) {
    kill_and_reap();
    throw ProcessError(spec.name + ": exec " + exe_s + ": " + std::strerror(child_errno));
  }
}

Child::~Child() {
  if (pid_ > 0 && !status_) kill_and_reap();
}

std::optional<ExitStatus> Child::poll() {
  if (status_ || pid_ <= 0) return status_;
  const pid_t r = wait_child(pid_, WNOHANG, status_);
  if (r < 0 && errno == ECHILD) status_ = ExitStatus{true, 0, 0};  // reaped elsewhere
  return status_;
}

std::optional<ExitStatus> Child::wait_for(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!poll()) {
    if (std::chrono::steady_clock::now() >= end) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return status_;
}

void Child::signal_group(int sig) const {
  if (pid_ <= 0 || status_) return;
  if (::kill(-pid_, sig) != 0) ::kill(pid_, sig);  // group gone already: the leader itself
}

ExitStatus Child::kill_and_reap() {
  if (status_) return *status_;
  ::kill(-pid_, SIGKILL);
  ::kill(pid_, SIGKILL);
  if (wait_child(pid_, 0, status_) != pid_) status_ = ExitStatus{true, 0, SIGKILL};
  return *status_;
}

}  // namespace dcalnet::launcher
