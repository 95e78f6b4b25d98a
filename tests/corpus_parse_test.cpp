#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "parser/parser.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

const fs::path worlds = fs::path(VOLSCENE_CORPUS_DIR) / "worlds";

std::vector<fs::path> filesUnder(const fs::path& dir, bool (*wanted)(const fs::path&)) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file() && wanted(entry.path())) out.push_back(entry.path());
  std::sort(out.begin(), out.end());
  return out;
}

bool isWorldFile(const fs::path& p) {
  const std::string ext = p.extension().string();
  return ext == ".wrl" || ext == ".x3dv" || ext == ".wrz" || ext == ".x3dvz" || ext == ".gz" ||
         ext == ".x3d" || ext == ".x3dz";
}

// The openvrml test worlds: tests/<encoding>/<good|bad>/*.
std::vector<fs::path> openvrmlFiles(std::string_view kind) {
  std::vector<fs::path> out;
  for (const char* encoding : {"vrml97", "x3dv"})
    for (const fs::path& p : filesUnder(worlds / "openvrml/tests" / encoding / kind,
                                        [](const fs::path&) { return true; }))
      out.push_back(p);
  return out;
}

TEST(CorpusOpenvrml, GoodFilesParseWithoutErrors) {
  auto files = openvrmlFiles("good");
  if (files.empty()) GTEST_SKIP() << "no corpus at " << worlds;
  for (const fs::path& file : files) {
    ParseResult r = loadWorld(file.string());
    EXPECT_TRUE(r.ok()) << r.diagnostics.str();
  }
}

TEST(CorpusOpenvrml, BadFilesAreRejectedWithALocatedError) {
  auto files = openvrmlFiles("bad");
  if (files.empty()) GTEST_SKIP() << "no corpus at " << worlds;
  // openvrml rejects unknown node types (unrecognized-node.wrl), which SPEC §1 makes a
  // warning by default; the strict option gives openvrml's reading.
  ParseOptions strict;
  strict.unknownNodesAreErrors = true;
  for (const fs::path& file : files) {
    ParseResult r = loadWorld(file.string(), strict);
    ASSERT_TRUE(r.diagnostics.hasErrors()) << file;
    for (const Diagnostic& d : r.diagnostics.all())
      if (d.severity == Severity::error) {
        EXPECT_GT(d.location.line, 0u) << d.str();
      }
  }
}

// tests/corpus_expectations.txt lists the corpus files that yield errors, one per line as
// `path-under-worlds | reason`; '#' starts a comment line.
std::set<std::string> expectedErrorFiles() {
  std::ifstream in(fs::path(VOLSCENE_SOURCE_DIR) / "tests/corpus_expectations.txt");
  std::set<std::string> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::string path = line.substr(0, line.find(" |"));
    out.insert(path);
  }
  return out;
}

TEST(CorpusWorlds, EveryWorldParsesAndTheErroringSetIsAsExpected) {
  auto files = filesUnder(worlds, isWorldFile);
  if (files.empty()) GTEST_SKIP() << "no corpus at " << worlds;
  std::set<std::string> erroring;
  size_t warnings = 0;
  size_t nodes = 0;
  for (const fs::path& file : files) {
    ParseResult r = loadWorld(file.string());
    ASSERT_TRUE(r.scene);
    warnings += r.diagnostics.warningCount();
    nodes += r.scene->nodeCount();
    if (r.diagnostics.hasErrors()) erroring.insert(fs::relative(file, worlds).generic_string());
  }
  std::cout << files.size() << " worlds, " << erroring.size() << " with errors, " << warnings
            << " warnings, " << nodes << " nodes\n";
  const std::set<std::string> expected = expectedErrorFiles();
  for (const std::string& f : erroring) EXPECT_TRUE(expected.count(f)) << "now has errors: " << f;
  for (const std::string& f : expected)
    EXPECT_TRUE(erroring.count(f)) << "no longer has errors: " << f;
}

}  // namespace
}  // namespace volscene
