// The interactive viewer: its input script format, and a replayed session under Xvfb
// checked against the world's fields, the navigation arithmetic and an off-screen render.
#include <gtest/gtest.h>

#ifdef VOLSCENE_HAVE_VIEWER

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "render/image.h"
#include "tests/test_display.h"
#include "viewer/transfer_editor.h"
#include "viewer/viewer.h"

namespace volscene {
namespace {

TEST(ViewerScript, ParsesEveryEventAndWritesItBack) {
  InputScript script = parseInputScript(
      "# a comment\n"
      "0 move 10.5 20\n"
      "0.1 press left\n"
      "0.2 release right\n"
      "0.25 wheel -1.5\n"
      "\n"
      "0.3 keydown PageDown\n"
      "0.4 keyup Up\n"
      "0.5 select Cutter\n"
      "0.6 set Cutter translation 0.3 0 -1\n"
      "0.7 screenshot out dir/shot.png\n"
      "0.8 close\n");
  ASSERT_EQ(script.error, "");
  ASSERT_EQ(script.events.size(), 10u);
  using K = InputEvent::Kind;
  EXPECT_EQ(script.events[0].kind, K::move);
  EXPECT_FLOAT_EQ(script.events[0].x, 10.5f);
  EXPECT_FLOAT_EQ(script.events[0].y, 20.0f);
  EXPECT_EQ(script.events[2].name, "right");
  EXPECT_FLOAT_EQ(script.events[3].x, -1.5f);
  EXPECT_EQ(script.events[4].name, "PageDown");
  EXPECT_EQ(script.events[7].name, "Cutter");
  EXPECT_EQ(script.events[7].field, "translation");
  EXPECT_EQ(script.events[7].value, "0.3 0 -1");
  EXPECT_EQ(script.events[8].name, "out dir/shot.png");
  EXPECT_EQ(script.events[9].kind, K::close);
  EXPECT_DOUBLE_EQ(script.events[9].time, 0.8);
  std::string written;
  for (const InputEvent& event : script.events) written += formatInputEvent(event) + "\n";
  InputScript again = parseInputScript(written);
  EXPECT_EQ(again.error, "");
  EXPECT_EQ(again.events, script.events);
}

TEST(ViewerScript, NamesTheLineOfAnError) {
  EXPECT_EQ(parseInputScript("0 move 1 2\n1 press sideways\n").error,
            "line 2: press and release want left, middle or right");
  EXPECT_EQ(parseInputScript("1 close\n0.5 close\n").error,
            "line 2: a time in seconds, not before the previous one, expected");
  EXPECT_EQ(parseInputScript("0 jump\n").error, "line 1: unknown event \"jump\"");
  EXPECT_EQ(parseInputScript("0 move 1\n").error, "line 1: move wants X Y");
  EXPECT_EQ(parseInputScript("0 set A b\n").error, "line 1: set wants DEF FIELD VALUE");
  EXPECT_TRUE(parseInputScript("0 move 1 2\n0 jump\n").events.empty());
}

TEST(ViewerScript, FieldValuesRoundTripAsText) {
  EXPECT_EQ(fieldValueText(glm::vec3(0.1f, 0.8f, 0.2f), FieldType::SFColor), "0.1 0.8 0.2");
  EXPECT_EQ(fieldValueText(Rotation{{0, 1, 0}, 1.5f}, FieldType::SFRotation), "0 1 0 1.5");
  EXPECT_EQ(fieldValueText(true, FieldType::SFBool), "TRUE");
  EXPECT_EQ(fieldValueText(std::vector<int32_t>{1}, FieldType::MFInt32), std::nullopt);
  EXPECT_EQ(parseFieldValueText("0.1 0.8 0.2", FieldType::SFColor),
            FieldValue(glm::vec3(0.1f, 0.8f, 0.2f)));
  EXPECT_EQ(parseFieldValueText("7", FieldType::SFInt32), FieldValue(int32_t{7}));
  EXPECT_EQ(parseFieldValueText("FALSE", FieldType::SFBool), FieldValue(false));
  EXPECT_EQ(parseFieldValueText("a b", FieldType::SFString), FieldValue(std::string("a b")));
  EXPECT_EQ(parseFieldValueText("0 1 0 2", FieldType::SFRotation),
            FieldValue(Rotation{{0, 1, 0}, 2.0f}));
  EXPECT_EQ(parseFieldValueText("1 2", FieldType::SFVec3f), std::nullopt);
  EXPECT_EQ(parseFieldValueText("1 x 2", FieldType::SFVec3f), std::nullopt);
  EXPECT_EQ(parseFieldValueText("yes", FieldType::SFBool), std::nullopt);
}

TEST(ViewerScript, ListsOfFloatsAndColoursRoundTripAsText) {
  std::vector<glm::vec3> colours{{0, 0.5f, 1}, {1, 0.25f, 0}};
  EXPECT_EQ(fieldValueText(colours, FieldType::MFColor), "0 0.5 1 1 0.25 0");
  EXPECT_EQ(parseFieldValueText("0 0.5 1 1 0.25 0", FieldType::MFColor), FieldValue(colours));
  EXPECT_EQ(parseFieldValueText("0 0.5 1 1", FieldType::MFColor), std::nullopt);
  EXPECT_EQ(parseFieldValueText("0.25 1", FieldType::MFFloat),
            FieldValue(std::vector<float>{0.25f, 1.0f}));
  EXPECT_EQ(parseFieldValueText("", FieldType::MFFloat), FieldValue(std::vector<float>{}));
}

TEST(TransferEditor, HistogramCountsTheMappedValuesPerBin) {
  // 4x2x1 uint8 voxels: 0, 10, 20, ..., 70 over the range 0..80 in four bins.
  VolumeData data;
  data.dims = {4, 2, 1};
  std::vector<std::byte> bytes;
  for (int v = 0; v < 8; ++v) bytes.push_back(static_cast<std::byte>(v * 10));
  data.voxels = makeOwnedVoxels(bytes);
  std::vector<float> bins = valueHistogram(data, {0.0f, 80.0f}, 4);
  EXPECT_EQ(bins, (std::vector<float>{2, 2, 2, 2}));
  // Values past the range fall into the end bins; a stride reads every other voxel.
  EXPECT_EQ(valueHistogram(data, {20.0f, 40.0f}, 2), (std::vector<float>{3, 5}));
  EXPECT_EQ(valueHistogram(data, {0.0f, 80.0f}, 4, 4), (std::vector<float>{1, 1, 1, 1}));
}

TEST(TransferEditor, ControlPointsStayOrderedAndInRange) {
  std::vector<float> keys{0.0f, 0.3f, 0.7f, 1.0f}, opacity{0.0f, 0.0f, 0.35f, 0.6f};
  EXPECT_TRUE(moveControlPoint(keys, opacity, 1, 0.9f, 1.5f));
  EXPECT_EQ(keys, (std::vector<float>{0.0f, 0.7f, 0.7f, 1.0f}));
  EXPECT_EQ(opacity, (std::vector<float>{0.0f, 1.0f, 0.35f, 0.6f}));
  EXPECT_TRUE(moveControlPoint(keys, opacity, 0, -1.0f, 0.2f));
  EXPECT_EQ(keys[0], 0.0f);
  EXPECT_EQ(opacity[0], 0.2f);
  EXPECT_FALSE(moveControlPoint(keys, opacity, 4, 0.5f, 0.5f));
}

TEST(TransferEditor, FindsTheTransferFunctionAndTheShapeItClassifies) {
  auto world = World::parse(
      "#VRML V2.0 utf8\n"
      "Transform { children DEF S Shape { appearance Appearance { texture DEF T "
      "TransferFunction {} } geometry Box {} } }\n"
      "DEF Plain Shape { appearance Appearance { material Material {} } geometry Box {} }\n",
      "tf.wrl");
  Node* shape = world->scene().namedNodes.at("S");
  Node* transfer = world->scene().namedNodes.at("T");
  EXPECT_EQ(transferFunctionOf(*shape), transfer);
  EXPECT_EQ(transferFunctionOf(*transfer), transfer);
  EXPECT_EQ(transferFunctionOf(*world->scene().namedNodes.at("Plain")), nullptr);
  EXPECT_EQ(shapeUsing(world->scene(), *transfer), shape);
  EXPECT_EQ(shapeUsing(world->scene(), *shape), nullptr);
}

glm::vec2 project(const Camera& camera, glm::vec3 point, glm::ivec2 size) {
  glm::vec4 clip =
      camera.projectionMatrix(size.x, size.y) * camera.viewMatrix() * glm::vec4(point, 1.0f);
  glm::vec2 ndc = glm::vec2(clip) / clip.w;
  return {(ndc.x + 1.0f) * 0.5f * static_cast<float>(size.x),
          (1.0f - ndc.y) * 0.5f * static_cast<float>(size.y)};
}

// The nearer intersection of a ray with a sphere (the ray is known to hit it).
glm::vec3 hitSphere(const PointerInput& ray, glm::vec3 centre, float radius) {
  glm::vec3 o = ray.origin - centre;
  float b = glm::dot(o, ray.direction);
  float t = -b - std::sqrt(b * b - (glm::dot(o, o) - radius * radius));
  return ray.origin + t * ray.direction;
}

std::string fmt(const char* format, double a, double b) {
  char line[128];
  std::snprintf(line, sizeof line, format, a, b);
  return line;
}

// The drag-clip world: drag the ball's PlaneSensor, orbit, select a node, edit a colour,
// click the casting to select it, take a screenshot and close; then compare against what the
// runtime and an off-screen render say that state is.
TEST(Viewer, ReplaysADragAnOrbitAndAnEditAndMatchesTheOffscreenRender) {
  [[maybe_unused]] GlxLeakCheckOff glxLeaks;
  std::unique_ptr<Xvfb> server;
  const char* existing = std::getenv("DISPLAY");
  if (existing == nullptr || *existing == '\0') {
    server = std::make_unique<Xvfb>("1024x768x24");
    if (server->display().empty())
      GTEST_SKIP() << "Xvfb (Debian's xvfb) is missing or did not start";
    setenv("DISPLAY", server->display().c_str(), 1);
  }
  auto world = World::load(std::string(VOLSCENE_BINARY_DIR) + "/worlds/drag-clip.wrl");
  ASSERT_TRUE(world->ok()) << world->diagnostics().str();
  // A 640x400 window leaves the scene 380x400 pixels at the left.
  const glm::ivec2 sceneSize(380, 400);
  RenderList start = world->renderList({}, sceneSize.x, sceneSize.y);
  const glm::vec3 ballCentre(0.5f, 0.5f, 1.2f);
  glm::vec2 press = project(start.camera, ballCentre, sceneSize);
  glm::vec2 release = press + glm::vec2(-60.0f, 40.0f);
  std::string shot = (std::filesystem::temp_directory_path() / "volscene-viewer-test.png").string();
  std::string recorded =
      (std::filesystem::temp_directory_path() / "volscene-viewer-test.txt").string();
  std::string text = fmt("0 move %g %g\n", press.x, press.y) + "0.1 press left\n" +
                     fmt("0.2 move %g %g\n", press.x - 30.0f, press.y + 20.0f) +
                     fmt("0.3 move %g %g\n", release.x, release.y) +
                     "0.4 release left\n"
                     "0.5 move 60 340\n"
                     "0.6 press left\n"
                     "0.7 move 100 340\n"
                     "0.8 release left\n"
                     "0.9 select Cutter\n"
                     "1.0 set BallColour diffuseColor 0.1 0.8 0.2\n"
                     "1.1 move 190 200\n"
                     "1.15 press left\n"
                     "1.2 release left\n"
                     "1.6 screenshot " +
                     shot + "\n1.7 close\n";
  InputScript script = parseInputScript(text);
  ASSERT_EQ(script.error, "");

  ViewerOptions options;
  options.width = 640;
  options.height = 400;
  options.visible = false;
  options.replay = script.events;
  options.record = recorded;
  Navigator navigated;
  {
    Diagnostics diagnostics;
    auto viewer = Viewer::open(*world, options, diagnostics);
    if (server) unsetenv("DISPLAY");
    ASSERT_TRUE(viewer) << diagnostics.str();
    ViewportRect scene = viewer->sceneViewport();
    ASSERT_EQ(glm::ivec4(scene.x, scene.y, scene.width, scene.height),
              glm::ivec4(0, 0, sceneSize.x, sceneSize.y));
    // Closing the window (the script's last event) ends the loop without an error.
    EXPECT_EQ(viewer->run(), 0);
    EXPECT_GE(viewer->frames(), 51u);
    EXPECT_FALSE(viewer->diagnostics().hasErrors()) << viewer->diagnostics().str();
    // The click at the viewport's centre picked the casting's Shape (after "select Cutter").
    const Node* selected = viewer->selected();
    ASSERT_NE(selected, nullptr);
    EXPECT_EQ(selected->type().name, "Shape");
    const Node* geometry = valueOr(*selected, "geometry", static_cast<Node*>(nullptr));
    ASSERT_NE(geometry, nullptr);
    EXPECT_EQ(geometry->type().name, "Volume");
    navigated = viewer->navigator();
    ViewerTimings timings = viewer->timings();
    // Interaction frames while dragging, then full-quality ones once input stopped.
    EXPECT_GT(timings.interactingDraws, 0);
    EXPECT_GT(timings.fullDraws, 0);
  }

  // The inspector's edit went through the event runtime.
  FieldRead colour = world->readField("BallColour", "diffuseColor");
  ASSERT_TRUE(colour.ok()) << colour.error;
  EXPECT_EQ(std::get<glm::vec3>(colour.value), glm::vec3(0.1f, 0.8f, 0.2f));

  // The PlaneSensor moved the ball and the cut box by the pointer's travel over the plane
  // through the first hit (the sphere is tessellated: a hundredth of tolerance).
  glm::vec3 hit = hitSphere(pointerRay(start.camera, press, sceneSize), ballCentre, 0.12f);
  PointerInput end = pointerRay(start.camera, release, sceneSize);
  glm::vec3 over = end.origin + end.direction * ((hit.z - end.origin.z) / end.direction.z);
  glm::vec3 expected = glm::vec3(0.5f, 0.5f, 0.0f) + glm::vec3(over.x - hit.x, over.y - hit.y, 0);
  for (const char* node : {"Ball", "Cutter"}) {
    FieldRead moved = world->readField(node, "translation");
    ASSERT_TRUE(moved.ok()) << moved.error;
    glm::vec3 t = std::get<glm::vec3>(moved.value);
    EXPECT_NEAR(t.x, expected.x, 0.01f) << node;
    EXPECT_NEAR(t.y, expected.y, 0.01f) << node;
    EXPECT_NEAR(t.z, 0.0f, 1e-6f) << node;
  }
  EXPECT_LT(expected.x, 0.3f);  // the drag really went somewhere

  // The orbit: a 40-pixel drag to the right about the bounds' centre.
  Navigator orbit;
  orbit.reset(start.camera, start.bounds().centre(),
              navigationInfoOf(world->events().bound("NavigationInfo")));
  orbit.drag({40.0f, 0.0f}, DragButton::left, static_cast<float>(sceneSize.y));
  glm::vec3 position = navigated.camera().position;
  EXPECT_NEAR(glm::distance(position, orbit.camera().position), 0.0f, 1e-5f);
  EXPECT_GT(glm::distance(position, start.camera.position), 0.5f);

  // The recording holds the replayed events (at the frames that handled them).
  InputScript again = readInputScript(recorded);
  ASSERT_EQ(again.error, "");
  ASSERT_EQ(again.events.size(), script.events.size());
  for (size_t i = 0; i < script.events.size(); ++i) {
    InputEvent a = again.events[i], b = script.events[i];
    EXPECT_NEAR(a.time, b.time, 1.0 / 30.0 + 1e-4) << i;
    a.time = b.time = 0.0;
    EXPECT_EQ(a, b) << i;
  }

  // The screenshot's scene viewport against the off-screen render of the same state.
  ImageReadResult read = readImage(shot);
  ASSERT_EQ(read.error, "");
  ASSERT_EQ(read.image.width, 640);
  ASSERT_EQ(read.image.height, 400);
  RgbaImage windowScene(sceneSize.x, sceneSize.y);
  for (int y = 0; y < sceneSize.y; ++y)
    for (int x = 0; x < sceneSize.x; ++x) windowScene.at(x, y) = read.image.at(x, y);
  RenderList list = world->renderList({}, sceneSize.x, sceneSize.y);
  navigated.apply(list);
  Diagnostics diagnostics;
  auto offscreen = GlRenderer::createHeadless(sceneSize.x, sceneSize.y, diagnostics);
  ASSERT_TRUE(offscreen) << diagnostics.str();
  RgbaImage reference = offscreen->render(list, options.render, diagnostics).opaque();
  double db = psnr(windowScene, reference);
  std::printf("viewer screenshot against the off-screen render: %.1f dB\n", db);
  // Both are the same GL renderer on llvmpipe; only the 8-bit window buffer differs.
  EXPECT_GT(db, 45.0);
  // The ball is green now, where it was dragged to.
  glm::vec2 ball = project(list.camera, expected + glm::vec3(0, 0, 1.2f), sceneSize);
  glm::vec4 pixel = windowScene.at(static_cast<int>(ball.x), static_cast<int>(ball.y));
  EXPECT_GT(pixel.g, pixel.r + 0.2f);
  std::filesystem::remove(shot);
  std::filesystem::remove(recorded);
}

}  // namespace
}  // namespace volscene

#else

TEST(Viewer, IsNotBuilt) {
  GTEST_SKIP() << "volscene was built without the viewer (GLFW and libimgui-dev)";
}

#endif
