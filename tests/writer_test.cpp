#include "parser/writer.h"

#include <gtest/gtest.h>

#include <bit>
#include <filesystem>

#include "nodes/compare.h"
#include "nodes/proto.h"
#include "parser/parser.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

// Parses `text`, writes it, parses the result, and expects the same graph.
std::string roundTrip(const std::string& text, const std::string& name = "w.wrl") {
  ParseResult first = parseWorld(text, name);
  EXPECT_TRUE(first.ok()) << first.diagnostics.str();
  const std::string written = writeWorld(*first.scene);
  ParseResult second = parseWorld(written, name);
  EXPECT_TRUE(second.ok()) << second.diagnostics.str() << written;
  auto difference = firstDifference(*first.scene, *second.scene);
  EXPECT_FALSE(difference) << *difference << "\n" << written;
  return written;
}

TEST(WriteWorld, FloatsReadBackBitExactAndStringsAreEscaped) {
  const std::string written = roundTrip(
      "#VRML V2.0 utf8\n"
      "Transform { translation 0.1 -1e-30 3.4028235e38 scale 1.0000001 1 1 }\n"
      "WorldInfo { title \"a \\\"quoted\\\" back\\\\slash\" }\n"
      "TimeSensor { cycleInterval 0.30000000000000004 }\n");
  EXPECT_NE(written.find("translation 0.1 -1e-30 3.4028235e+38"), std::string::npos) << written;
  EXPECT_NE(written.find("title \"a \\\"quoted\\\" back\\\\slash\""), std::string::npos) << written;
  // Defaults (scale's 1s are not all default, so scale stays) are left out.
  EXPECT_EQ(written.find("rotation"), std::string::npos) << written;
  ParseResult r = parseWorld(written, "w.wrl");
  const double interval = r.scene->rootNodes.at(2)->get<double>("cycleInterval");
  EXPECT_EQ(std::bit_cast<uint64_t>(interval), std::bit_cast<uint64_t>(0.30000000000000004));
}

TEST(WriteWorld, SharedNodeIsDefinedOnceAndUsedAfter) {
  const std::string written = roundTrip(
      "#VRML V2.0 utf8\n"
      "Group { children [ DEF S Shape { geometry Box {} } Transform { children USE S } ] }\n");
  EXPECT_NE(written.find("DEF S Shape"), std::string::npos) << written;
  EXPECT_NE(written.find("USE S"), std::string::npos) << written;
  EXPECT_EQ(written.find("DEF S", written.find("DEF S") + 1), std::string::npos) << written;
}

TEST(WriteWorld, ProtoInstancesKeepTheirValuesNotTheirBodies) {
  const std::string written = roundTrip(
      "#VRML V2.0 utf8\n"
      "PROTO Ball [ field SFFloat r 1 field SFNode look NULL ] {\n"
      "  DEF T Transform { children Shape { appearance IS look geometry Sphere { radius IS r } } "
      "}\n"
      "  DEF I PositionInterpolator {}\n"
      "  ROUTE I.value_changed TO T.translation\n"
      "}\n"
      "EXTERNPROTO Far [ exposedField SFFloat r ] \"https://example.com/far.wrl#Far\"\n"
      "DEF B Ball { r 2 }\n"
      "Ball { look Appearance {} }\n");
  EXPECT_NE(written.find("DEF B Ball {\n  r 2\n}"), std::string::npos) << written;
  EXPECT_NE(written.find("radius IS r"), std::string::npos) << written;
  EXPECT_NE(written.find("EXTERNPROTO Far [\n  exposedField SFFloat r\n] [\"https://"),
            std::string::npos)
      << written;
  // The body is written once, in the declaration.
  EXPECT_EQ(written.find("Sphere", written.find("Sphere") + 1), std::string::npos) << written;
}

TEST(WriteWorld, ScriptInterfacesRoutesAndX3dStatements) {
  const std::string written = roundTrip(
      "#X3D V3.3 utf8\n"
      "PROFILE Immersive\nCOMPONENT Scripting:1\nUNIT length km 1000\nMETA \"k\" \"v\"\n"
      "DEF S Script { url \"s.js\" inputOnly SFTime go initializeOnly SFInt32 n 0\n"
      "  inputOutput SFNode self USE S outputOnly SFBool done }\n"
      "DEF T TimeSensor {}\n"
      "ROUTE T.cycleTime TO S.go\n"
      "DEF I Inline { url \"none.x3dv\" }\n"
      "EXPORT S AS Scripted\n",
      "w.x3dv");
  EXPECT_NE(written.find("#X3D V3.3 utf8\nPROFILE Immersive\nCOMPONENT Scripting:1\n"
                         "UNIT length km 1000\nMETA \"k\" \"v\"\n"),
            std::string::npos)
      << written;
  EXPECT_NE(written.find("initializeOnly SFInt32 n 0"), std::string::npos) << written;
  EXPECT_NE(written.find("inputOutput SFNode self USE S"), std::string::npos) << written;
  EXPECT_NE(written.find("ROUTE T.cycleTime TO S.go"), std::string::npos) << written;
  EXPECT_NE(written.find("EXPORT S AS Scripted"), std::string::npos) << written;
}

TEST(CompareGraphs, ReportsTheFirstDifferenceWithItsPath) {
  ParseResult a = parseWorld(
      "#VRML V2.0 utf8\nTransform { children [ Shape { geometry Box { size 1 2 3 } } ] }\n",
      "a.wrl");
  ParseResult b = parseWorld(
      "#VRML V2.0 utf8\nTransform { children [ Shape { geometry Box { size 1 2 4 } } ] }\n",
      "b.wrl");
  EXPECT_EQ(firstDifference(*a.scene, *a.scene), std::nullopt);
  EXPECT_EQ(firstDifference(*a.scene, *b.scene),
            "rootNodes[0](Transform).children[0](Shape).geometry(Box).size: values differ");
  ParseResult shared =
      parseWorld("#VRML V2.0 utf8\nGroup { children [ DEF B Shape {} USE B ] }\n", "s.wrl");
  ParseResult copied = parseWorld(
      "#VRML V2.0 utf8\nGroup { children [ DEF B Shape {} DEF B Shape {} ] }\n", "c.wrl");
  EXPECT_EQ(firstDifference(*shared.scene, *copied.scene),
            "rootNodes[0](Group).children[1]: the node is shared differently (USE of another "
            "node)");
}

// The release build round-trips every corpus world (about 2 s). The Debug ASan/UBSan build
// is some 25 times slower (45 s for the whole corpus on 2 shared cores), so there every 4th
// world is taken, which still covers each folder of the corpus.
#if defined(__SANITIZE_ADDRESS__)
constexpr size_t corpusStride = 4;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr size_t corpusStride = 4;
#else
constexpr size_t corpusStride = 1;
#endif
#else
constexpr size_t corpusStride = 1;
#endif

TEST(WriteWorld, EveryCorpusWorldRoundTrips) {
  const fs::path worlds = fs::path(VOLSCENE_CORPUS_DIR) / "worlds";
  if (!fs::is_directory(worlds)) GTEST_SKIP() << "no corpus at " << worlds;
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(worlds)) {
    const std::string ext = entry.path().extension().string();
    if (entry.is_regular_file() &&
        (ext == ".wrl" || ext == ".x3dv" || ext == ".wrz" || ext == ".x3dvz" || ext == ".gz"))
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  size_t checked = 0;
  for (size_t i = 0; i < files.size(); i += corpusStride) {
    const std::string path = files[i].string();
    ParseResult first = loadWorld(path);
    if (!first.ok()) continue;  // the erroring set is checked by CorpusWorlds
    const std::string written = writeWorld(*first.scene);
    ParseResult second = parseWorld(written, path);
    ASSERT_TRUE(second.ok()) << path << "\n" << second.diagnostics.str();
    auto difference = firstDifference(*first.scene, *second.scene);
    ASSERT_FALSE(difference) << path << ": " << *difference;
    ++checked;
  }
  std::cout << checked << " corpus worlds round-tripped\n";
  EXPECT_GT(checked, files.size() / corpusStride / 2);
}

}  // namespace
}  // namespace volscene
