// Speed of trajectory evaluation: ATE and RPE on a 20,000-pose trajectory (the target: well under 1 s).
// Run: build/bin/bench_eval
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "eval/ate.hpp"
#include "eval/rpe.hpp"
#include "io/association.hpp"

using namespace ilslam;

namespace {

// A 100 Hz ground truth and an estimate on a jittered 30 Hz-like clock with noise: the shape of real data.
std::pair<Trajectory, Trajectory> makePair(int n) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.01);
  Trajectory gt, est;
  for (int k = 0; k < n; ++k) {
    const double t = 1000.0 + k * 0.01, a = 0.002 * k;
    StampedPose p;
    p.timestamp = t;
    p.translation = {std::cos(a), std::sin(a), 0.2 * std::sin(5 * a)};
    p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
    gt.push_back(p);
    p.timestamp = t + 0.001 * (k % 3);
    p.translation += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    est.push_back(p);
  }
  return {gt, est};
}

void BM_Ate(benchmark::State& state) {
  auto [gt, est] = makePair(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(computeAte(gt, est).stats.rmse);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Ate)->Arg(20000)->Unit(benchmark::kMillisecond);

void BM_Rpe(benchmark::State& state) {
  auto [gt, est] = makePair(static_cast<int>(state.range(0)));
  RpeOptions opt;
  opt.max_pairs = 0;  // every pair: the worst case
  for (auto _ : state) benchmark::DoNotOptimize(computeRpe(gt, est, opt).translation.rmse);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Rpe)->Arg(20000)->Unit(benchmark::kMillisecond);

void BM_Associate(benchmark::State& state) {
  auto [gt, est] = makePair(static_cast<int>(state.range(0)));
  std::vector<double> a, b;
  for (const auto& p : gt) a.push_back(p.timestamp);
  for (const auto& p : est) b.push_back(p.timestamp);
  for (auto _ : state) benchmark::DoNotOptimize(associateStamps(a, b).size());
}
BENCHMARK(BM_Associate)->Arg(20000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
