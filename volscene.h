#pragma once

// volscene's embedding API: the one header a program needs to load a VRML97/X3D world
// (with its diagnostics), list its viewpoints, find nodes by DEF name, get and set typed
// fields, send events, advance world time, feed pointer input, pick at a pixel (surfaces,
// and volumes where their classified opacity first reaches a threshold), and render frames
// to an image with any method (SPEC §7). Link with the CMake target volscene::volscene.
//
//   auto world = volscene::World::load("part.wrl");
//   if (!world->ok()) std::cerr << world->diagnostics().str();
//   world->sendEvent("Cutter", "set_translation", glm::vec3(0.2f, 0, 0));
//   world->advanceTime(1.0 / 30);
//   volscene::RenderSettings settings;              // 512x512, raycast
//   auto frame = world->render(settings);           // frame.image, or frame.error
//   volscene::writeImage(frame.image, "frame.png");
//   if (auto hit = world->pick(256, 256, 512, 512))  // hit->name, hit->hit.point …

#include "render/image.h"
#include "render/world.h"
#include "runtime/traversal.h"
