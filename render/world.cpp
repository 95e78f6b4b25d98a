#include "render/world.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "render/cpu/reference.h"
#include "render/cpu/shearwarp.h"

namespace volscene {
namespace {

constexpr std::pair<std::string_view, RenderMethod> methodNames[] = {
    {"reference", RenderMethod::reference}, {"raycast", RenderMethod::raycast},
    {"slices3d", RenderMethod::slices3d},   {"slices2d", RenderMethod::slices2d},
    {"shearwarp", RenderMethod::shearwarp},
};

// Image files become textures with rows from the bottom, as texture coordinates count them.
std::shared_ptr<const TextureImage> loadTexture(const std::string& path, Diagnostics& diagnostics) {
  ImageReadResult read = readImage(path);
  if (!read.error.empty()) {
    diagnostics.warning({std::make_shared<const std::string>(path)}, read.error);
    return nullptr;
  }
  auto texture = std::make_shared<TextureImage>();
  texture->width = read.image.width;
  texture->height = read.image.height;
  texture->components = read.channels;
  texture->texels.reserve(read.image.pixels.size());
  for (int y = read.image.height - 1; y >= 0; --y)
    for (int x = 0; x < read.image.width; ++x) texture->texels.push_back(read.image.at(x, y));
  return texture;
}

// The GL methods work in float: far from the world's origin, world positions near the
// camera keep few fraction bits (at 1e5, 1/128 unit) and the rays jitter. They get the frame
// moved so that the camera is at the origin, computed in double; the image is the same.
RenderList eyeCentred(RenderList list) {
  glm::dvec3 eye(list.camera.position);
  auto shift = [&](glm::mat4& affine) {
    glm::dmat4 m(affine);
    m[3] -= glm::dvec4(eye, 0.0);
    affine = glm::mat4(m);
  };
  list.camera.position = glm::vec3(0.0f);
  for (Light& light : list.lights) light.position = glm::vec3(glm::dvec3(light.position) - eye);
  for (SurfaceBatch& batch : list.surfaces) shift(batch.modelMatrix);
  for (VolumeInstance& volume : list.volumes) shift(volume.indexToWorld);
  for (ClipRegion& region : list.clipRegions)
    for (ClipShape& shape : region.shapes)
      shape.worldToShape =
          glm::mat4(glm::dmat4(shape.worldToShape) * glm::translate(glm::dmat4(1.0), eye));
  return list;
}

}  // namespace

std::string_view renderMethodName(RenderMethod method) {
  for (const auto& [name, m] : methodNames)
    if (m == method) return name;
  return "reference";
}

std::optional<RenderMethod> renderMethodFromName(std::string_view name) {
  for (const auto& [n, method] : methodNames)
    if (n == name) return method;
  return std::nullopt;
}

std::unique_ptr<World> World::load(const std::string& path, const ParseOptions& options) {
  return assemble(loadWorld(path, options));
}

std::unique_ptr<World> World::parse(std::string_view text, std::string fileName,
                                    const ParseOptions& options) {
  return assemble(parseWorld(text, std::move(fileName), options));
}

std::unique_ptr<World> World::assemble(ParseResult parsed) {
  std::unique_ptr<World> world(new World());
  world->scene_ = std::move(parsed.scene);
  world->diagnostics_ = std::move(parsed.diagnostics);
  World* self = world.get();
  world->resources_.loadVolume = [self](const std::string& file, Diagnostics& diagnostics) {
    VolumeReadResult read = self->volumes_.get(file);
    if (read.error) diagnostics.error(read.error->location, read.error->message);
    return read.volume;
  };
  // Textures are read once per path, like volumes.
  auto textures = std::make_shared<std::map<std::string, std::shared_ptr<const TextureImage>>>();
  world->resources_.loadTexture = [textures](const std::string& file, Diagnostics& diagnostics) {
    auto [it, inserted] = textures->try_emplace(file);
    if (inserted) it->second = loadTexture(file, diagnostics);
    return it->second;
  };
  world->events_ = std::make_unique<EventRuntime>(*world->scene_, world->diagnostics_, 0.0);
  return world;
}

World::~World() = default;

std::string World::setTime(double t) {
  return events_->setTime(t);
}

std::string World::advanceTime(double seconds) {
  return events_->setTime(events_->now() + seconds);
}

std::string World::sendEvent(std::string_view node, std::string_view field,
                             const FieldValue& value) {
  return events_->sendEvent(node, field, value);
}

FieldRead World::readField(std::string_view node, std::string_view field) const {
  return events_->readField(node, field);
}

void World::pointer(const PointerInput& input) {
  if (!haveFrame_) renderList({});
  events_->pointer(input, lastList_, lastSeen_);
}

RenderList World::renderList(const TraversalOptions& options, int width, int height) {
  TraversalOptions frame = options;
  events_->applyBindings(frame);
  frame.interacting = frame.interacting || events_->sensorActive();
  lastSeen_ = {};
  frame.observations = &lastSeen_;
  RenderList list = buildRenderList(*scene_, frame, resources_, diagnostics_);
  events_->observeFrame(list, lastSeen_, width, height);
  lastList_ = list;
  haveFrame_ = true;
  return list;
}

RenderResult World::render(const RenderSettings& settings) {
  RenderResult result;
  if (settings.width <= 0 || settings.height <= 0) {
    result.error = "image size must be positive";
    return result;
  }
  RenderList list = renderList(settings.traversal, settings.width, settings.height);
  if (settings.orbitDegrees != 0.0f) {
    Bounds box = list.bounds();
    list.camera = orbitCamera(list.camera, box.empty() ? glm::vec3(0.0f) : box.centre(),
                              settings.orbitDegrees);
    for (Light& light : list.lights)
      if (light.headlight) light.direction = list.camera.orientation * glm::vec3(0, 0, -1);
  }
  switch (settings.method) {
    case RenderMethod::reference: {
      ReferenceOptions options;
      options.threads = settings.threads;
      options.step = settings.step;
      options.depth = settings.depth;
      result.image = renderReference(list, settings.width, settings.height, options);
      return result;
    }
    case RenderMethod::raycast:
    case RenderMethod::slices3d:
    case RenderMethod::slices2d:
      return renderGl(list, settings);
    case RenderMethod::shearwarp: {
      ShearWarpOptions options;
      options.threads = settings.threads;
      options.depth = settings.depth;
      result.image = renderShearWarp(list, settings.width, settings.height, options, &shearWarp_);
      return result;
    }
  }
  result.error = "unknown method";
  return result;
}

RenderResult World::renderGl(const RenderList& list, const RenderSettings& settings) {
  RenderResult result;
  if (settings.depth) {
    result.error = "--depth is written by the reference method only";
    return result;
  }
  if (!gl_) gl_ = GlRenderer::createHeadless(settings.width, settings.height, diagnostics_);
  if (!gl_) {
    result.error = "no OpenGL 4.5 context could be made";
    return result;
  }
  if ((gl_->width() != settings.width || gl_->height() != settings.height) &&
      !gl_->resize(settings.width, settings.height)) {
    result.error = "the GL framebuffer could not be resized";
    return result;
  }
  GlRenderOptions options;
  options.method = settings.method == RenderMethod::slices3d   ? GlMethod::slices3d
                   : settings.method == RenderMethod::slices2d ? GlMethod::slices2d
                                                               : GlMethod::raycast;
  options.step = settings.step;
  options.preIntegrated = settings.preIntegrated;
  GlImage frame = gl_->render(eyeCentred(list), options, diagnostics_);
  result.image = RgbaImage(frame.width, frame.height);
  // The colour is already composited over the background; the image is opaque, as the
  // reference's is.
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x)
      result.image.at(x, y) = glm::vec4(glm::vec3(frame.at(x, y)), 1.0f);
  return result;
}

Camera orbitCamera(const Camera& camera, glm::vec3 centre, float degrees) {
  glm::quat turn = glm::angleAxis(glm::radians(degrees), glm::vec3(0.0f, 1.0f, 0.0f));
  Camera out = camera;
  out.position = centre + turn * (camera.position - centre);
  out.orientation = glm::normalize(turn * camera.orientation);
  return out;
}

}  // namespace volscene
