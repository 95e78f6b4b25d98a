// An embedding example that uses only volscene.h: load a world, move its clip box through
// the API, render three frames and report what changed, then pick at the image's centre.
#include <cstdio>
#include <string>

#include "volscene.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: embed_example WORLD CLIP-TRANSFORM-DEF OUT-PREFIX\n");
    return 2;
  }
  auto world = volscene::World::load(argv[1]);
  if (!world->ok()) {
    std::fprintf(stderr, "%s", world->diagnostics().str().c_str());
    return 1;
  }
  for (const volscene::ViewpointInfo& viewpoint : volscene::listViewpoints(world->scene()))
    std::printf("viewpoint \"%s\" %s\n", viewpoint.description.c_str(), viewpoint.name.c_str());
  volscene::RenderSettings settings;
  settings.width = 160;
  settings.height = 120;
  double previousSum = -1.0;
  for (int frame = 0; frame < 3; ++frame) {
    // Slide the clip geometry along x, one step per frame.
    std::string error =
        world->sendEvent(argv[2], "set_translation",
                         glm::vec3(-0.3f + 0.3f * static_cast<float>(frame), 0.1f, 0.0f));
    if (error.empty()) error = world->advanceTime(1.0 / 30.0);
    if (!error.empty()) {
      std::fprintf(stderr, "embed_example: %s\n", error.c_str());
      return 1;
    }
    volscene::RenderResult result = world->render(settings);
    if (!result.error.empty()) {
      std::fprintf(stderr, "embed_example: %s\n", result.error.c_str());
      return 1;
    }
    std::string out = std::string(argv[3]) + std::to_string(frame) + ".png";
    error = volscene::writeImage(result.image, out);
    if (!error.empty()) {
      std::fprintf(stderr, "embed_example: %s\n", error.c_str());
      return 1;
    }
    double sum = 0.0;
    for (const glm::vec4& p : result.image.pixels) sum += p.r + p.g + p.b;
    volscene::FieldRead where = world->readField(argv[2], "translation");
    std::printf("frame %d: %s, clip at x %.2f, image sum %.3f%s\n", frame, out.c_str(),
                where.ok() ? std::get<glm::vec3>(where.value).x : -99.0f, sum,
                previousSum >= 0.0 && sum != previousSum ? " (changed)" : "");
    previousSum = sum;
  }
  // What the centre pixel of the last frame shows first: a surface, or a volume where its
  // classified opacity first reaches the pick threshold.
  const auto hit =
      world->pick(settings.width / 2, settings.height / 2, settings.width, settings.height);
  if (!hit) {
    std::printf("pick at the centre: nothing\n");
  } else {
    std::string what = hit->geometry ? hit->geometry->type().name : "?";
    if (!hit->name.empty()) what += " of \"" + hit->name + "\"";
    std::printf("pick at the centre: %s %s at distance %.3f, point %.3f %.3f %.3f\n",
                hit->hit.kind == volscene::PickHit::Kind::volume ? "volume" : "surface",
                what.c_str(), hit->hit.distance, hit->hit.point.x, hit->hit.point.y,
                hit->hit.point.z);
  }
  return 0;
}
