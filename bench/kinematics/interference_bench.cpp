// The per-frame interference check (kinematics/interference.hpp) on the seed arm: 4 link capsules against
// 1, 4 and 16 obstacles (half boxes, half cylinders, around the arm), over 64 Halton configurations; and
// the two segment distances alone. No reference library in this install offers capsule-box/cylinder
// distance (FCL is not packaged here, libccd has no headers, MuJoCo 2.2 has no geom-distance call): the
// numbers stand against the 2.5 ms frame budget. pairs_per_call counts exact distance evaluations.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_numerical.hpp"
#include "kinematics/interference.hpp"
#include "kinematics/model_toml.hpp"
#include "kinematics/shape_distance.hpp"

namespace {

using namespace arkin;
using namespace arkin::kinematics;

void check_interference_seed_arm(benchmark::State& state) {
  const BuiltModel built = load_model("models/seed_arm.toml");
  if (!built.model) {
    state.SkipWithError("run from the repository root: models/seed_arm.toml not found");
    return;
  }
  const RobotModel& m = *built.model;
  std::vector<ObstacleGeometry> obstacles;
  for (int i = 0; i < state.range(0); ++i) {
    const double a = 0.4 * i;
    obstacles.push_back(i % 2 ? ObstacleGeometry{ObstacleKind::kBox,
                                                 Pose3::translation({0.4 * std::cos(a), 0.4 * std::sin(a), 0.2}),
                                                 {0.1, 0.2, 0.3}}
                              : ObstacleGeometry{ObstacleKind::kCylinder,
                                                 Pose3::translation({0.3 * std::cos(a), 0.3 * std::sin(a), 0.4}),
                                                 {0.05, 0.05, 0.2}});
  }
  const InterferenceModel interference = *make_interference_model(m, obstacles).model;
  std::vector<KinData> poses(64);
  for (int k = 0; k < 64; ++k) (void)forward_kinematics(m, poses[static_cast<std::size_t>(k)], restart_point(m, k + 1));
  InterferenceResult result;
  std::size_t k = 0;
  double pairs = 0;
  for (auto _ : state) {
    (void)check_interference(interference, poses[k++ & 63], result);
    pairs += result.pairs_tested;
    benchmark::DoNotOptimize(result);
  }
  state.counters["pairs_per_call"] = pairs / static_cast<double>(state.iterations());
}
BENCHMARK(check_interference_seed_arm)->Arg(1)->Arg(4)->Arg(16);

void segment_box(benchmark::State& state) {
  Eigen::Vector3d a(0.3, 0.2, 0.9), b(-0.4, 0.6, 0.1);
  const Eigen::Vector3d half(0.1, 0.2, 0.15);
  for (auto _ : state) {
    a.x() += 1e-9;
    benchmark::DoNotOptimize(segment_box_distance(a, b, half));
  }
}
BENCHMARK(segment_box);

void segment_cylinder(benchmark::State& state) {
  Eigen::Vector3d a(0.3, 0.2, 0.9), b(-0.4, 0.6, 0.1);
  for (auto _ : state) {
    a.x() += 1e-9;
    benchmark::DoNotOptimize(segment_cylinder_distance(a, b, 0.1, 0.15));
  }
}
BENCHMARK(segment_cylinder);

}  // namespace

BENCHMARK_MAIN();
