// Cost of each stage of rendering one synthetic RGB-D frame pair (office scene, two walkers, 640x480).
// Run: build/bin/bench_sim. The end-to-end rate is what `ilslam sim` prints (frame pairs per second).
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>

#include "sim/actors.hpp"
#include "sim/camera_motion.hpp"
#include "sim/renderer.hpp"
#include "sim/scene.hpp"
#include "sim/sensor.hpp"

using namespace ilslam;
using namespace ilslam::sim;

namespace {

struct Fixture {
  Scene scene = makeScene("office", 1);
  PinholeCamera cam = tumCameraPreset("fr3");
  std::vector<std::unique_ptr<Actor>> actors;
  std::unique_ptr<CameraMotion> motion;
  Fixture() {
    ActorOptions o;
    o.kind = "articulated";
    actors = makeActors(scene, o, 0, 30, 1, {}, nullptr);
    motion = makeCameraMotion("xyz", scene.camera_position, scene.look_at, {}, 1);
  }
  std::vector<Quad> quads(double t) const {
    auto q = scene.quads;
    for (const auto& a : actors) a->emit(t, scene.camera_position, q);
    return q;
  }
};

const Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_RenderShaded(benchmark::State& state) {
  const auto& f = fixture();
  const auto q = f.quads(3.0);
  for (auto _ : state) benchmark::DoNotOptimize(render(q, f.scene.lights, f.scene.ambient, f.motion->pose(3.0), f.cam));
}
BENCHMARK(BM_RenderShaded)->Unit(benchmark::kMillisecond);

void BM_RenderDepthOnly(benchmark::State& state) {
  const auto& f = fixture();
  const auto q = f.quads(3.0);
  RenderOptions ro;
  ro.shade = false;
  for (auto _ : state)
    benchmark::DoNotOptimize(render(q, f.scene.lights, f.scene.ambient, f.motion->pose(3.0), f.cam, ro));
}
BENCHMARK(BM_RenderDepthOnly)->Unit(benchmark::kMillisecond);

void BM_RgbSensor(benchmark::State& state) {
  const auto& f = fixture();
  const auto r = render(f.quads(3.0), f.scene.lights, f.scene.ambient, f.motion->pose(3.0), f.cam);
  for (auto _ : state)
    benchmark::DoNotOptimize(rgbSensor(r.colour, r.depth, f.cam, f.motion->pose(3.0), f.motion->pose(2.994),
                                       f.motion->pose(3.006), 3.0, {}, 7));
}
BENCHMARK(BM_RgbSensor)->Unit(benchmark::kMillisecond);

void BM_DepthSensor(benchmark::State& state) {
  const auto& f = fixture();
  const auto r = render(f.quads(3.0), f.scene.lights, f.scene.ambient, f.motion->pose(3.0), f.cam);
  for (auto _ : state) benchmark::DoNotOptimize(depthSensor(r.depth, {}, 5000.0, 7));
}
BENCHMARK(BM_DepthSensor)->Unit(benchmark::kMillisecond);

void BM_PngEncode(benchmark::State& state) {
  const auto& f = fixture();
  const auto r = render(f.quads(3.0), f.scene.lights, f.scene.ambient, f.motion->pose(3.0), f.cam);
  cv::Mat rgb;
  r.colour.convertTo(rgb, CV_8UC3, 255);
  const cv::Mat depth = depthSensor(r.depth, {}, 5000.0, 7);
  std::vector<uchar> buf;
  for (auto _ : state) {
    cv::imencode(".png", rgb, buf, {cv::IMWRITE_PNG_COMPRESSION, 1});
    cv::imencode(".png", depth, buf, {cv::IMWRITE_PNG_COMPRESSION, 1});
    benchmark::DoNotOptimize(buf.data());
  }
}
BENCHMARK(BM_PngEncode)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
