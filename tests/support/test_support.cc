#include "test_support.h"

#include <cstdlib>
#include <fstream>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

namespace mavis::testing {

std::filesystem::path SharedDataDir() {
  if (const char* env = std::getenv("MAVIS_SHARED_DATA")) return env;
  return std::filesystem::path("..") / "shared" / "data";
}

namespace {

// The folders TestTempDir made, removed when the process ends (MAVIS_KEEP_TEST_DIRS=1 keeps
// them to look at): unique names would otherwise pile up run after run.
class TempDirs {
 public:
  ~TempDirs() {
    const char* keep = std::getenv("MAVIS_KEEP_TEST_DIRS");
    if (keep != nullptr && std::string(keep) == "1") return;
    for (const auto& dir : dirs_) {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  }
  void Add(const std::filesystem::path& dir) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& d : dirs_) {
      if (d == dir) return;
    }
    dirs_.push_back(dir);
  }

 private:
  std::mutex mutex_;
  std::vector<std::filesystem::path> dirs_;
};

TempDirs& MadeDirs() {
  static TempDirs dirs;
  return dirs;
}

}  // namespace

std::filesystem::path TestTempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = "mavis_test";
  if (info != nullptr) name += std::string("_") + info->test_suite_name() + "_" + info->name();
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  // The process id keeps two runs of one test (two checkouts testing at once) apart.
  name += "_" + std::to_string(::getpid());
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::create_directories(dir);
  MadeDirs().Add(dir);
  return dir;
}

std::filesystem::path WriteTestFile(const std::string& name, std::string_view content) {
  const auto path = TestTempDir() / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  return path;
}

Eigen::Vector3d RandomUnitVector(Rng& rng) {
  Eigen::Vector3d v = rng.Gaussian3();
  while (v.norm() < 1e-6) v = rng.Gaussian3();
  return v.normalized();
}

SO3d RandomRotation(Rng& rng) {
  // A normalised Gaussian 4-vector is uniform on S^3, hence a uniform rotation.
  Eigen::Quaterniond q(rng.Gaussian(), rng.Gaussian(), rng.Gaussian(), rng.Gaussian());
  return SO3d(q);
}

SE3d RandomPose(Rng& rng, double translation_range) {
  const Eigen::Vector3d t(rng.Uniform(-translation_range, translation_range),
                          rng.Uniform(-translation_range, translation_range),
                          rng.Uniform(-translation_range, translation_range));
  return {RandomRotation(rng), t};
}

Sim3d RandomSim3(Rng& rng) {
  const SE3d T = RandomPose(rng);
  return {std::exp(rng.Uniform(-1.0, 1.0)), T.rotation(), T.translation()};
}

}  // namespace mavis::testing
