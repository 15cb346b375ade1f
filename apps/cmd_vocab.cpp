// `ilslam vocab train|info`: train a bag-of-words vocabulary on images with the system's own ORB extractor, and
// describe a vocabulary file.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "feature/orb_extractor.hpp"
#include "loop/vocabulary.hpp"
#include "progress.hpp"

namespace ilslam::cli {
namespace fs = std::filesystem;
namespace {

struct TrainOptions {
  std::vector<fs::path> image_dirs;
  fs::path out;
  VocabularyTrainingSettings training;
  std::size_t max_images = 0;
  int features = 1000;
};

bool isImageFile(const fs::path& p) {
  static const std::set<std::string> kExtensions = {".png", ".jpg", ".jpeg", ".ppm", ".pgm", ".bmp", ".tif", ".tiff"};
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return kExtensions.count(ext) > 0;
}

// The images of a folder, sorted by name; of a TUM-layout sequence only its rgb/ images (depth/ and masks/ are not
// photographs).
std::vector<fs::path> imagesIn(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir.string() + ": not a folder");
  const fs::path rgb = dir / "rgb";
  const fs::path source = fs::is_directory(rgb, ec) ? rgb : dir;
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(source))
    if (e.is_regular_file() && isImageFile(e.path())) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  if (out.empty()) throw std::runtime_error(source.string() + ": no images (.png, .jpg, ...)");
  return out;
}

// At most `max` images spread evenly over the list (0: all), so that a long sequence is sampled end to end.
std::vector<fs::path> evenSample(const std::vector<fs::path>& all, std::size_t max) {
  if (max == 0 || all.size() <= max) return all;
  std::vector<fs::path> out;
  for (std::size_t k = 0; k < max; ++k) out.push_back(all[k * all.size() / max]);
  return out;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void train(const TrainOptions& o) {
  std::vector<fs::path> images;
  for (const auto& dir : o.image_dirs) {
    const auto found = imagesIn(dir);
    images.insert(images.end(), found.begin(), found.end());
  }
  images = evenSample(images, o.max_images);
  OrbSettings orb;
  orb.features = o.features;
  const OrbExtractor extractor(orb);
  std::vector<cv::Mat> descriptors;
  std::size_t total = 0;
  ProgressBar bar("features");
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < images.size(); ++i) {
    const cv::Mat gray = cv::imread(images[i].string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty()) throw std::runtime_error(images[i].string() + ": cannot read the image");
    std::vector<cv::KeyPoint> keys;
    cv::Mat d;
    extractor.extract(gray, keys, d);
    total += static_cast<std::size_t>(d.rows);
    descriptors.push_back(d);
    bar.update(i + 1, images.size());
  }
  bar.finish();
  spdlog::info("{} descriptors from {} images in {:.1f} s; clustering (k = {}, L = {})", total, images.size(),
               secondsSince(t0), o.training.branching, o.training.levels);
  const auto t1 = std::chrono::steady_clock::now();
  const Vocabulary v = Vocabulary::train(descriptors, o.training);
  const double train_s = secondsSince(t1);
  v.save(o.out);
  const auto info = v.info();
  std::printf("%s: k %d, L %d, %zu words (%zu nodes) from %zu descriptors of %zu images; trained in %.1f s, %.2f MB\n",
              o.out.c_str(), info.branching, info.levels, info.words, info.nodes, total, images.size(), train_s,
              fs::file_size(o.out) / 1e6);
}

void info(const fs::path& file) {
  // CPU time too: on a busy machine the wall time mostly measures the other processes.
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  const Vocabulary v = Vocabulary::load(file);
  const double load_ms = 1000 * secondsSince(t0), cpu_ms = 1000.0 * (std::clock() - c0) / CLOCKS_PER_SEC;
  const auto i = v.info();
  std::printf(
      "file: %s (%.2f MB)\nbranching k: %d\nlevels L: %d\nwords: %zu\nnodes: %zu\n"
      "trained on: %llu descriptors of %llu images\nload time: %.1f ms (CPU %.1f ms)\n",
      file.c_str(), fs::file_size(file) / 1e6, i.branching, i.levels, i.words, i.nodes,
      static_cast<unsigned long long>(i.training_descriptors), static_cast<unsigned long long>(i.training_images),
      load_ms, cpu_ms);
}

}  // namespace

void addVocabCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("vocab", "Bag-of-words vocabulary: train one on images, or describe a file");
  cmd->require_subcommand(1);
  auto o = std::make_shared<TrainOptions>();
  auto* tr = cmd->add_subcommand("train", "Train a vocabulary with the system's ORB extractor (deterministic)");
  tr->add_option("--images", o->image_dirs, "folders of images, or TUM-layout sequences (their rgb/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  tr->add_option("--out", o->out, "vocabulary file to write")->required();
  tr->add_option("--k", o->training.branching, "branching factor")->capture_default_str()->check(CLI::Range(2, 64));
  tr->add_option("--levels", o->training.levels, "depth of the tree")->capture_default_str()->check(CLI::Range(1, 12));
  tr->add_option("--max-images", o->max_images, "use at most this many images, spread evenly (0: all)")
      ->capture_default_str();
  tr->add_option("--features", o->features, "ORB features per image")
      ->capture_default_str()
      ->check(CLI::Range(100, 100000));
  tr->add_option("--seed", o->training.seed, "seed of the k-means++ seeding")->capture_default_str();
  tr->callback([o] { train(*o); });

  auto file = std::make_shared<fs::path>();
  auto* in = cmd->add_subcommand("info", "Branching, levels, words and load time of a vocabulary file");
  in->add_option("file", *file, "vocabulary file")->required()->check(CLI::ExistingFile);
  in->callback([file] { info(*file); });
}

}  // namespace ilslam::cli
