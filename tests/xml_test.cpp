// The X3D XML encoding: reading (parser/xml_reader.cpp) and writing (writeWorldXml).
#include <gtest/gtest.h>
#include <zlib.h>

#include <chrono>
#include <fstream>

#include "nodes/compare.h"
#include "nodes/proto.h"
#include "parser/parser.h"
#include "parser/writer.h"
#include "render/world.h"
#include "tests/test_dir.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

std::string document(std::string_view scene, std::string_view version = "3.3",
                     std::string_view head = "") {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<X3D profile='Immersive' version='" +
         std::string(version) + "'>\n<head>" + std::string(head) + "</head>\n<Scene>\n" +
         std::string(scene) + "\n</Scene>\n</X3D>\n";
}

ParseResult parseXml(std::string_view scene, std::string_view version = "3.3") {
  return parseWorld(document(scene, version), "test.x3d");
}

std::string errors(const ParseResult& r) {
  std::string out;
  for (const Diagnostic& d : r.diagnostics.all())
    if (d.severity == Severity::error) out += d.str() + "\n";
  return out;
}

TEST(XmlRead, NodesFieldsDefUseAndContainerFields) {
  ParseResult r = parseXml(
      "<Transform DEF='T' translation='1 -2.5 3e1' rotation='0 1 0 .5'>\n"
      "  <Shape>\n"
      "    <Appearance><Material diffuseColor='1 0 0' transparency='0.25'/></Appearance>\n"
      "    <IndexedFaceSet coordIndex='0 1 2 -1' solid='false'>\n"
      "      <Coordinate point='0 0 0, 1 0 0, 0 1 0'/>\n"
      "    </IndexedFaceSet>\n"
      "  </Shape>\n"
      "  <Transform USE='T' containerField='children'/>\n"
      "</Transform>\n"
      "<Shape><Box size='1 2 3'/></Shape>\n"
      "<Switch whichChoice='0'><Group containerField='choice'/></Switch>");
  EXPECT_EQ(errors(r),
            "test.x3d:12:3: error: USE \"T\" inside its own DEF would make the scene graph a "
            "cycle\n");
  ASSERT_EQ(r.scene->rootNodes.size(), 3u);
  EXPECT_EQ(r.scene->header.encoding, WorldHeader::Encoding::x3d);
  EXPECT_EQ(r.scene->header.version, "3.3");
  EXPECT_EQ(r.scene->header.profile, "Immersive");
  Node* t = r.scene->rootNodes[0];
  EXPECT_EQ(t->name(), "T");
  EXPECT_EQ(t->get<glm::vec3>("translation"), glm::vec3(1.0f, -2.5f, 30.0f));
  EXPECT_EQ(t->get<Rotation>("rotation"), (Rotation{{0.0f, 1.0f, 0.0f}, 0.5f}));
  const auto& children = t->get<std::vector<Node*>>("children");
  ASSERT_EQ(children.size(), 1u) << "a USE inside its own DEF is refused";
  Node* shape = children[0];
  Node* material = shape->get<Node*>("appearance")->get<Node*>("material");
  EXPECT_EQ(material->get<glm::vec3>("diffuseColor"), glm::vec3(1.0f, 0.0f, 0.0f));
  EXPECT_FLOAT_EQ(material->get<float>("transparency"), 0.25f);
  Node* faces = shape->get<Node*>("geometry");
  EXPECT_EQ(faces->get<std::vector<int32_t>>("coordIndex"), (std::vector<int32_t>{0, 1, 2, -1}));
  EXPECT_FALSE(faces->get<bool>("solid"));
  EXPECT_EQ(faces->get<Node*>("coord")->get<std::vector<glm::vec3>>("point").size(), 3u);
  EXPECT_EQ(r.scene->rootNodes[1]->get<Node*>("geometry")->get<glm::vec3>("size"),
            glm::vec3(1.0f, 2.0f, 3.0f));
  EXPECT_EQ(r.scene->rootNodes[2]->get<std::vector<Node*>>("choice").size(), 1u);
  EXPECT_EQ(errors(parseXml("<Group><Transform DEF='A'/><Transform USE='A'/></Group>")), "");
}

TEST(XmlRead, ContainerFieldDefaultsFollowTheNodeKindAndTheParent) {
  // ImageTexture's default is "texture"; a VolumeData has no such field, only voxels.
  ParseResult r = parseXml(
      "<VolumeData dimensions='1 1 1'><ImageTexture3D url='\"v.nrrd\"'/>"
      "<OpacityMapVolumeStyle/></VolumeData>");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  Node* volume = r.scene->rootNodes.at(0);
  ASSERT_NE(volume->get<Node*>("voxels"), nullptr);
  EXPECT_EQ(volume->get<Node*>("voxels")->type().name, "ImageTexture3D");
  ASSERT_NE(volume->get<Node*>("renderStyle"), nullptr);
  // A named containerField the parent lacks, and a node where the field takes another kind.
  ParseResult bad = parseXml(
      "<Shape>\n<Box containerField='shape'/>\n</Shape>\n"
      "<Shape>\n  <Material containerField='geometry'/>\n</Shape>");
  EXPECT_EQ(errors(bad),
            "test.x3d:6:22: error: Shape: no field \"shape\" to hold the Box node\n"
            "test.x3d:9:3: error: Shape.geometry: expected a geometry node, got \"Material\"\n");
}

TEST(XmlRead, StringAttributesAndXmlEscapes) {
  ParseResult r = parseXml(
      "<WorldInfo title='a &quot;quoted&quot; &amp; &lt;escaped&gt; title' "
      "info='\"one\" \"two \\&quot;2\\&quot;\" \"back\\\\slash\"'/>\n"
      "<Anchor url='plain.wrl' parameter=\"'single' \"/>\n"
      "<Inline url='\"a.x3d\" \"b.x3d\"' load='false'/>");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  Node* info = r.scene->rootNodes.at(0);
  EXPECT_EQ(info->get<std::string>("title"), "a \"quoted\" & <escaped> title");
  EXPECT_EQ(info->get<std::vector<std::string>>("info"),
            (std::vector<std::string>{"one", "two \"2\"", "back\\slash"}));
  EXPECT_EQ(r.scene->rootNodes.at(1)->get<std::vector<std::string>>("url"),
            std::vector<std::string>{"plain.wrl"});
  EXPECT_EQ(r.scene->rootNodes.at(2)->get<std::vector<std::string>>("url"),
            (std::vector<std::string>{"a.x3d", "b.x3d"}));
}

TEST(XmlRead, HeadComponentsUnitsAndMeta) {
  ParseResult r = parseWorld(document("<Group/>", "3.2",
                                      "<component name='Grouping' level='2'/>"
                                      "<unit category='length' name='cm' conversionFactor='0.01'/>"
                                      "<meta name='title' content='The &amp; world'/>"),
                             "test.x3d");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  const WorldHeader& h = r.scene->header;
  EXPECT_EQ(h.version, "3.2");
  ASSERT_EQ(h.components.size(), 1u);
  EXPECT_EQ(h.components[0], (std::pair<std::string, int>{"Grouping", 2}));
  ASSERT_EQ(h.units.size(), 1u);
  EXPECT_EQ(h.units[0].name, "cm");
  EXPECT_DOUBLE_EQ(h.units[0].conversionFactor, 0.01);
  ASSERT_EQ(h.meta.size(), 1u);
  EXPECT_EQ(h.meta[0].second, "The & world");
  ParseResult high =
      parseWorld(document("", "3.3", "<component name='Grouping' level='9'/>"), "test.x3d");
  EXPECT_EQ(errors(high),
            "test.x3d:3:41: error: COMPONENT Grouping: level 9 is above the highest, 3\n");
}

TEST(XmlRead, ProtoDeclareInstanceFieldValueAndIs) {
  ParseResult r = parseXml(
      "<ProtoDeclare name='Ball'>\n"
      "  <ProtoInterface>\n"
      "    <field name='r' type='SFFloat' accessType='initializeOnly' value='1'/>\n"
      "    <field name='look' type='SFNode' accessType='inputOutput'>\n"
      "      <Appearance><Material diffuseColor='0 0 1'/></Appearance>\n"
      "    </field>\n"
      "    <field name='moveTo' type='SFVec3f' accessType='inputOnly'/>\n"
      "  </ProtoInterface>\n"
      "  <ProtoBody>\n"
      "    <Transform DEF='T'>\n"
      "      <IS><connect nodeField='translation' protoField='moveTo'/></IS>\n"
      "      <Shape>\n"
      "        <IS><connect nodeField='appearance' protoField='look'/></IS>\n"
      "        <Sphere><IS><connect nodeField='radius' protoField='r'/></IS></Sphere>\n"
      "      </Shape>\n"
      "    </Transform>\n"
      "  </ProtoBody>\n"
      "</ProtoDeclare>\n"
      "<ProtoInstance name='Ball' DEF='B'>\n"
      "  <fieldValue name='r' value='2.5'/>\n"
      "</ProtoInstance>\n"
      "<ProtoInstance name='Ball'>\n"
      "  <fieldValue name='look'><Appearance/></fieldValue>\n"
      "</ProtoInstance>\n"
      "<PositionInterpolator DEF='I' key='0 1' keyValue='0 0 0, 1 1 1'/>\n"
      "<ROUTE fromNode='I' fromField='value_changed' toNode='B' toField='moveTo'/>");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  ASSERT_EQ(r.scene->rootNodes.size(), 3u);
  Node* ball = r.scene->rootNodes[0];
  EXPECT_EQ(ball->type().name, "Ball");
  EXPECT_EQ(ball->name(), "B");
  ASSERT_EQ(ball->protoBody.size(), 1u);
  Node* shape = ball->protoBody[0]->get<std::vector<Node*>>("children").at(0);
  EXPECT_FLOAT_EQ(shape->get<Node*>("geometry")->get<float>("radius"), 2.5f);
  Node* look = shape->get<Node*>("appearance")->get<Node*>("material");
  ASSERT_NE(look, nullptr) << "the interface default's Appearance";
  EXPECT_EQ(look->get<glm::vec3>("diffuseColor"), glm::vec3(0.0f, 0.0f, 1.0f));
  Node* other = r.scene->rootNodes[1]->protoBody.at(0);
  Node* otherShape = other->get<std::vector<Node*>>("children").at(0);
  EXPECT_FLOAT_EQ(otherShape->get<Node*>("geometry")->get<float>("radius"), 1.0f);
  EXPECT_EQ(otherShape->get<Node*>("appearance")->get<Node*>("material"), nullptr);
  ASSERT_EQ(r.scene->routes.size(), 1u);
  EXPECT_EQ(r.scene->routes[0].toNode, ball);
}

TEST(XmlRead, IsAndRouteRulesAreTheClassicParsers) {
  ParseResult r = parseXml(
      "<ProtoDeclare name='P'>\n"
      "  <ProtoInterface><field name='size' type='SFVec3f' accessType='inputOutput'/>"
      "</ProtoInterface>\n"
      "  <ProtoBody><Box><IS><connect nodeField='size' protoField='nothing'/>\n"
      "    <connect nodeField='size' protoField='size'/></IS></Box></ProtoBody>\n"
      "</ProtoDeclare>\n"
      "<TimeSensor DEF='C'/>\n"
      "<ROUTE fromNode='C' fromField='fraction_changed' toNode='C' toField='loop'/>\n"
      "<ROUTE fromNode='C' fromField='isActive' toNode='Nobody' toField='on'/>");
  EXPECT_EQ(errors(r),
            "test.x3d:7:61: error: Box.size: PROTO \"P\" has no field \"nothing\"\n"
            // Box.size is an initializeOnly, which may not stand for an inputOutput.
            "test.x3d:8:43: error: Box.size: a field cannot be IS'd to the exposedField "
            "\"size\"\n"
            "test.x3d:11:70: error: ROUTE: C.fraction_changed (SFFloat) TO C.loop (SFBool): the "
            "types differ\n"
            "test.x3d:12:50: error: ROUTE: no node is DEF'd as \"Nobody\" here\n");
}

TEST(XmlRead, ExternProtoInlineImportAndExportReadOtherFiles) {
  TestDir dir;
  std::ofstream(dir / "protos.x3d") << document(
      "<ProtoDeclare name='Red'><ProtoInterface>"
      "<field name='size' type='SFVec3f' accessType='initializeOnly' value='1 1 1'/>"
      "</ProtoInterface><ProtoBody><Shape><Box><IS><connect nodeField='size' protoField='size'/>"
      "</IS></Box></Shape></ProtoBody></ProtoDeclare>");
  std::ofstream(dir / "lamp.wrl") << "#X3D V3.3 utf8\nDEF L PointLight {}\nEXPORT L AS Lamp\n";
  std::ofstream(dir / "main.x3d") << document(
      "<ExternProtoDeclare name='Red' url='\"protos.x3d#Red\"'>"
      "<field name='size' type='SFVec3f' accessType='initializeOnly'/></ExternProtoDeclare>\n"
      "<ProtoInstance name='Red'><fieldValue name='size' value='2 2 2'/></ProtoInstance>\n"
      "<Inline DEF='I' url='\"lamp.wrl\"'/>\n"
      "<IMPORT inlineDEF='I' importedDEF='Lamp' AS='Light'/>\n"
      "<TimeSensor DEF='C'/>\n"
      "<ROUTE fromNode='C' fromField='isActive' toNode='Light' toField='on'/>\n"
      "<EXPORT localDEF='C' AS='Clock'/>");
  ParseResult r = loadWorld((dir / "main.x3d").string());
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  Node* red = r.scene->rootNodes.at(0);
  ASSERT_EQ(red->protoBody.size(), 1u);
  EXPECT_EQ(red->protoBody[0]->get<Node*>("geometry")->get<glm::vec3>("size"), glm::vec3(2.0f));
  ASSERT_EQ(r.scene->routes.size(), 1u);
  EXPECT_EQ(r.scene->routes[0].toNode->type().name, "PointLight");
  ASSERT_EQ(r.scene->exports.size(), 1u);
  EXPECT_EQ(r.scene->exports[0].exportedName, "Clock");
  // An XML file Inlined from a classic one, gzip-compressed under .x3dz.
  const std::string text = document("<Shape><Sphere radius='4'/></Shape>");
  gzFile f = gzopen((dir / "ball.x3dz").c_str(), "wb");
  gzwrite(f, text.data(), static_cast<unsigned>(text.size()));
  gzclose(f);
  std::ofstream(dir / "top.wrl") << "#VRML V2.0 utf8\nDEF I Inline { url \"ball.x3dz\" }\n";
  ParseResult top = loadWorld((dir / "top.wrl").string());
  ASSERT_TRUE(top.ok()) << top.diagnostics.str();
  ASSERT_EQ(top.scene->inlineScenes.size(), 1u);
  const Scene& ball = *top.scene->inlineScenes.begin()->second;
  EXPECT_FLOAT_EQ(ball.rootNodes.at(0)->get<Node*>("geometry")->get<float>("radius"), 4.0f);
}

TEST(XmlRead, ScriptFieldsAndCdataBody) {
  ParseResult r = parseXml(
      "<Script DEF='S' directOutput='true'>\n"
      "  <field name='count' type='SFInt32' accessType='initializeOnly' value='3'/>\n"
      "  <field name='target' type='SFNode' accessType='initializeOnly'><Group/></field>\n"
      "  <field name='tick' type='SFTime' accessType='inputOnly'/>\n"
      "<![CDATA[\n"
      "ecmascript:\n"
      "function tick(value) { if (value < 1 && count > 0) count--; }\n"
      "]]>\n"
      "</Script>");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  Node* script = r.scene->rootNodes.at(0);
  EXPECT_EQ(script->get<int32_t>("count"), 3);
  ASSERT_NE(script->get<Node*>("target"), nullptr);
  EXPECT_TRUE(script->get<bool>("directOutput"));
  const auto& urls = script->get<std::vector<std::string>>("url");
  ASSERT_EQ(urls.size(), 1u);
  EXPECT_EQ(urls[0], "ecmascript:\nfunction tick(value) { if (value < 1 && count > 0) count--; }");
  // Without a scheme the body is JavaScript all the same.
  ParseResult plain = parseXml("<Script><![CDATA[function initialize() {}]]></Script>");
  EXPECT_EQ(plain.scene->rootNodes.at(0)->get<std::vector<std::string>>("url").at(0),
            "javascript:function initialize() {}");
}

TEST(XmlRead, LocatedDiagnostics) {
  ParseResult r = parseXml(
      "<Transform translation='1 2 x'/>\n"
      "<Shape><Box sizes='1 1 1'/><Blob DEF='B'/></Shape>\n"
      "<Material\n    transparency='0.5 0.5'/>\n"
      "<Group USE='B'/>\n"
      "<TimeSensor loop='TRUE'/>");
  EXPECT_EQ(errors(r),
            "test.x3d:5:29: error: Transform.translation: expected SFVec3f, got \"x\"\n"
            "test.x3d:6:13: error: Box: unknown field \"sizes\"\n"
            "test.x3d:8:23: error: Material.transparency: unexpected \"0.5\" after the SFFloat "
            "value\n");
  std::string warnings;
  for (const Diagnostic& d : r.diagnostics.all())
    if (d.severity == Severity::warning) warnings += d.str() + "\n";
  EXPECT_EQ(
      warnings,
      "test.x3d:6:28: warning: unknown node type \"Blob\" skipped\n"
      "test.x3d:10:19: warning: TimeSensor.loop: \"TRUE\" read as true (the XML encoding spells "
      "booleans in lower case)\n");
  ParseResult mismatched = parseXml("<Group>\n  <Shape></Group>\n");
  EXPECT_EQ(errors(mismatched), "test.x3d:6:12: error: XML: mismatched tag\n");
  ParseResult strict = parseWorld(document("<Blob/>"), "test.x3d", [] {
    ParseOptions o;
    o.unknownNodesAreErrors = true;
    return o;
  }());
  EXPECT_EQ(errors(strict), "test.x3d:5:1: error: unknown node type \"Blob\" skipped\n");
  ParseResult notX3d = parseWorld("<?xml version='1.0'?>\n<html/>", "page.x3d");
  EXPECT_EQ(
      errors(notX3d),
      "page.x3d:2:1: error: expected the X3D element at the top of the document, got \"html\"\n");
}

TEST(XmlRead, BillionLaughsIsRefusedAtOnce) {
  std::string bomb = "<?xml version='1.0'?>\n<!DOCTYPE X3D [\n <!ENTITY lol 'lol'>\n";
  for (int i = 1; i < 10; ++i)
    bomb += " <!ENTITY lol" + std::to_string(i) + " '" + [&] {
      std::string ten;
      for (int j = 0; j < 10; ++j)
        ten += "&lol" + (i == 1 ? std::string() : std::to_string(i - 1)) + ";";
      return ten;
    }() + "'>\n";
  bomb += "]>\n<X3D version='3.3'><Scene><WorldInfo title='&lol9;'/></Scene></X3D>\n";
  const auto start = std::chrono::steady_clock::now();
  ParseResult r = parseWorld(bomb, "bomb.x3d");
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(
      errors(r),
      "bomb.x3d:3:15: error: XML: the DTD declares entity \"lol\"; entity declarations are refused "
      "(no entity expansion)\n");
  EXPECT_TRUE(r.scene->rootNodes.empty());
  EXPECT_LT(took, std::chrono::seconds(1));
  // A DOCTYPE naming the public DTD, as X3D-Edit writes it, is fine: nothing is fetched.
  ParseResult dtd = parseWorld(
      "<?xml version='1.0'?>\n<!DOCTYPE X3D PUBLIC \"ISO//Web3D//DTD X3D 3.3//EN\" "
      "\"http://www.web3d.org/specifications/x3d-3.3.dtd\">\n"
      "<X3D version='3.3'><Scene><Group/></Scene></X3D>",
      "dtd.x3d");
  EXPECT_TRUE(dtd.ok()) << dtd.diagnostics.str();
  EXPECT_EQ(dtd.scene->rootNodes.size(), 1u);
}

TEST(XmlRead, LimitsAreTheClassicParsers) {
  ParseOptions options;
  options.maxNestingDepth = 5;
  std::string deep;
  for (int i = 0; i < 8; ++i) deep += "<Group>";
  for (int i = 0; i < 8; ++i) deep += "</Group>";
  ParseResult r = parseWorld(document(deep), "deep.x3d", options);
  EXPECT_EQ(errors(r),
            "deep.x3d:5:36: error: nodes nested deeper than the limit of 5; \"Group\" skipped\n");
  // Far deeper than the node limit allows: the element reader stops without recursing.
  std::string deeper;
  for (int i = 0; i < 100000; ++i) deeper += "<Group>";
  ParseResult d = parseWorld(document(deeper), "deeper.x3d");
  ASSERT_TRUE(d.diagnostics.hasErrors());
  EXPECT_NE(errors(d).find("elements nested deeper than the limit of 308"), std::string::npos)
      << errors(d);
  ParseOptions few;
  few.maxNodes = 3;
  ParseResult many =
      parseWorld(document("<Group/><Group/><Group/><Group/><Group/>"), "many.x3d", few);
  EXPECT_EQ(errors(many),
            "many.x3d:5:25: error: too many nodes: more than the limit of 3 (PROTO expansions and "
            "Inlines included)\n");
  ParseOptions small;
  small.maxFileSize = 64;
  EXPECT_TRUE(parseWorld(document("<Group/>"), "big.x3d", small).diagnostics.hasErrors());
}

// Classic text -> scene -> XML -> scene -> classic -> scene: the same graph all along.
void expectRoundTrips(const std::string& classic, const std::string& name) {
  ParseResult first = parseWorld(classic, name);
  ASSERT_TRUE(first.ok()) << first.diagnostics.str();
  const std::string xml = writeWorldXml(*first.scene);
  ParseResult second = parseWorld(xml, fs::path(name).replace_extension(".x3d").string());
  ASSERT_TRUE(second.ok()) << second.diagnostics.str() << xml;
  // A VRML97 world becomes X3D; everything else is the same.
  EXPECT_EQ(second.scene->header.encoding, WorldHeader::Encoding::x3d);
  second.scene->header = first.scene->header;
  auto difference = firstDifference(*first.scene, *second.scene);
  ASSERT_FALSE(difference) << *difference << "\n" << xml;
  const std::string again = writeWorld(*second.scene);
  ParseResult third = parseWorld(again, name);
  ASSERT_TRUE(third.ok()) << third.diagnostics.str() << again;
  difference = firstDifference(*first.scene, *third.scene);
  EXPECT_FALSE(difference) << *difference << "\n" << again;
}

TEST(XmlWrite, ClassicToXmlToClassicKeepsTheGraph) {
  expectRoundTrips(
      "#X3D V3.3 utf8\nPROFILE Immersive\nCOMPONENT Grouping:2\nMETA \"title\" \"a & b\"\n"
      "PROTO Ball [ initializeOnly SFFloat r 1 inputOutput SFNode look NULL\n"
      "  inputOnly SFVec3f moveTo ] {\n"
      "  DEF T Transform { translation IS moveTo children Shape { appearance IS look\n"
      "    geometry Sphere { radius IS r } } }\n"
      "  DEF I PositionInterpolator {}\n"
      "  ROUTE I.value_changed TO T.set_translation\n"
      "}\n"
      "DEF B Ball { r 2 look Appearance { material DEF M Material { diffuseColor 1 0 0 } } }\n"
      "Shape { appearance Appearance { material USE M } geometry Box { size 1 2 3 } }\n"
      "DEF S Script { url \"javascript:function f(v) { out = v + '<&>'; }\"\n"
      "  inputOnly SFFloat f outputOnly SFFloat out initializeOnly SFNode n USE M }\n"
      "WorldInfo { title \"quote \\\" apostrophe ' tab\\there\nnewline\" info [ \"a\" \"b c\" ] }\n"
      "Switch { choice [ Group {} Transform { scale 1 1 2 } ] }\n"
      "DEF TS TimeSensor { loop TRUE }\n"
      "ROUTE TS.fraction_changed TO S.f\n"
      "EXPORT B AS TheBall\n",
      "mixed.x3dv");
  expectRoundTrips(
      "#VRML V2.0 utf8\n"
      "EXTERNPROTO Far [ field SFFloat x eventIn SFBool go ] \"missing.wrl\"\n"
      "Transform { children [ Far { x 2 } Shape { geometry IndexedFaceSet {\n"
      "  coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 -1 ] } } ] }\n"
      "Background { skyColor [ 0 0 1, 1 1 1 ] skyAngle 1.5 }\n"
      "PixelTexture { image 2 1 3 0xFF0000 0x00FF00 }\n",
      "vrml.wrl");
}

std::vector<fs::path> exampleWorlds() {
  std::vector<fs::path> out;
  for (const auto& entry : fs::directory_iterator(fs::path(VOLSCENE_BINARY_DIR) / "worlds"))
    if (entry.path().extension() == ".wrl" || entry.path().extension() == ".x3dv")
      out.push_back(entry.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(XmlWrite, ExampleWorldsReadBackAsTheSameGraph) {
  auto worlds = exampleWorlds();
  ASSERT_GE(worlds.size(), 8u) << "the build copies worlds/ into " << VOLSCENE_BINARY_DIR;
  for (const fs::path& path : worlds) {
    SCOPED_TRACE(path.string());
    std::ifstream in(path);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    expectRoundTrips(text, path.string());
  }
}

// Each example world written as XML renders the same picture, pixel for pixel.
TEST(XmlWrite, ExampleWorldsWrittenAsXmlRenderTheSameImage) {
  for (const fs::path& path : exampleWorlds()) {
    SCOPED_TRACE(path.string());
    auto classic = World::load(path.string());
    ASSERT_TRUE(classic->ok()) << classic->diagnostics().str();
    fs::path xmlPath = path;
    xmlPath.replace_extension(".x3d");
    auto xml = World::parse(writeWorldXml(classic->scene()), xmlPath.string());
    ASSERT_TRUE(xml->ok()) << xml->diagnostics().str();
    RenderSettings settings;
    settings.width = 24;
    settings.height = 18;
    settings.method = RenderMethod::reference;
    RenderResult a = classic->render(settings);
    RenderResult b = xml->render(settings);
    ASSERT_EQ(a.error, "");
    ASSERT_EQ(b.error, "");
    ASSERT_EQ(a.image.pixels.size(), b.image.pixels.size());
    size_t differing = 0;
    for (size_t i = 0; i < a.image.pixels.size(); ++i)
      differing += a.image.pixels[i] != b.image.pixels[i];
    EXPECT_EQ(differing, 0u);
  }
}

// A selection of corpus worlds with PROTOs, Scripts, IMPORT/EXPORT and many node types.
TEST(XmlWrite, CorpusWorldsRoundTripThroughXml) {
  const fs::path worlds = fs::path(VOLSCENE_CORPUS_DIR) / "worlds";
  if (!fs::is_directory(worlds)) GTEST_SKIP() << "no corpus at " << worlds;
  size_t checked = 0;
  for (const auto& entry : fs::recursive_directory_iterator(worlds)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".x3dv") continue;
    // Every fifth file keeps the test fast and still covers each folder.
    if (std::hash<std::string>{}(entry.path().filename().string()) % 5 != 0) continue;
    ParseOptions options;
    options.loadUrls = false;
    std::ifstream in(entry.path(), std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    ParseResult first = parseWorld(text, entry.path().string(), options);
    if (!first.ok() || text.size() > 100'000) continue;
    SCOPED_TRACE(entry.path().string());
    const std::string xml = writeWorldXml(*first.scene);
    ParseResult second = parseWorld(xml, "written.x3d", options);
    ASSERT_TRUE(second.ok()) << second.diagnostics.str();
    auto difference = firstDifference(*first.scene, *second.scene);
    ASSERT_FALSE(difference) << *difference;
    ++checked;
  }
  EXPECT_GT(checked, 20u);
}

}  // namespace
}  // namespace volscene
