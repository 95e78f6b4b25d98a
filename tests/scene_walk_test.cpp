#include <gtest/gtest.h>

#include "parser/parser.h"
#include "runtime/scene_walk.h"

namespace volscene {
namespace {

TEST(SceneWalk, FindsVolumeUrlsEverywhereOnce) {
  ParseResult parsed = parseWorld(R"(#VRML V2.0 utf8
PROTO Scan [ field MFString file "" ] { Shape { geometry Volume { url IS file } } }
DEF A Shape { geometry Volume { url [ "a.nrrd" "http://example.org/a.nrrd" ] } }
Switch { whichChoice -1 choice [ USE A Scan { file "b.nii.gz" } ] })",
                                  "/data/worlds/w.wrl");
  ASSERT_TRUE(parsed.ok()) << parsed.diagnostics.str();
  auto refs = volumeReferences(*parsed.scene);
  ASSERT_EQ(refs.size(), 3u);  // USE A is not counted twice; the PROTO body's copy is found
  EXPECT_EQ(refs[0].path, "/data/worlds/a.nrrd");
  EXPECT_EQ(refs[1].path, "");  // not a local file
  EXPECT_EQ(refs[2].url, "b.nii.gz");
  EXPECT_EQ(refs[2].path, "/data/worlds/b.nii.gz");
}

}  // namespace
}  // namespace volscene
