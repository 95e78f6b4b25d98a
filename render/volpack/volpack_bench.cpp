#include "render/volpack/volpack_bench.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "render/bench.h"
#include "render/cpu/reference.h"
#include "render/cpu/shearwarp.h"
#include "render/volpack/volpack_render.h"

namespace volscene {
namespace {

std::string fixed(double v, int precision) {
  if (std::isinf(v)) return "inf";
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", precision, v);
  return text;
}

VolpackRow compare(const std::string& path, int width, int height, int frames, int threads) {
  VolpackRow row;
  row.world = std::filesystem::path(path).stem().string();
  auto world = World::load(path);
  if (!world->ok()) {
    row.error = world->diagnostics().str();
    return row;
  }
  RenderList list = world->renderList({}, width, height);
  if (list.volumes.size() != 1 || !list.surfaces.empty()) {
    row.error = "VolPack draws one volume without surfaces; this world has " +
                std::to_string(list.volumes.size()) + " volumes and " +
                std::to_string(list.surfaces.size()) + " surfaces";
    return row;
  }
  if (list.volumes.front().material) {
    row.error = "VolPack is compared unlit; this world's volume has a Material";
    return row;
  }
  list.volumes.front().perspective = false;
  ReferenceOptions referenceOptions;
  referenceOptions.threads = threads;
  RgbaImage reference = renderReference(list, width, height, referenceOptions);

  ShearWarpCache cache;
  ShearWarpOptions shearWarpOptions;
  shearWarpOptions.threads = threads;
  FrameTiming ours = timeFrames(
      [&] {
        RenderResult r;
        r.image = renderShearWarp(list, width, height, shearWarpOptions, &cache);
        return r;
      },
      frames);
  VolpackRenderer volpack;
  FrameTiming theirs = timeFrames(
      [&] {
        VolpackImage image = volpack.render(list, width, height);
        return RenderResult{std::move(image.image), std::move(image.error)};
      },
      frames);
  if (!theirs.error.empty()) {
    row.error = theirs.error;
    return row;
  }
  row.volpackMs = theirs.medianMs;
  row.shearwarpMs = ours.medianMs;
  row.volpackVsShearwarp = psnr(theirs.image, ours.image);
  row.volpackVsReference = psnr(theirs.image, reference);
  row.shearwarpVsReference = psnr(ours.image, reference);
  return row;
}

}  // namespace

std::vector<VolpackRow> runVolpackComparison(
    const std::vector<std::string>& worlds, int width, int height, int frames, int threads,
    const std::function<void(const std::string&)>& progress) {
  std::vector<VolpackRow> rows;
  for (size_t i = 0; i < worlds.size(); ++i) {
    rows.push_back(compare(worlds[i], width, height, frames, threads));
    const VolpackRow& r = rows.back();
    progress("[" + std::to_string(i + 1) + "/" + std::to_string(worlds.size()) + "] volpack " +
             r.world + ": " +
             (r.error.empty() ? "VolPack " + fixed(r.volpackMs, 1) + " ms, shearwarp " +
                                    fixed(r.shearwarpMs, 1) + " ms, " +
                                    fixed(r.volpackVsShearwarp, 1) + " dB apart"
                              : r.error));
  }
  return rows;
}

std::string writeVolpackResults(const std::vector<VolpackRow>& rows, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return dir + ": " + ec.message();
  std::ofstream csv(dir + "/volpack.csv"), md(dir + "/volpack.md");
  if (!csv || !md) return dir + ": cannot write the VolPack comparison";
  csv << "world,volpack_ms,shearwarp_ms,psnr_volpack_shearwarp_db,psnr_volpack_reference_db,"
         "psnr_shearwarp_reference_db,error\n";
  md << "VolPack and our shear-warp on the same volume and classification, both with the "
        "parallel projection of `perspective FALSE`, one thread each; PSNR of each pair of "
        "images.\n\n";
  md << "| world | VolPack ms | shearwarp ms | VolPack vs shearwarp dB | VolPack vs reference dB "
        "| shearwarp vs reference dB |\n|---|---|---|---|---|---|\n";
  for (const VolpackRow& r : rows) {
    csv << r.world << ',' << fixed(r.volpackMs, 2) << ',' << fixed(r.shearwarpMs, 2) << ','
        << fixed(r.volpackVsShearwarp, 2) << ',' << fixed(r.volpackVsReference, 2) << ','
        << fixed(r.shearwarpVsReference, 2) << ",\"" << r.error.substr(0, r.error.find('\n'))
        << "\"\n";
    if (r.error.empty())
      md << "| " << r.world << " | " << fixed(r.volpackMs, 1) << " | " << fixed(r.shearwarpMs, 1)
         << " | " << fixed(r.volpackVsShearwarp, 1) << " | " << fixed(r.volpackVsReference, 1)
         << " | " << fixed(r.shearwarpVsReference, 1) << " |\n";
  }
  return (csv && md) ? std::string() : dir + ": cannot write the VolPack comparison";
}

}  // namespace volscene
