// dcalnet check: validates configuration files without running anything, and writes the reference
// (docs/CONFIG.md) the schemas generate.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "config_kinds.hpp"
#include "core/exit_codes.hpp"
#include "subcommand.hpp"

namespace dcalnet::cli {

namespace {

struct CheckArgs {
  std::vector<std::string> files;
  std::string kind;
  bool reference = false;
  std::string write_reference;
};

const config::Kind* kind_named(const std::string& name) {
  for (const auto& k : config_kinds())
    if (k.name == name) return &k;
  return nullptr;
}

/// Checks one file; prints "FILE: ok (kind)" or the error. true when good.
bool check_one(const std::string& file, const std::string& kind) {
  try {
    const config::Kind* k = nullptr;
    if (!kind.empty()) {
      k = kind_named(kind);
    } else {
      k = &config::pick_kind(config_kinds(), config::Document::load(file));
    }
    k->check(file);
    std::printf("%s: ok (%s)\n", file.c_str(), k->name.c_str());
    return true;
  } catch (const config::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
  } catch (const std::exception& e) {
    // Not a configuration error but it stops the file all the same (e.g. an unreadable file).
    std::fprintf(stderr, "%s: %s\n", file.c_str(), e.what());
  }
  return false;
}

int run_check(const CheckArgs& a) {
  if (a.reference || !a.write_reference.empty()) {
    const std::string ref = config_reference();
    if (a.reference) std::fputs(ref.c_str(), stdout);
    if (!a.write_reference.empty()) {
      std::ofstream out(a.write_reference, std::ios::binary | std::ios::trunc);
      out << ref;
      if (!out.flush()) {
        spdlog::error("{}: cannot write the reference", a.write_reference);
        return kExitFailed;
      }
    }
    if (a.files.empty()) return kExitCompleted;
  }
  if (a.files.empty()) {
    spdlog::error("check: name at least one FILE (or --reference)");
    return kExitBadInput;
  }
  int bad = 0;
  for (const auto& f : a.files) bad += check_one(f, a.kind) ? 0 : 1;
  return bad == 0 ? kExitCompleted : kExitBadInput;
}

}  // namespace

void register_check(CLI::App& root, Registry& reg) {
  auto a = std::make_shared<CheckArgs>();
  CLI::App* sub = root.add_subcommand("check", "Validate configuration files without running anything");
  sub->add_option("files", a->files, "files to check (scenario, experiment, links, QoS, transport, …)");
  std::vector<std::string> names;
  std::string list;
  for (const auto& k : config_kinds()) {
    names.push_back(k.name);
    list += (list.empty() ? "" : ", ") + k.name;
  }
  sub->add_option("--kind", a->kind, "the kind of every FILE (default: recognised by its keys): " + list)
      ->check(CLI::IsMember(names));
  sub->add_flag("--reference", a->reference, "print the configuration reference (docs/CONFIG.md)");
  sub->add_option("--write-reference", a->write_reference, "write the configuration reference to this file");
  sub->footer("Exit code 0 when every FILE is valid, 2 when one is not (each error is printed as "
              "file:line: key = 'value': reason). The reference of every key: docs/CONFIG.md.");
  reg.push_back({sub, [a] { return run_check(*a); }});
}

}  // namespace dcalnet::cli
