#include "parser/parser.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>

#include "nodes/proto.h"
#include "tests/test_dir.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

ParseResult parse(std::string_view body, const ParseOptions& options = {}) {
  return parseWorld("#VRML V2.0 utf8\n" + std::string(body), "test.wrl", options);
}

// The one diagnostic of a result, as printed.
std::string only(const ParseResult& r) {
  EXPECT_EQ(r.diagnostics.all().size(), 1u) << r.diagnostics.str();
  return r.diagnostics.all().empty() ? "" : r.diagnostics.all().front().str();
}

Node* root(const ParseResult& r, size_t i = 0) {
  return i < r.scene->rootNodes.size() ? r.scene->rootNodes[i] : nullptr;
}

// A message names its file, and says nothing of one where there is none.
TEST(Diagnostics, AMessageWithoutAFileIsLocatedByItsLineAlone) {
  Diagnostics diagnostics;
  diagnostics.error({nullptr, 3, 7}, "bad");
  diagnostics.warning({}, "no location");
  diagnostics.error({std::make_shared<const std::string>("w.wrl"), 2, 1}, "named");
  EXPECT_EQ(diagnostics.str(),
            "line 3:7: error: bad\nwarning: no location\nw.wrl:2:1: error: named\n");
}

TEST(ParseValues, VectorsRotationsAndColours) {
  auto r = parse(
      "Transform { translation 1 -2.5 +3e1 rotation 0 1 0 .5 scale 2,2,2 }\n"
      "Material { diffuseColor 1 0 0 transparency 0.25 }");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  Node* t = root(r);
  EXPECT_EQ(t->get<glm::vec3>("translation"), glm::vec3(1.0f, -2.5f, 30.0f));
  EXPECT_EQ(t->get<Rotation>("rotation"), (Rotation{{0.0f, 1.0f, 0.0f}, 0.5f}));
  EXPECT_EQ(t->get<glm::vec3>("scale"), glm::vec3(2.0f));
  EXPECT_EQ(root(r, 1)->get<glm::vec3>("diffuseColor"), glm::vec3(1.0f, 0.0f, 0.0f));
  EXPECT_FLOAT_EQ(root(r, 1)->get<float>("transparency"), 0.25f);
}

TEST(ParseValues, MultiValuedWithAndWithoutBrackets) {
  auto r = parse(
      "TransferFunction { key [0, 0.5 1] color [1 0 0, 0 1 0 0 0 1] opacity 0.5 }\n"
      "Volume { url \"a.nrrd\" slice 0x1F valueRange -1 1 }");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  Node* tf = root(r);
  EXPECT_EQ(tf->get<std::vector<float>>("key"), (std::vector<float>{0.0f, 0.5f, 1.0f}));
  EXPECT_EQ(tf->get<std::vector<glm::vec3>>("color").size(), 3u);
  EXPECT_EQ(tf->get<std::vector<float>>("opacity"), std::vector<float>{0.5f});
  Node* v = root(r, 1);
  EXPECT_EQ(v->get<std::vector<std::string>>("url"), std::vector<std::string>{"a.nrrd"});
  EXPECT_EQ(v->get<int32_t>("slice"), 31);
  EXPECT_EQ(v->get<glm::vec2>("valueRange"), glm::vec2(-1.0f, 1.0f));
}

TEST(ParseValues, EveryTypeThroughProtoDefaults) {
  auto r = parse(
      "PROTO P [\n"
      "  field SFBool b TRUE  field SFInt32 i -0x10  field SFDouble d 1e-300\n"
      "  field SFTime t 12.5  field SFString s \"a \\\"q\\\" \\\\ b\"\n"
      "  field SFVec4d v4 1 2 3 4  field SFColorRGBA c 1 0 0 0.5\n"
      "  field SFImage img 2 1 3 0xFF0000 255  field MFImage imgs [1 1 1 7, 0 0 0]\n"
      "  field SFMatrix3f m 1 2 3 4 5 6 7 8 9  field MFBool bs [TRUE FALSE]\n"
      "  field MFRotation rs [0 0 1 0, 1 0 0 3.14]  field MFTime ts []\n"
      "  field SFNode n NULL  field MFString ss [\"x\" \"y\"]\n"
      "] { Group {} }\n");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  const NodeType& type = *r.scene->namedProtos.at("P")->type;
  auto value = [&](std::string_view name) -> const FieldValue& {
    return type.fields[static_cast<size_t>(type.findExactField(name))].defaultValue;
  };
  EXPECT_TRUE(std::get<bool>(value("b")));
  EXPECT_EQ(std::get<int32_t>(value("i")), -16);
  EXPECT_DOUBLE_EQ(std::get<double>(value("d")), 1e-300);
  EXPECT_DOUBLE_EQ(std::get<double>(value("t")), 12.5);
  EXPECT_EQ(std::get<std::string>(value("s")), "a \"q\" \\ b");
  EXPECT_EQ(std::get<glm::dvec4>(value("v4")), glm::dvec4(1, 2, 3, 4));
  EXPECT_EQ(std::get<glm::vec4>(value("c")), glm::vec4(1, 0, 0, 0.5f));
  EXPECT_EQ(std::get<PixelImage>(value("img")), (PixelImage{2, 1, 3, {0xFF0000u, 255u}}));
  EXPECT_EQ(std::get<std::vector<PixelImage>>(value("imgs")).size(), 2u);
  const glm::mat3 m = std::get<glm::mat3>(value("m"));
  EXPECT_EQ(m[0][1], 4.0f);  // column 0, row 1: the file is written row by row
  EXPECT_EQ(std::get<std::vector<bool>>(value("bs")), (std::vector<bool>{true, false}));
  EXPECT_EQ(std::get<std::vector<Rotation>>(value("rs")).size(), 2u);
  EXPECT_TRUE(std::get<std::vector<double>>(value("ts")).empty());
  EXPECT_EQ(std::get<Node*>(value("n")), nullptr);
  EXPECT_EQ(std::get<std::vector<std::string>>(value("ss")).size(), 2u);
}

TEST(ParseValues, LowercaseBooleansWarn) {
  auto r = parse("Volume { perspective false }");
  EXPECT_TRUE(r.ok());
  EXPECT_FALSE(root(r)->get<bool>("perspective"));
  EXPECT_EQ(only(r),
            "test.wrl:2:22: warning: Volume.perspective: \"false\" read as FALSE (the classic "
            "encoding spells booleans in capitals)");
}

TEST(ParseValues, TypeMismatchIsLocatedAndRecovers) {
  auto r = parse("Transform {\n  translation 1 abc 3\n  scale 2 2 2\n}");
  EXPECT_EQ(only(r), "test.wrl:3:17: error: Transform.translation: expected SFVec3f, got \"abc\"");
  EXPECT_EQ(root(r)->get<glm::vec3>("scale"), glm::vec3(2.0f));
  auto ints = parse("Volume { slice 1.5 sliceAxis 99999999999 }");
  ASSERT_EQ(ints.diagnostics.errorCount(), 2u) << ints.diagnostics.str();
  EXPECT_EQ(ints.diagnostics.all()[0].message, "Volume.slice: expected SFInt32, got \"1.5\"");
  EXPECT_EQ(ints.diagnostics.all()[1].location.column, 30u);
}

TEST(ParseValues, ImageClaimingMorePixelsThanTheFileIsRejected) {
  auto r = parse("PROTO P [ field SFImage i 100000 100000 1 0 ] { Group {} }");
  ASSERT_TRUE(r.diagnostics.hasErrors());
  EXPECT_NE(r.diagnostics.all()[0].message.find("SFImage claims 10000000000 pixels"),
            std::string::npos);
}

TEST(ParseErrors, UnknownFieldNamesTheNodeAndRecovers) {
  auto r = parse("Transform {\n  scal 1 1 1\n  children [ Shape { geometry Box {} } ]\n}");
  EXPECT_EQ(only(r), "test.wrl:3:3: error: Transform: unknown field \"scal\"");
  EXPECT_EQ(root(r)->get<std::vector<Node*>>("children").size(), 1u);
}

TEST(ParseErrors, EveryErrorOfTheFileIsReported) {
  auto r = parse(
      "Group { children [ Box {} ] }\n"  // a geometry where a child belongs
      "Shape { geometry Material {} }\n"
      "Transform { translation \"x\" }\n"
      "USE nothing\n");
  ASSERT_EQ(r.diagnostics.errorCount(), 4u) << r.diagnostics.str();
  EXPECT_EQ(r.diagnostics.all()[0].str(),
            "test.wrl:2:20: error: Group.children: expected a child node, got \"Box\"");
  EXPECT_EQ(r.diagnostics.all()[1].str(),
            "test.wrl:3:18: error: Shape.geometry: expected a geometry node, got \"Material\"");
  EXPECT_EQ(r.diagnostics.all()[2].location.line, 4u);
  EXPECT_EQ(r.diagnostics.all()[3].location.line, 5u);
}

TEST(ParseErrors, UnknownNodeIsSkippedWithAWarning) {
  auto r = parse("Group { children [ Frobnicator { a [ { } ] b Box {} } Shape {} ] }");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  EXPECT_EQ(only(r), "test.wrl:2:20: warning: unknown node type \"Frobnicator\" skipped");
  EXPECT_EQ(root(r)->get<std::vector<Node*>>("children").size(), 1u);
  ParseOptions strict;
  strict.unknownNodesAreErrors = true;
  EXPECT_FALSE(parse("Frobnicator {}", strict).ok());
}

TEST(ParseErrors, TruncatedInputIsAnError) {
  for (std::string_view text : {"Transform { children [ Group {", "Transform { translation 1",
                                "PROTO P [ field SFInt32", "ROUTE a.", "DEF", "\"open"}) {
    auto r = parse(text);
    EXPECT_TRUE(r.diagnostics.hasErrors()) << text;
  }
}

TEST(ParseHeader, EncodingsAndVersions) {
  auto x3d = parseWorld(
      "\xEF\xBB\xBF#X3D V4.0 utf8  \r\nPROFILE Immersive\r\n"
      "COMPONENT Grouping:2\r\nUNIT length km 1000\r\nMETA \"a\" \"b\"\r\n",
      "w.x3dv");
  EXPECT_EQ(x3d.diagnostics.errorCount(), 0u) << x3d.diagnostics.str();
  EXPECT_EQ(x3d.scene->header.encoding, WorldHeader::Encoding::x3d);
  EXPECT_EQ(x3d.scene->header.version, "4.0");
  EXPECT_EQ(x3d.scene->header.profile, "Immersive");
  ASSERT_EQ(x3d.scene->header.components.size(), 1u);
  EXPECT_EQ(x3d.scene->header.components[0].second, 2);
  ASSERT_EQ(x3d.scene->header.units.size(), 1u);
  EXPECT_DOUBLE_EQ(x3d.scene->header.units[0].conversionFactor, 1000.0);
  EXPECT_EQ(x3d.scene->header.meta.at(0).second, "b");
  auto v1 = parseWorld("#VRML V1.0 ascii\nSeparator {}", "old.wrl");
  EXPECT_EQ(only(v1),
            "old.wrl:1:1: error: unsupported encoding: \"#VRML V1.0 ascii\" (expected \"#VRML "
            "V2.0 utf8\" or \"#X3D V3.0 utf8\" … \"V4.1\")");
  auto level = parseWorld("#X3D V3.0 utf8\nCOMPONENT Grouping:100\n", "c.x3dv");
  EXPECT_EQ(only(level),
            "c.x3dv:2:20: error: COMPONENT Grouping: level 100 is above the highest, 3");
}

TEST(ParseHeader, RunsOfBlanksBetweenTheWordsAreRead) {
  auto r = parseWorld("#VRML    V2.0\tutf8 made by hand\nBox {}\n", "blanks.wrl");
  EXPECT_TRUE(r.ok()) << r.diagnostics.str();
  EXPECT_EQ(r.scene->rootNodes.size(), 1u);
  auto joined = parseWorld("#VRMLV2.0utf8\nBox {}\n", "joined.wrl");
  EXPECT_FALSE(joined.ok());
  auto noUtf8 = parseWorld("#X3D V3.0\nBox {}\n", "bare.x3dv");
  EXPECT_FALSE(noUtf8.ok());
}

TEST(ParseDefUse, UseSharesTheNode) {
  auto r = parse("DEF B Box { size 1 2 3 }\nShape { geometry USE B }");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  EXPECT_EQ(root(r, 1)->get<Node*>("geometry"), root(r));
  EXPECT_EQ(r.scene->namedNodes.at("B"), root(r));
}

TEST(ParseDefUse, NamesDoNotCrossProtoScopes) {
  auto r = parse("DEF G Group {}\nPROTO P [] { Group { children USE G } }");
  EXPECT_EQ(only(r),
            "test.wrl:3:35: error: USE of undefined name \"G\" (DEF names do not cross PROTO or "
            "field-default scopes)");
  auto inner = parse("PROTO P [] { DEF G Group {} }\nGroup { children USE G }");
  EXPECT_FALSE(inner.ok());
}

TEST(ParseDefUse, InterfaceDefaultsMayUseEarlierNamesButNotEachOthers) {
  auto r = parse(
      "DEF M Material { diffuseColor 1 1 0 }\n"
      "PROTO P [ exposedField SFNode m USE M ] { Appearance { material IS m } }\n"
      "Shape { appearance P {} }");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  const Node* appearance = renderedNode(root(r, 1)->get<Node*>("appearance"));
  ASSERT_NE(appearance, nullptr);
  const Node* material = appearance->get<Node*>("material");
  ASSERT_NE(material, nullptr);
  EXPECT_EQ(material->get<glm::vec3>("diffuseColor"), glm::vec3(1.0f, 1.0f, 0.0f));
  auto other = parse("PROTO Q [ field SFNode a DEF G Group {} field SFNode b USE G ] { Group {} }");
  EXPECT_EQ(only(other),
            "test.wrl:2:60: error: USE of undefined name \"G\" (DEF names do not cross PROTO or "
            "field-default scopes)");
}

TEST(ParseDefUse, CycleThroughChildrenIsAnErrorButScriptsMaySelfRefer) {
  auto cycle = parse("DEF G Group { children [ Group { children USE G } ] }");
  EXPECT_EQ(only(cycle),
            "test.wrl:2:43: error: USE \"G\" inside its own DEF would make the scene graph a "
            "cycle");
  auto script = parse("DEF S Script { field SFNode self USE S }");
  EXPECT_TRUE(script.ok()) << script.diagnostics.str();
  EXPECT_EQ(root(script)->get<Node*>("self"), root(script));
}

TEST(ParseProto, InstanceCopiesTheBodyWithItsValues) {
  auto r = parse(
      "PROTO Ball [ field SFFloat r 1 exposedField SFVec3f at 0 0 0 ] {\n"
      "  Transform { translation IS at children Shape { geometry Sphere { radius IS r } } }\n"
      "}\n"
      "Ball { r 2 at 1 2 3 }\nBall {}");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  Node* a = root(r);
  Node* b = root(r, 1);
  EXPECT_EQ(a->type().origin, NodeOrigin::proto);
  ASSERT_EQ(a->protoBody.size(), 1u);
  Node* t = renderedNode(a);
  EXPECT_EQ(t->type().name, "Transform");
  EXPECT_EQ(t->get<glm::vec3>("translation"), glm::vec3(1, 2, 3));
  Node* shape = t->get<std::vector<Node*>>("children").at(0);
  EXPECT_FLOAT_EQ(shape->get<Node*>("geometry")->get<float>("radius"), 2.0f);
  Node* tb = renderedNode(b);
  EXPECT_NE(tb, t);  // each instance has its own copy
  EXPECT_FLOAT_EQ(
      tb->get<std::vector<Node*>>("children")[0]->get<Node*>("geometry")->get<float>("radius"),
      1.0f);
  ASSERT_EQ(a->isBindings.size(), 2u);
  EXPECT_EQ(a->isBindings[0].node, t);
  EXPECT_EQ(a->isBindings[0].protoField, a->type().findExactField("at"));
}

TEST(ParseProto, NestedProtoFieldsFollowTheOuterInstance) {
  auto r = parse(
      "PROTO Inner [ field SFFloat r 1 ] { Sphere { radius IS r } }\n"
      "PROTO Outer [ field SFFloat size 1 ] { Shape { geometry Inner { r IS size } } }\n"
      "Outer { size 5 }");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  Node* shape = renderedNode(root(r));
  Node* sphere = renderedNode(shape->get<Node*>("geometry"));
  ASSERT_TRUE(sphere);
  EXPECT_FLOAT_EQ(sphere->get<float>("radius"), 5.0f);
}

TEST(ParseProto, IsRulesOfVrml97) {
  auto type = parse("PROTO P [ field SFBool b TRUE ] { Group { children IS b } }");
  EXPECT_EQ(only(type),
            "test.wrl:2:55: error: Group.children (MFNode) IS \"b\" (SFBool): the types differ");
  auto access = parse("PROTO P [ exposedField SFFloat r 1 ] { Sphere { radius IS r } }");
  EXPECT_EQ(only(access),
            "test.wrl:2:59: error: Sphere.radius: a field cannot be IS'd to the exposedField "
            "\"r\"");
  auto events = parse(
      "PROTO P [ eventIn MFNode add eventOut MFNode out field MFNode kids [] ] {\n"
      "  Group { addChildren IS add children_changed IS out children IS kids } }");
  EXPECT_TRUE(events.ok()) << events.diagnostics.str();
  auto outside = parse("Group { children IS foo }");
  EXPECT_EQ(only(outside), "test.wrl:2:9: error: Group.children: IS outside a PROTO body");
}

TEST(ParseProto, InterfaceConflictsAndEventValues) {
  auto conflict =
      parse("PROTO P [ exposedField SFBool on TRUE eventIn SFBool set_on ] { Group {} }");
  EXPECT_EQ(only(conflict),
            "test.wrl:2:54: error: PROTO P: eventIn \"set_on\" conflicts with exposedField \"on\"");
  auto value = parse("Group { addChildren [ Group {} ] }");
  EXPECT_EQ(only(value),
            "test.wrl:2:9: error: Group.addChildren: an eventIn cannot be given a value");
}

TEST(ParseProto, SelfInstantiationIsAnError) {
  auto r = parse("PROTO Loop [] { Group { children Loop {} } }\nLoop {}");
  EXPECT_EQ(only(r), "test.wrl:2:34: error: PROTO \"Loop\" instantiates itself");
}

TEST(ParseProto, UnresolvedExternProtoRendersNothing) {
  auto r = parse(
      "EXTERNPROTO X [ field SFBool on ] [\"http://example.com/x.wrl#X\"]\n"
      "Group { children X { on TRUE } }");
  EXPECT_TRUE(r.ok()) << r.diagnostics.str();
  ASSERT_EQ(r.diagnostics.warningCount(), 2u) << r.diagnostics.str();
  EXPECT_EQ(r.diagnostics.all()[0].message,
            "EXTERNPROTO X: only local files are read; skipping url "
            "\"http://example.com/x.wrl#X\"");
  Node* x = root(r)->get<std::vector<Node*>>("children").at(0);
  EXPECT_EQ(renderedNode(x), nullptr);
}

TEST(ParseRoute, ChecksNamesAccessAndTypes) {
  auto good = parse(
      "DEF T Transform {}\nDEF V Viewpoint {}\n"
      "ROUTE T.translation_changed TO T.set_scale\nROUTE V.isBound TO V.set_bind");
  ASSERT_TRUE(good.ok()) << good.diagnostics.str();
  ASSERT_EQ(good.scene->routes.size(), 2u);
  EXPECT_EQ(good.scene->routes[0].fromField, root(good)->type().findExactField("translation"));
  EXPECT_EQ(good.scene->routes[0].location.line, 4u);
  auto bad = parse(
      "DEF T Transform {}\nDEF M Material {}\n"
      "ROUTE T.translation TO M.diffuseColor\n"  // types differ
      "ROUTE T.bboxSize TO T.scale\n"            // a field is no eventOut
      "ROUTE T.set_scale TO T.scale\n"           // an eventIn is no eventOut
      "ROUTE Q.x TO T.scale\n");
  ASSERT_EQ(bad.diagnostics.errorCount(), 4u) << bad.diagnostics.str();
  EXPECT_EQ(bad.diagnostics.all()[0].str(),
            "test.wrl:4:26: error: ROUTE: T.translation (SFVec3f) TO M.diffuseColor (SFColor): "
            "the types differ");
  EXPECT_EQ(bad.diagnostics.all()[1].str(),
            "test.wrl:5:9: error: ROUTE: Transform \"T\" has no eventOut \"bboxSize\"");
  EXPECT_EQ(bad.diagnostics.all()[2].location.line, 6u);
  EXPECT_EQ(bad.diagnostics.all()[3].str(),
            "test.wrl:7:7: error: ROUTE: no node is DEF'd as \"Q\" here");
  EXPECT_TRUE(bad.scene->routes.empty());
}

TEST(ParseScript, DeclaredInterfaceBecomesItsType) {
  auto r = parse(
      "DEF S Script { url \"s.js\" eventIn SFFloat go field SFInt32 n 3 eventOut SFBool done }\n"
      "DEF S2 Script { }\n");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  Node* s = root(r);
  EXPECT_EQ(s->type().origin, NodeOrigin::script);
  EXPECT_EQ(s->get<int32_t>("n"), 3);
  EXPECT_GE(s->type().findExactField("go"), 0);
  EXPECT_LT(root(r, 1)->type().findExactField("go"), 0);  // each Script has its own type
  EXPECT_EQ(only(r), "test.wrl:2:7: warning: Script nodes are parsed but not run");
  auto exposed = parse("Script { exposedField SFBool v TRUE }");
  EXPECT_FALSE(exposed.ok());
}

TEST(ParseScript, ShaderNodesDeclareFieldsAsScriptsDo) {
  auto r = parseWorld(
      "#X3D V3.2 utf8\n"
      "ComposedShader { language \"GLSL\" inputOutput SFFloat scale 2 initializeOnly SFVec3f c 1 2 "
      "3 }\n"
      "PackagedShader { inputOnly SFTime t }\n",
      "s.x3dv");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  const Node* shader = root(r);
  EXPECT_EQ(shader->type().origin, NodeOrigin::x3d);
  EXPECT_EQ(shader->get<float>("scale"), 2.0f);
  EXPECT_EQ(shader->get<glm::vec3>("c"), glm::vec3(1.0f, 2.0f, 3.0f));
  EXPECT_GE(root(r, 1)->type().findExactField("t"), 0);
  // VRML97 has no exposedField in a declared interface, for shaders as for Scripts.
  auto vrml = parse("ComposedShader { exposedField SFFloat scale 2 }");
  EXPECT_EQ(only(vrml),
            "test.wrl:2:18: error: ComposedShader: \"exposedField\" is not allowed in a VRML97 "
            "ComposedShader (use field, eventIn or eventOut)");
}

TEST(ParseScript, Vrml97ScriptMayDeclareANameX3dAdded) {
  auto r = parse("Script { field SFNode metadata NULL eventIn SFBool set_url }");
  EXPECT_NE(r.diagnostics.str().find("conflicts with exposedField \"url\""), std::string::npos)
      << r.diagnostics.str();
  EXPECT_EQ(r.diagnostics.errorCount(), 1u) << r.diagnostics.str();
  const NodeType& type = root(r)->type();
  const int metadata = type.findExactField("metadata");
  ASSERT_GE(metadata, 0);
  EXPECT_EQ(type.fields[static_cast<size_t>(metadata)].access, FieldAccess::field);
}

TEST(ParseScript, RedeclaringAFieldGivesItAValueBesideItsIs) {
  auto r = parseWorld(
      "#X3D V3.3 utf8\n"
      "PROTO P [ inputOutput SFFloat v 5 ] {\n"
      "  Script { inputOutput SFFloat in IS v inputOutput SFFloat in 1 }\n"
      "}\n"
      "P {}\n",
      "r.x3dv");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  const Node* script = renderedNode(root(r));
  ASSERT_NE(script, nullptr);
  EXPECT_EQ(script->type().fields.size(),
            NodeRegistry::builtin().find("Script")->fields.size() + 1);
  EXPECT_EQ(script->get<float>("in"), 5.0f);  // the instance's value, through IS
}

TEST(ParseProto, DeclarationsInsideANodeList) {
  auto r = parseWorld(
      "#X3D V3.2 utf8\n"
      "Transform { children [\n"
      "  PROTO Light [ inputOutput SFBool on TRUE ] { DirectionalLight { on IS on } }\n"
      "  DEF L Light {}\n"
      "  DEF T TimeSensor {}\n"
      "  ROUTE T.isActive TO L.set_on\n"
      "] }\n",
      "list.x3dv");
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  EXPECT_EQ(root(r)->get<std::vector<Node*>>("children").size(), 2u);
  EXPECT_EQ(r.scene->routes.size(), 1u);
  EXPECT_EQ(r.scene->namedProtos.count("Light"), 1u);
}

TEST(ParseLimits, NestingDepth) {
  std::string deep;
  for (int i = 0; i < 100000; ++i) deep += "Group { children ";
  auto r = parse(deep);
  ASSERT_TRUE(r.diagnostics.hasErrors());
  EXPECT_EQ(r.diagnostics.all()[0].message.rfind("nodes nested deeper than the limit of 100", 0),
            0u);
  EXPECT_EQ(r.diagnostics.all()[0].location.column, 1u + 17u * 100u);
}

TEST(ParseLimits, NestedProtoDeclarations) {
  std::string deep;
  for (int i = 0; i < 100000; ++i) deep += "PROTO P [] { ";
  auto r = parse(deep);
  ASSERT_TRUE(r.diagnostics.hasErrors());
  EXPECT_EQ(r.diagnostics.all()[0].message,
            "PROTO \"P\" nested deeper than the limit of 100; skipped");
}

TEST(ParseLimits, NodeCountStopsExponentialProtos) {
  std::string text = "PROTO P0 [] { Group {} }\n";
  for (int i = 1; i < 40; ++i) {
    std::string prev = "P" + std::to_string(i - 1);
    text += "PROTO P" + std::to_string(i) + " [] { Group { children [" + prev + " {} " + prev +
            " {}] } }\n";
  }
  text += "P39 {}";
  ParseOptions options;
  options.maxNodes = 10000;
  auto r = parse(text, options);
  ASSERT_EQ(r.diagnostics.errorCount(), 1u) << r.diagnostics.str();
  EXPECT_NE(r.diagnostics.all()[0].message.find("too many nodes"), std::string::npos);
  EXPECT_LE(r.scene->nodeCount(), 10000u);
}

TEST(ParseLimits, ProtoDepth) {
  std::string text = "PROTO P0 [] { Group {} }\n";
  for (int i = 1; i < 10; ++i)
    text += "PROTO P" + std::to_string(i) + " [] { P" + std::to_string(i - 1) + " {} }\n";
  text += "P9 {}";
  ParseOptions options;
  options.maxProtoDepth = 5;
  auto r = parse(text, options);
  ASSERT_EQ(r.diagnostics.errorCount(), 1u) << r.diagnostics.str();
  EXPECT_NE(r.diagnostics.all()[0].message.find("deeper than the limit of 5"), std::string::npos);
}

TEST(ParseLimits, FileSize) {
  ParseOptions options;
  options.maxFileSize = 10;
  auto r = parse("Group {}", options);
  EXPECT_NE(only(r).find("more than the limit of 10"), std::string::npos);
}

// Files in a fresh directory, removed afterwards.
class ParseFiles : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return (dir_ / name).string();
  }
  std::string writeGzip(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    gzFile f = gzopen(path.c_str(), "wb");
    gzwrite(f, text.data(), static_cast<unsigned>(text.size()));
    gzclose(f);
    return path;
  }
  TestDir dir_;
};

TEST_F(ParseFiles, GzipIsDetectedByContent) {
  std::string path = writeGzip("world.wrl", "#VRML V2.0 utf8\nBox { size 1 1 1 }\n");
  auto r = loadWorld(path);
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  ASSERT_EQ(r.scene->rootNodes.size(), 1u);
  ParseOptions small;
  small.maxDecompressedSize = 16;
  EXPECT_NE(only(loadWorld(path, small)).find("decompresses to more than the limit of 16"),
            std::string::npos);
  std::string truncated = write("cut.wrz", "\x1f\x8b\x08\x00\x00");
  EXPECT_FALSE(loadWorld(truncated).ok());
}

TEST_F(ParseFiles, ExternProtoResolvesRelativeToTheFile) {
  fs::create_directories(dir_ / "lib");
  write("lib/protos.wrl",
        "#VRML V2.0 utf8\nPROTO A [] { Group {} }\n"
        "PROTO Ball [ field SFFloat r 1 ] { Sphere { radius IS r } }\n");
  std::string path = write("main.wrl",
                           "#VRML V2.0 utf8\n"
                           "EXTERNPROTO Ball [ field SFFloat r ] [\"missing.wrl#Ball\" "
                           "\"lib/protos.wrl#Ball\"]\n"
                           "Shape { geometry Ball { r 3 } }\nShape { geometry Ball {} }\n");
  auto r = loadWorld(path);
  ASSERT_TRUE(r.ok()) << r.diagnostics.str();
  EXPECT_EQ(r.diagnostics.warningCount(), 1u);  // missing.wrl
  Node* a = renderedNode(root(r)->get<Node*>("geometry"));
  Node* b = renderedNode(root(r, 1)->get<Node*>("geometry"));
  ASSERT_TRUE(a && b);
  EXPECT_FLOAT_EQ(a->get<float>("radius"), 3.0f);
  EXPECT_FLOAT_EQ(b->get<float>("radius"), 1.0f);  // the definition's default
}

TEST_F(ParseFiles, InlinesLoadAndCyclesAreReported) {
  write("leaf.wrl", "#VRML V2.0 utf8\nDEF B Box {}\n");
  write("a.wrl", "#VRML V2.0 utf8\nInline { url \"b.wrl\" }\n");
  write("b.wrl", "#VRML V2.0 utf8\nInline { url [\"https://x/y.wrl\" \"a.wrl\"] }\n");
  std::string top = write("top.wrl",
                          "#VRML V2.0 utf8\nInline { url \"leaf.wrl\" }\n"
                          "Inline { url \"leaf.wrl\" }\nInline { url \"a.wrl\" }\n");
  auto r = loadWorld(top);
  ASSERT_EQ(r.scene->inlineScenes.size(), 3u);  // leaf twice, and a
  const Scene* leaf = r.scene->inlineScenes.at(root(r));
  EXPECT_EQ(leaf, r.scene->inlineScenes.at(root(r, 1)));  // read once
  EXPECT_EQ(leaf->namedNodes.count("B"), 1u);
  const Scene* a = r.scene->inlineScenes.at(root(r, 2));
  ASSERT_EQ(a->inlineScenes.size(), 1u);  // b, whose own Inline of a is the cycle
  EXPECT_TRUE(a->inlineScenes.begin()->second->inlineScenes.empty());
  ASSERT_EQ(r.diagnostics.errorCount(), 1u) << r.diagnostics.str();
  const Diagnostic& cycle = r.diagnostics.all().back();
  EXPECT_EQ(cycle.location.line, 2u);
  EXPECT_TRUE(cycle.location.file->ends_with("b.wrl"));
  EXPECT_NE(cycle.message.find("top.wrl -> a.wrl -> b.wrl -> a.wrl"), std::string::npos)
      << cycle.message;
  EXPECT_NE(r.diagnostics.str().find("only local files are read"), std::string::npos);
}

TEST_F(ParseFiles, InlineOfAnotherFormatIsSkippedWithAWarning) {
  write("model.iv", "#VRML V1.0 ascii\nSeparator { Cube {} }\n");
  write("model.wrl", "#VRML V2.0 utf8\nBox {}\n");
  std::string top =
      write("top.wrl", "#VRML V2.0 utf8\nInline { url [\"model.iv\" \"model.wrl\"] }\n");
  auto r = loadWorld(top);
  EXPECT_TRUE(r.ok()) << r.diagnostics.str();
  ASSERT_EQ(r.scene->inlineScenes.size(), 1u);
  EXPECT_EQ(r.scene->inlineScenes.begin()->second->rootNodes.size(), 1u);
  ASSERT_EQ(r.diagnostics.warningCount(), 1u) << r.diagnostics.str();
  EXPECT_EQ(r.diagnostics.all()[0].location.line, 2u);
  EXPECT_NE(r.diagnostics.all()[0].message.find("skipping url \"model.iv\": unsupported encoding"),
            std::string::npos)
      << r.diagnostics.str();
}

TEST_F(ParseFiles, MissingFileIsALocatedError) {
  auto r = loadWorld((dir_ / "nothing.wrl").string());
  EXPECT_FALSE(r.ok());
  EXPECT_NE(only(r).find("no such file"), std::string::npos);
}

}  // namespace
}  // namespace volscene
