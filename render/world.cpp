#include "render/world.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <limits>
#include <string>

#include "render/cpu/reference.h"
#include "render/cpu/shearwarp.h"
#include "render/gl/gl_styles.h"
#include "runtime/navigation.h"
#include "runtime/volume_world.h"

namespace volscene {
namespace {

// What each method is called and what it can produce besides the image.
struct MethodTraits {
  std::string_view name;
  RenderMethod method;
  bool writesDepth;
  bool preIntegration;
};
constexpr MethodTraits methodTraits[] = {
    {"reference", RenderMethod::reference, true, false},
    {"raycast", RenderMethod::raycast, false, true},
    {"slices3d", RenderMethod::slices3d, false, true},
    {"slices2d", RenderMethod::slices2d, false, true},
    {"shearwarp", RenderMethod::shearwarp, true, false},
    {"cpuraycast", RenderMethod::cpuraycast, true, false},
    // What it chooses does (a depth image makes it choose cpuraycast), or ignores.
    {"auto", RenderMethod::automatic, true, true},
};

const MethodTraits& traitsOf(RenderMethod method) {
  for (const MethodTraits& traits : methodTraits)
    if (traits.method == method) return traits;
  return methodTraits[0];
}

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
  return traitsOf(method).name;
}

std::optional<RenderMethod> renderMethodFromName(std::string_view name) {
  for (const MethodTraits& traits : methodTraits)
    if (traits.name == name) return traits.method;
  return std::nullopt;
}

std::vector<RenderMethod> renderMethods() {
  std::vector<RenderMethod> methods;
  for (const MethodTraits& traits : methodTraits) methods.push_back(traits.method);
  return methods;
}

bool methodWritesDepth(RenderMethod method) {
  return traitsOf(method).writesDepth;
}

bool methodHasPreIntegration(RenderMethod method) {
  return traitsOf(method).preIntegration;
}

MethodChoice chooseMethod(std::string_view glRenderer, std::string_view noGl) {
  if (glRenderer.empty())
    return {
        RenderMethod::cpuraycast,
        "no OpenGL 4.5 context" + (noGl.empty() ? std::string() : " (" + std::string(noGl) + ")")};
  std::string lower(glRenderer);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  // Mesa's rasterisers on the CPU: there cpuraycast, with its brick walk and lanes, is faster.
  for (std::string_view software : {"llvmpipe", "softpipe", "swrast"})
    if (lower.find(software) != std::string::npos)
      return {RenderMethod::cpuraycast,
              "GL_RENDERER is " + std::string(glRenderer) + ", a software rasteriser"};
  return {RenderMethod::raycast, "GL_RENDERER is " + std::string(glRenderer) + ", a GPU"};
}

std::unique_ptr<World> World::load(const std::string& path, const ParseOptions& options) {
  if (!isVolumePath(path)) return assemble(loadWorld(path, options));
  // A volume file opened directly: its world is built around it, the volume read once
  // into a cache that the world then takes over.
  VolumeCache volumes;
  std::unique_ptr<World> world = assemble(openVolumeAsWorld(path, volumes, {}, options));
  world->volumes_.adopt(std::move(volumes));
  return world;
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
    VolumeReadOptions options;
    if (self->readProgress_)
      options.progress = [self, &file](double share) { self->readProgress_(file, share); };
    VolumeReadResult read = self->volumes_.get(file, options);
    if (read.error) diagnostics.error(read.error->location, read.error->message);
    for (const Diagnostic& warning : read.warnings)
      diagnostics.warning(warning.location, warning.message);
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

const RayPicker& World::picker() {
  if (!haveFrame_) renderList({});
  if (!picker_) picker_ = std::make_unique<RayPicker>(lastList_, &meshBvhs_);
  return *picker_;
}

std::optional<PickResult> World::describe(const std::optional<PickHit>& hit) const {
  if (!hit) return std::nullopt;
  PickResult result;
  result.hit = *hit;
  const auto& drawn = hit->kind == PickHit::Kind::volume ? lastSeen_.volumes : lastSeen_.surfaces;
  if (hit->index < drawn.size()) {
    result.node = drawn[hit->index].shape;
    result.geometry = drawn[hit->index].geometry;
    if (result.node) result.name = result.node->name();
  }
  return result;
}

std::optional<PickHit> World::pickHit(glm::vec3 origin, glm::vec3 direction,
                                      const PickOptions& options) {
  const RayPicker& rays = picker();
  const float length = glm::length(direction);
  if (!(length > 0.0f) || !std::isfinite(length)) return std::nullopt;
  return rays.pick({glm::dvec3(origin), glm::dvec3(direction / length)}, 0.0,
                   std::numeric_limits<double>::infinity(), options);
}

void World::pointer(const PointerInput& input) {
  events_->pointer(input, pickHit(input.origin, input.direction, pickOptions_), lastSeen_);
}

std::optional<PickResult> World::pick(glm::vec3 origin, glm::vec3 direction,
                                      const std::optional<PickOptions>& options) {
  return describe(pickHit(origin, direction, options.value_or(pickOptions_)));
}

std::optional<PickResult> World::pick(int x, int y, int width, int height) {
  const RayPicker& rays = picker();
  if (width <= 0 || height <= 0 || x < 0 || y < 0 || x >= width || y >= height) return std::nullopt;
  const PixelRay through = pixelRay(lastList_.camera, width, height, x, y);
  return describe(rays.pick(through.ray, through.tNear, through.tFar, pickOptions_));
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
  picker_.reset();
  std::vector<const Mesh*> drawn;
  for (const SurfaceBatch& batch : list.surfaces) drawn.push_back(batch.mesh.get());
  meshBvhs_.keepOnly(drawn);
  haveFrame_ = true;
  // The previous frame's list is gone: what only it used may now be evicted.
  if (!volumes_.trim())
    diagnostics_.warnOnce("volume-budget", {std::make_shared<const std::string>(scene_->url)},
                          "the volumes one frame shows exceed the volume memory budget of " +
                              std::to_string(volumes_.budget()) + " bytes; they are kept");
  return list;
}

RenderList World::renderListOf(Node& node, const TraversalOptions& options) {
  // A scene that lists the node as its only root and owns nothing: urls, Inlines and the
  // header are the world's.
  Scene alone;
  alone.url = scene_->url;
  alone.header = scene_->header;
  alone.inlineScenes = scene_->inlineScenes;
  alone.rootNodes = {&node};
  TraversalOptions frame = options;
  frame.observations = nullptr;
  return buildRenderList(alone, frame, resources_, diagnostics_);
}

namespace {

// The X3D node names behind a volume's styling, nested styles included.
void styleNames(const std::vector<VolumeStyle>& styles, std::vector<std::string>& names) {
  static constexpr const char* kNames[] = {
      "OpacityMapVolumeStyle",      "ProjectionVolumeStyle",
      "ShadedVolumeStyle",          "BoundaryEnhancementVolumeStyle",
      "EdgeEnhancementVolumeStyle", "SilhouetteEnhancementVolumeStyle",
      "ToneMappedVolumeStyle",      "CartoonVolumeStyle",
      "ComposedVolumeStyle",        "BlendedVolumeStyle",
  };
  for (const VolumeStyle& style : styles) {
    names.emplace_back(kNames[static_cast<size_t>(style.kind)]);
    styleNames(style.styles, names);
  }
}

// The methods other than `reference` classify a volume by its transfer function (and
// Material) alone; they say so once per style they leave out. Raycast and slicing draw the
// styles they have on post-classified samples only, not pre-integrated ones.
void warnUnstyled(const RenderList& list, RenderMethod method, bool preIntegrated,
                  Diagnostics& diagnostics) {
  for (const VolumeInstance& volume : list.volumes) {
    if (!volume.styling) continue;
    bool drawsStyles = method == RenderMethod::raycast || method == RenderMethod::slices3d ||
                       method == RenderMethod::slices2d;
    if (drawsStyles && !preIntegrated && gl::raycastStyle(*volume.styling)) continue;
    std::vector<std::string> names;
    if (volume.styling->data == VolumeStyling::Data::segmented)
      names.emplace_back("SegmentedVolumeData");
    if (volume.styling->data == VolumeStyling::Data::isoSurface)
      names.emplace_back("IsoSurfaceVolumeData");
    styleNames(volume.styling->styles, names);
    std::string methodName(renderMethodName(method));
    for (const std::string& name : names)
      diagnostics.warnOnce(methodName + "-" + name, {},
                           methodName + (preIntegrated ? " with pre-integration" : "") +
                               " does not draw " + name +
                               " (the reference does); the volume is classified by its "
                               "transfer function");
  }
}

}  // namespace

const MethodChoice& World::automaticMethod(const RenderSettings& settings) {
  if (!automatic_ || automatic_->first != settings.platform) {
    // A GL that cannot be made is a reason for the choice, not an error of the world.
    Diagnostics quiet;
    std::string noGl = ensureGl(settings, quiet);
    automatic_.emplace(settings.platform,
                       chooseMethod(noGl.empty() ? gl_->glRenderer() : "",
                                    quiet.all().empty() ? noGl : quiet.all().front().message));
  }
  return automatic_->second;
}

RenderResult World::render(const RenderSettings& requested) {
  RenderResult result;
  if (requested.width <= 0 || requested.height <= 0) {
    result.error = "image size must be positive";
    return result;
  }
  RenderSettings settings = requested;
  if (settings.method == RenderMethod::automatic) {
    const MethodChoice& choice = automaticMethod(settings);
    settings.method = choice.method;
    result.methodReason = choice.reason;
    if (settings.depth && settings.method == RenderMethod::raycast) {
      settings.method = RenderMethod::cpuraycast;
      result.methodReason = "a depth image is wanted, which GL ray casting does not write";
    }
  }
  result.method = settings.method;
  RenderList list = renderList(settings.traversal, settings.width, settings.height);
  if (settings.viewAll || settings.orbitDegrees != 0.0f) {
    Bounds box = list.bounds();
    if (settings.viewAll && !box.empty()) list.camera = frameBounds(box, list.camera.fieldOfView);
    if (settings.orbitDegrees != 0.0f)
      list.camera = orbitCamera(list.camera, box.empty() ? glm::vec3(0.0f) : box.centre(),
                                settings.orbitDegrees);
    for (Light& light : list.lights)
      if (light.headlight) light.direction = list.camera.orientation * glm::vec3(0, 0, -1);
    // Picks at a pixel see the frame as drawn.
    lastList_.camera = list.camera;
  }
  // cpuraycast classifies styled volumes by the reference's rule.
  if (settings.method != RenderMethod::reference && settings.method != RenderMethod::cpuraycast)
    warnUnstyled(list, settings.method, settings.preIntegrated, diagnostics_);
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
      return renderGl(list, settings, std::move(result));
    case RenderMethod::shearwarp: {
      ShearWarpOptions options;
      options.threads = settings.threads;
      options.depth = settings.depth;
      result.image = renderShearWarp(list, settings.width, settings.height, options, &shearWarp_);
      return result;
    }
    case RenderMethod::cpuraycast: {
      CpuRaycastOptions options;
      options.threads = settings.threads;
      options.step = settings.step;
      options.depth = settings.depth;
      result.image = renderCpuRaycast(list, settings.width, settings.height, options, &cpuRaycast_);
      return result;
    }
    case RenderMethod::automatic:
      break;  // resolved above
  }
  result.error = "unknown method";
  return result;
}

std::string World::ensureGl(const RenderSettings& settings, Diagnostics& diagnostics) {
  if (gl_ && glPlatform_ != settings.platform) gl_.reset();
  if (!gl_) {
    gl_ =
        GlRenderer::createHeadless(settings.width, settings.height, diagnostics, settings.platform);
    glPlatform_ = settings.platform;
  }
  return gl_ ? "" : "no OpenGL 4.5 context could be made";
}

RenderResult World::renderGl(const RenderList& list, const RenderSettings& settings,
                             RenderResult result) {
  if (settings.depth) {
    result.error = "the GL methods write no depth image";
    return result;
  }
  result.error = ensureGl(settings, diagnostics_);
  if (!gl_) return result;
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
  options.textureBudget = settings.textureBudget;
  result.image = gl_->render(eyeCentred(list), options, diagnostics_).opaque();
  return result;
}

std::string World::glDescription() const {
  return gl_ ? gl_->platform().name() + ": " + gl_->glRenderer() + ", " + gl_->glVersion() : "";
}

Camera orbitCamera(const Camera& camera, glm::vec3 centre, float degrees) {
  glm::quat turn = glm::angleAxis(glm::radians(degrees), glm::vec3(0.0f, 1.0f, 0.0f));
  Camera out = camera;
  out.position = centre + turn * (camera.position - centre);
  out.orientation = glm::normalize(turn * camera.orientation);
  return out;
}

}  // namespace volscene
