// The folders of mbot_core form layers: common/ (grids, map files, ray traversal, distance
// transforms, random numbers, laser rays) at the bottom, geometry/ (poses, angles, pose input
// checks) on it, and the algorithm folders (slam/, planning/, navigation/, sim/, ...) on both.
// An algorithm folder never reaches into another's; the nodes (other packages) sit on top.
// This test reads every header and source of the library and checks its includes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

// Which folders a file in `folder` may include (besides its own).
std::set<std::string> allowed(const std::string& folder) {
  if (folder == "common") return {};
  if (folder == "geometry") return {"common"};
  return {"common", "geometry"};
}

// Violations in the files under `root` (include/mbot_core or src), whose first path component
// is the folder.
std::string violations(const fs::path& root, int* files_checked) {
  static const std::regex include_re("#include\\s+\"mbot_core/([a-z_0-9]+)/");
  std::ostringstream out;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), root);
    if (rel.begin() == rel.end() || std::next(rel.begin()) == rel.end()) continue;
    const std::string folder = rel.begin()->string();
    std::ifstream in(entry.path());
    std::string line;
    int number = 0;
    ++*files_checked;
    const std::set<std::string> ok = allowed(folder);
    while (std::getline(in, line)) {
      ++number;
      std::smatch m;
      if (!std::regex_search(line, m, include_re)) continue;
      const std::string target = m[1];
      if (target != folder && ok.count(target) == 0) {
        out << rel.string() << ":" << number << ": " << folder << "/ includes " << target << "/\n";
      }
    }
  }
  return out.str();
}

TEST(Layering, NoAlgorithmFolderIncludesAnother) {
#ifndef MBOT_CORE_SOURCE_DIR
  GTEST_SKIP() << "built without MBOT_CORE_SOURCE_DIR (cross build)";
#else
  const fs::path top(MBOT_CORE_SOURCE_DIR);
  int files = 0;
  std::string bad = violations(top / "include" / "mbot_core", &files);
  bad += violations(top / "src", &files);
  EXPECT_GT(files, 50) << "the sources were not found under " << top;
  EXPECT_EQ(bad, "") << "includes across layers:\n" << bad;
#endif
}

TEST(Layering, RuleRefusesACrossInclude) {
  // The rule itself: slam may use common and geometry, never sim or planning.
  EXPECT_EQ(allowed("slam").count("sim"), 0u);
  EXPECT_EQ(allowed("planning").count("slam"), 0u);
  EXPECT_EQ(allowed("common").count("geometry"), 0u);
  EXPECT_EQ(allowed("navigation").count("common"), 1u);
}

}  // namespace
