// ns per 1 kHz control step for each law, and per 1 ms plant advance (10 RK4 substeps).
// DCAL's step gets its table row "in hand" (already received): the comparison is the paper's
// efficiency claim — a look-up plus multiply-adds versus evaluating W's nonlinear terms online.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <vector>

#include <filesystem>

#include "control/control_law.hpp"
#include "experiment/experiment.hpp"
#include "loop/lockstep_sim.hpp"
#include "scenario/scenario.hpp"
#include "sim/runner.hpp"
#include "model/scara_model.hpp"
#include "plant/plant.hpp"
#include "trajectory/trajectory.hpp"

namespace {

using namespace dcalnet;

struct Fixture {
  std::shared_ptr<model::ScaraModel> arm = std::make_shared<model::ScaraModel>(model::ScaraParams{});
  trajectory::DcalTable table;
  std::vector<Measurement> meas;
  control::Gains gains;

  Fixture() {
    gains.K_diag.resize(3);
    gains.K_diag << 5.0, 1.0, 1.0;
    const auto traj = trajectory::make_trajectory(trajectory::TrajectorySpec{}, 2);
    table = trajectory::build_dcal_table(*traj, *arm, 1e-3, 4.0, 1);  // one move–dwell period
    // Measurements near the desired path (small errors), so every branch is the realistic one.
    for (const TableRow& r : table.rows) {
      Measurement m;
      m.t = r.t;
      m.xp = r.xd.array() + 0.01 * std::sin(7.0 * r.t);
      m.xv = r.vd.array() + 0.05 * std::cos(5.0 * r.t);
      meas.push_back(m);
    }
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_ControlStep(benchmark::State& state, control::LawKind kind) {
  const Fixture& f = fixture();
  auto law = control::make_law(kind, f.arm, f.gains);
  law->reset(f.meas[0], f.table.rows[0], ParamVec::Zero(3));
  Vec tau;
  std::size_t k = 0;
  const std::size_t n = f.table.rows.size();
  for (auto _ : state) {
    law->step(f.meas[k], f.table.rows[k], 1e-3, tau);
    benchmark::DoNotOptimize(tau.data());
    benchmark::ClobberMemory();
    if (++k == n) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_ControlStep, ecal, control::LawKind::ECAL);
BENCHMARK_CAPTURE(BM_ControlStep, dcal, control::LawKind::DCAL);
BENCHMARK_CAPTURE(BM_ControlStep, eccl, control::LawKind::ECCL);
BENCHMARK_CAPTURE(BM_ControlStep, dccl, control::LawKind::DCCL);

/// W(x_p, x_v, x̂_v, u) alone: the online work DCAL avoids.
void BM_Regressor(benchmark::State& state) {
  const Fixture& f = fixture();
  Regressor W;
  std::size_t k = 0;
  const std::size_t n = f.table.rows.size();
  for (auto _ : state) {
    const TableRow& r = f.table.rows[k];
    f.arm->regressor(f.meas[k].xp, f.meas[k].xv, r.vd, r.ad, W);
    benchmark::DoNotOptimize(W.data());
    benchmark::ClobberMemory();
    if (++k == n) k = 0;
  }
}
BENCHMARK(BM_Regressor);

/// One 1 ms plant advance = 10 RK4 substeps of 0.1 ms, with the paper's stick-slip friction,
/// payload ramp and input disturbance.
void BM_PlantAdvance1ms(benchmark::State& state) {
  const Fixture& f = fixture();
  plant::PlantConfig cfg;
  cfg.q0 = Vec::Zero(2);
  cfg.qd0 = Vec::Zero(2);
  cfg.disturbances.d_q = {5.0, 2.0, 0.0};
  plant::Plant p(f.arm, cfg);
  Vec tau(2);
  long k = 0;
  for (auto _ : state) {
    const double t = 1e-3 * static_cast<double>(k++);
    tau << 20.0 * std::sin(2.0 * t), 5.0 * std::cos(3.0 * t);  // keeps both joints moving
    p.advance(tau, 1e-3);
    benchmark::DoNotOptimize(p.q().data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlantAdvance1ms);

/// A whole 20 s case ii run in process, recorder in memory: the canonical loop (sim::run, what
/// `dcalnet sim` runs) and the experiment's lockstep semantics (loop::run_lockstep, what every
/// study point runs). Real-time factor = 20 s / CPU time per run.
void BM_Case2InProcess(benchmark::State& state, bool lockstep, control::LawKind law) {
  const auto s = scenario::load_scenario(std::filesystem::path(DCALNET_SCENARIOS_DIR) / "case2.yaml");
  experiment::Experiment e;
  if (lockstep) {
    e = experiment::parse_experiment("scenario: " + (std::filesystem::path(DCALNET_SCENARIOS_DIR) / "case2.yaml").string() +
                                         "\nlaw: " + std::string(control::to_string(law)) + "\n",
                                     std::filesystem::path(DCALNET_SCENARIOS_DIR) / "bench.yaml");
  }
  for (auto _ : state) {
    if (lockstep) {
      auto r = loop::run_lockstep(e);
      benchmark::DoNotOptimize(r.steps_done);
    } else {
      auto r = sim::run(s, law);
      benchmark::DoNotOptimize(r.steps_done);
    }
  }
  state.counters["realtime_factor"] =
      benchmark::Counter(s.duration, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_CAPTURE(BM_Case2InProcess, sim_dcal, false, control::LawKind::DCAL)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_CAPTURE(BM_Case2InProcess, sim_ecal, false, control::LawKind::ECAL)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_CAPTURE(BM_Case2InProcess, lockstep_dcal, true, control::LawKind::DCAL)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_CAPTURE(BM_Case2InProcess, lockstep_ecal, true, control::LawKind::ECAL)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
