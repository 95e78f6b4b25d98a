// Read throughput (bytes of voxels delivered per second) and peak resident memory of
// readVolume for raw (memory-mapped), NIfTI .nii.gz and NRRD gzip files of 256³ and 512³
// int16 voxels, generated in a temp folder; and of a 512x512x400 CT series written through
// GDCM (uncompressed and JPEG lossless) against GDCM's own ImageReader loop over the same
// files and an uncompressed NIfTI of the same voxels. Files are read from a warm page cache.

#include <benchmark/benchmark.h>
#include <gdcmImageReader.h>
#include <unistd.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "runtime/volume_io.h"
#include "tests/dicom_writer.h"

namespace {

namespace fs = std::filesystem;

struct Files {
  std::string raw, nifti, nrrd;
};

// A smooth ramp with some texture, compressible about as well as CT data.
std::string voxelBytes(int n) {
  std::vector<int16_t> v(static_cast<size_t>(n) * n * n);
  size_t i = 0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        v[i++] = static_cast<int16_t>((x * 3 + y * 5 + z * 7) % 1024 + ((x * y) & 15));
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(int16_t));
}

std::string gzipped(const std::string& header, const std::string& data) {
  z_stream zs{};
  deflateInit2(&zs, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&zs, header.size() + data.size()) + 64, '\0');
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(header.data()));
  zs.avail_in = static_cast<uInt>(header.size());
  deflate(&zs, Z_NO_FLUSH);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

std::string niftiHeader(int n) {
  std::string h(352, '\0');
  auto put = [&](size_t at, auto v) { std::memcpy(h.data() + at, &v, sizeof v); };
  put(0, int32_t{348});
  int16_t dim[8] = {
      3, static_cast<int16_t>(n), static_cast<int16_t>(n), static_cast<int16_t>(n), 1, 1, 1, 1};
  for (size_t i = 0; i < 8; ++i) put(40 + 2 * i, dim[i]);
  put(70, int16_t{4});
  put(72, int16_t{16});
  for (size_t i = 0; i < 8; ++i) put(76 + 4 * i, 1.0f);
  put(108, 352.0f);
  std::memcpy(h.data() + 344, "n+1\0", 4);
  return h;
}

void write(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The generated files, made on first use and removed at exit.
class Corpus {
 public:
  ~Corpus() {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  const Files& get(int n) {
    if (dir_.empty()) {
      dir_ = fs::temp_directory_path() / ("volscene_bench_volume_read_" + std::to_string(getpid()));
      fs::create_directories(dir_);
    }
    auto it = files_.find(n);
    if (it != files_.end()) return it->second;
    std::string data = voxelBytes(n);
    std::string s = std::to_string(n);
    Files f;
    f.raw = (dir_ / ("vol_" + s + "x" + s + "x" + s + "_int16.raw")).string();
    write(f.raw, data);
    f.nifti = (dir_ / ("vol" + s + ".nii.gz")).string();
    write(f.nifti, gzipped(niftiHeader(n), data));
    f.nrrd = (dir_ / ("vol" + s + ".nrrd")).string();
    std::string header = "NRRD0004\ntype: int16\ndimension: 3\nsizes: " + s + " " + s + " " + s +
                         "\nendian: little\nencoding: gzip\n\n";
    write(f.nrrd, header + gzipped("", data));
    return files_.emplace(n, f).first->second;
  }

 private:
  fs::path dir_;
  std::map<int, Files> files_;
};

Corpus corpus;

// Resets the kernel's peak-RSS mark (Linux clear_refs 5), so VmHWM covers one benchmark.
void resetPeak() {
  std::ofstream("/proc/self/clear_refs") << "5";
}

double peakMiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

// Reads the volume at `path` once per iteration: bytes per second and the peak memory.
void readPathBench(benchmark::State& state, const std::string& path) {
  resetPeak();
  int64_t bytes = 0;
  for (auto _ : state) {
    volscene::VolumeReadResult r = volscene::readVolume(path);
    if (!r) {
      state.SkipWithError(r.error->str().c_str());
      return;
    }
    benchmark::DoNotOptimize(r.volume->valueRange);
    bytes += static_cast<int64_t>(r.volume->voxels->size());
  }
  state.SetBytesProcessed(bytes);
  state.counters["peak_MiB"] = peakMiB();
}

void readBench(benchmark::State& state, std::string Files::*which) {
  const int n = static_cast<int>(state.range(0));
  readPathBench(state, corpus.get(n).*which);
  state.counters["voxel_MiB"] = static_cast<double>(n) * n * n * 2 / (1 << 20);
}

void BM_ReadRawMapped(benchmark::State& state) {
  readBench(state, &Files::raw);
}
void BM_ReadNiftiGz(benchmark::State& state) {
  readBench(state, &Files::nifti);
}
void BM_ReadNrrdGzip(benchmark::State& state) {
  readBench(state, &Files::nrrd);
}

// The CT series: 400 slices of 512x512 int16 with RescaleIntercept -1024, as a folder of
// uncompressed files, one of JPEG lossless (process 14, selection value 1) files, and an
// uncompressed NIfTI of the same stored voxels; made on first use.
class CtSeries {
 public:
  static constexpr int side = 512, slices = 400;
  ~CtSeries() {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  const std::string& folder(bool jpeg) {
    make();
    return jpeg ? jpeg_ : plain_;
  }
  const std::string& nifti() {
    make();
    return nifti_;
  }
  const std::vector<std::string>& files(bool jpeg) {
    make();
    return jpeg ? jpegFiles_ : plainFiles_;
  }

 private:
  void make() {
    if (!dir_.empty()) return;
    dir_ = fs::temp_directory_path() / ("volscene_bench_dicom_" + std::to_string(getpid()));
    plain_ = (dir_ / "plain").string();
    jpeg_ = (dir_ / "jpeg").string();
    fs::create_directories(plain_);
    fs::create_directories(jpeg_);
    std::string all;
    volscene::testing::DicomSlice slice;
    slice.columns = slice.rows = side;
    slice.intercept = -1024.0;
    slice.pixelSpacing = {0.7, 0.7};
    for (int z = 0; z < slices; ++z) {
      slice.stored.resize(size_t(side) * side);
      size_t i = 0;
      for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x)
          slice.stored[i++] = static_cast<int16_t>((x * 3 + y * 5 + z * 7) % 1024 + ((x * y) & 15));
      all.append(reinterpret_cast<const char*>(slice.stored.data()), slice.stored.size() * 2);
      slice.position = {0.0, 0.0, 0.8 * z};
      slice.instanceNumber = z + 1;
      const std::string name = "ct" + std::to_string(z) + ".dcm";
      slice.transferSyntax = gdcm::TransferSyntax::ExplicitVRLittleEndian;
      plainFiles_.push_back(plain_ + "/" + name);
      volscene::testing::writeDicomSlice(plainFiles_.back(), slice);
      slice.transferSyntax = gdcm::TransferSyntax::JPEGLosslessProcess14_1;
      jpegFiles_.push_back(jpeg_ + "/" + name);
      volscene::testing::writeDicomSlice(jpegFiles_.back(), slice);
    }
    std::string header = niftiHeader(side);
    int16_t dims[4] = {3, side, side, slices};
    std::memcpy(header.data() + 40, dims, sizeof dims);
    nifti_ = (dir_ / "ct.nii").string();
    write(nifti_, header + all);
  }
  fs::path dir_;
  std::string plain_, jpeg_, nifti_;
  std::vector<std::string> plainFiles_, jpegFiles_;
};

CtSeries ctSeries;

void BM_ReadDicomSeries(benchmark::State& state) {
  readPathBench(state, ctSeries.folder(state.range(0) != 0));
}
void BM_ReadNiftiOfTheSeries(benchmark::State& state) {
  readPathBench(state, ctSeries.nifti());
}

// GDCM's own loop: each file decoded into its place in one buffer, in file order (no
// sorting, no checks, no rescale): the floor for a GDCM-based reader.
void BM_GdcmImageReaderLoop(benchmark::State& state) {
  const std::vector<std::string>& files = ctSeries.files(state.range(0) != 0);
  const size_t sliceBytes = size_t(CtSeries::side) * CtSeries::side * 2;
  std::vector<char> buffer(sliceBytes * files.size());
  int64_t bytes = 0;
  for (auto _ : state) {
    for (size_t i = 0; i < files.size(); ++i) {
      gdcm::ImageReader reader;
      reader.SetFileName(files[i].c_str());
      if (!reader.Read() || !reader.GetImage().GetBuffer(buffer.data() + i * sliceBytes)) {
        state.SkipWithError("GDCM cannot read the series");
        return;
      }
    }
    benchmark::DoNotOptimize(buffer.data());
    bytes += static_cast<int64_t>(buffer.size());
  }
  state.SetBytesProcessed(bytes);
}

BENCHMARK(BM_ReadDicomSeries)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GdcmImageReaderLoop)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadNiftiOfTheSeries)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadRawMapped)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadNiftiGz)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadNrrdGzip)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
