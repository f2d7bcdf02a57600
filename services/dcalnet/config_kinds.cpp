// The list of configuration kinds (see config_kinds.hpp) and the preamble of docs/CONFIG.md.
#include "config_kinds.hpp"

#include "experiment/experiment.hpp"
#include "hosts/hosts_kind.hpp"
#include "linkemu/link_config.hpp"
#include "scenario/scenario.hpp"
#include "study/sweep.hpp"
#if DCALNET_HAVE_DDS_KINDS
#include "dds/qos.hpp"
#include "dds/transport.hpp"
#endif

namespace dcalnet::cli {

namespace {

/// An experiment is checked with everything it names: its scenario and links (the loader does
/// that) and, where the DDS adapter is built, its QoS and transport files.
config::Kind experiment_kind() {
  config::Kind k = experiment::kind();
  k.check = [](const std::filesystem::path& p) {
    const experiment::Experiment e = experiment::load_experiment(p);
#if DCALNET_HAVE_DDS_KINDS
    (void)dds::load_qos_file(e.qos_file);
    (void)dds::load_transport(e.transport_file);
#else
    (void)e;
#endif
  };
  return k;
}

const char* kPreamble = R"(# Configuration reference

Generated from the schemas in the code (`dcalnet check --reference`; `cmake --build build --target
config-docs` rewrites this file). Do not edit it by hand: a unit test fails when it and the schemas
differ.

Every file is strict. An unknown key, a wrong type, a value outside its range, an empty list where
one is needed or a missing required key stops the program (exit code 2) with one message format:

    file:line: dotted.key = 'value': reason

(`file: reason` when the file as a whole is wrong; no line when the value did not come from the file,
e.g. a default or an override). `dcalnet check FILE...` validates any of these files without running
anything. Numbers are written back (resolved files, run folders) in the shortest form that reads back
to the same double.

Columns: the default is what a missing key means (`required` = no default); `allowed` is the range
or the choices, and the meaning says why a range is what it is. `<name>` stands for any name of a map
of names, `[]` for every entry of a list.

## Environment

| variable | what | precedence |
| --- | --- | --- |
| `DCALNET_DDS` | `cyclone` or `fastdds`: the DDS backend of an experiment whose file names none | `--dds` > the file's `backend` > this > `cyclone` |
| `DCALNET_CONTROL_DOMAIN` | 0–232: the control domain of an experiment whose file names none | `--control-domain` > the file's `domains.control` > this > 10 |
| `DCALNET_TELEMETRY_DOMAIN` | 0–232: the telemetry domain, likewise | `--telemetry-domain` > `domains.telemetry` > this > 11 |
| `DCALNET_DEPLOY_DIR` | where default profiles are found (`qos/dcalnet.yaml`, `dds/loopback.yaml`) | this > the source tree's `deploy/` |

Every program checks these before it does anything (a bad value is bad input, exit code 2), and says
so when a file overrides a variable that is set. Resolved files (a run folder's `experiment.yaml`)
name everything, so the services of a run read exactly what the launcher resolved.
)";

}  // namespace

const std::vector<config::Kind>& config_kinds() {
  static const std::vector<config::Kind> kinds = [] {
    std::vector<config::Kind> k;
    k.push_back(scenario::kind());
    k.push_back(experiment_kind());
    k.push_back(linkemu::kind());
    k.push_back(study::kind());
    k.push_back(hosts::kind());
#if DCALNET_HAVE_DDS_KINDS
    k.push_back(dds::qos_kind());
    k.push_back(dds::transport_kind());
#endif
    return k;
  }();
  return kinds;
}

std::string config_reference() { return config::reference_document(config_kinds(), kPreamble); }

}  // namespace dcalnet::cli
