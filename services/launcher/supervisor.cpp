#include "launcher/supervisor.hpp"

#include <signal.h>

#include <algorithm>
#include <fstream>
#include <thread>

namespace dcalnet::launcher {

bool ProcessRecord::failed() const {
  if (runs.empty()) return false;
  const ProcessRun& last = runs.back();
  if (!last.status) return false;  // still running
  if (last.killed_by_launcher) return true;  // ignored SIGTERM: the stop contract is broken
  if (last.stopped_by_launcher) return false;
  return !last.status->ok();
}

Supervisor::Supervisor() : t0_(std::chrono::steady_clock::now()) {}

Supervisor::~Supervisor() { kill_all(); }

double Supervisor::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

Supervisor::Entry* Supervisor::find(const std::string& name) {
  for (auto& e : entries_)
    if (e.spec.spawn.name == name) return &e;
  return nullptr;
}
const Supervisor::Entry* Supervisor::find(const std::string& name) const {
  for (const auto& e : entries_)
    if (e.spec.spawn.name == name) return &e;
  return nullptr;
}

pid_t Supervisor::start(const SupervisedSpec& spec) {
  if (find(spec.spawn.name)) throw ProcessError(spec.spawn.name + ": started twice");
  auto child = std::make_unique<Child>(spec.spawn);
  ProcessRecord rec;
  rec.name = spec.spawn.name;
  rec.restart = spec.restart;
  rec.max_restarts = spec.max_restarts;
  rec.runs.push_back(ProcessRun{child->pid(), elapsed_s(), -1.0, std::nullopt, false, false});
  records_.push_back(std::move(rec));
  const pid_t pid = child->pid();
  entries_.push_back(Entry{spec, std::move(child), records_.size() - 1, false});
  return pid;
}

void Supervisor::reap(Entry& e, std::vector<SupervisionEvent>* events) {
  if (!e.child || e.child->running()) return;
  ProcessRun& run = records_[e.record].runs.back();
  if (run.status) return;  // already recorded
  run.status = e.child->status();
  run.ended_s = elapsed_s();
  run.stopped_by_launcher = e.term_sent;
  if (events)
    events->push_back(SupervisionEvent{SupervisionEvent::Kind::Exited, e.spec.spawn.name,
                                       e.child->pid(), -1, *run.status,
                                       e.spec.spawn.name + " (pid " + std::to_string(e.child->pid()) +
                                           ") " + run.status->text()});
}

std::vector<SupervisionEvent> Supervisor::poll() {
  std::vector<SupervisionEvent> events;
  events.swap(queued_);
  for (auto& e : entries_) {
    if (!e.child || !e.child->running()) continue;
    if (!e.child->poll()) continue;
    reap(e, &events);
    const ExitStatus st = *e.child->status();
    ProcessRecord& rec = records_[e.record];
    if (st.ok() || stopping_ || e.term_sent) continue;
    if (!e.spec.restart) continue;
    if (rec.restarts() >= e.spec.max_restarts) {
      events.push_back(SupervisionEvent{SupervisionEvent::Kind::GaveUp, rec.name, e.child->pid(), -1,
                                        st, rec.name + ": " + std::to_string(rec.restarts()) +
                                                " restarts used up, not restarting"});
      continue;
    }
    const pid_t old = e.child->pid();
    if (!e.spec.spawn.log_file.empty()) {
      std::ofstream(e.spec.spawn.log_file, std::ios::app)
          << "\n==== dcalnet launcher: " << rec.name << " (pid " << old << ") " << st.text()
          << "; restart " << rec.restarts() + 1 << " of " << e.spec.max_restarts << " at "
          << elapsed_s() << " s ====\n";
    }
    try {
      e.child = std::make_unique<Child>(e.spec.spawn);
      rec.runs.push_back(ProcessRun{e.child->pid(), elapsed_s(), -1.0, std::nullopt, false, false});
      events.push_back(SupervisionEvent{SupervisionEvent::Kind::Restarted, rec.name, old,
                                        e.child->pid(), st,
                                        rec.name + " restarted (" + std::to_string(rec.restarts()) +
                                            " of " + std::to_string(e.spec.max_restarts) + ")"});
    } catch (const ProcessError& err) {
      events.push_back(SupervisionEvent{SupervisionEvent::Kind::RestartFailed, rec.name, old, -1, st,
                                        err.what()});
    }
  }
  return events;
}

bool Supervisor::running(const std::string& name) const {
  const Entry* e = find(name);
  return e && e->child && e->child->running();
}

pid_t Supervisor::pid(const std::string& name) const {
  const Entry* e = find(name);
  return e && e->child ? e->child->pid() : -1;
}

bool Supervisor::all_exited() const {
  return std::none_of(entries_.begin(), entries_.end(),
                      [](const Entry& e) { return e.child && e.child->running(); });
}

std::vector<pid_t> Supervisor::live_pids() const {
  std::vector<pid_t> v;
  for (const auto& e : entries_)
    if (e.child && e.child->running()) v.push_back(e.child->pid());
  return v;
}

bool Supervisor::wait_all(std::chrono::milliseconds timeout) {
  const bool was = stopping_;
  stopping_ = true;
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (true) {
    for (auto& e : entries_)
      if (e.child && e.child->running() && e.child->poll()) reap(e, nullptr);
    if (all_exited()) break;
    if (std::chrono::steady_clock::now() >= end) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  stopping_ = was || all_exited();
  return all_exited();
}

std::vector<std::string> Supervisor::stop_all(std::chrono::milliseconds grace) {
  stopping_ = true;
  for (auto& e : entries_)
    if (e.child && e.child->running() && !e.child->poll()) {
      e.child->signal_group(SIGTERM);
      e.term_sent = true;
    } else if (e.child) {
      reap(e, nullptr);
    }
  wait_all(grace);
  std::vector<std::string> killed;
  for (auto& e : entries_) {
    if (!e.child || !e.child->running()) continue;
    e.child->kill_and_reap();
    reap(e, nullptr);
    records_[e.record].runs.back().killed_by_launcher = true;
    killed.push_back(e.spec.spawn.name);
  }
  return killed;
}

void Supervisor::kill_all() {
  stopping_ = true;
  for (auto& e : entries_)
    if (e.child && e.child->running()) e.child->signal_group(SIGKILL);
  for (auto& e : entries_) {
    if (!e.child || !e.child->running()) continue;
    const bool was_running = !e.child->poll();
    e.child->kill_and_reap();
    reap(e, nullptr);
    if (was_running) records_[e.record].runs.back().killed_by_launcher = true;
  }
}

bool Supervisor::restart_now(const std::string& name, std::string& why) {
  Entry* e = find(name);
  if (!e || !e->child) {
    why = name + " was never started";
    return false;
  }
  ProcessRecord& rec = records_[e->record];
  const pid_t old = e->child->pid();
  e->term_sent = true;  // its end is ours, not a crash
  const ExitStatus st = e->child->kill_and_reap();
  reap(*e, nullptr);
  rec.runs.back().stopped_by_launcher = true;
  if (!e->spec.spawn.log_file.empty())
    std::ofstream(e->spec.spawn.log_file, std::ios::app)
        << "\n==== dcalnet launcher: " << name << " (pid " << old << ") restarted on request at " << elapsed_s()
        << " s ====\n";
  try {
    e->child = std::make_unique<Child>(e->spec.spawn);
    e->term_sent = false;
    rec.runs.push_back(ProcessRun{e->child->pid(), elapsed_s(), -1.0, std::nullopt, false, false});
    queued_.push_back(SupervisionEvent{SupervisionEvent::Kind::Restarted, name, old, e->child->pid(), st,
                                       name + " restarted on request"});
    return true;
  } catch (const ProcessError& err) {
    why = err.what();
    queued_.push_back(SupervisionEvent{SupervisionEvent::Kind::RestartFailed, name, old, -1, st, why});
    return false;
  }
}

void Supervisor::signal(const std::string& name, int sig) {
  Entry* e = find(name);
  if (e && e->child) e->child->signal_group(sig);
}

}  // namespace dcalnet::launcher
