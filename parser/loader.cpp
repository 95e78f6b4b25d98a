#include <zlib.h>

#include <filesystem>
#include <fstream>

#include "nodes/proto.h"
#include "parser/load_context.h"
#include "parser/tokenizer.h"
#include "parser/xml_reader.h"

namespace volscene {
namespace {

namespace fs = std::filesystem;

std::string inQuotes(std::string_view s) {
  return "\"" + std::string(s) + "\"";
}

std::optional<std::string> inflateGzip(const std::string& data, const std::string& path,
                                       const ParseOptions& options, Diagnostics& diagnostics,
                                       const SourceLocation& where) {
  z_stream stream{};
  if (inflateInit2(&stream, 16 + MAX_WBITS) != Z_OK) {
    diagnostics.error(where, path + ": cannot start gzip decompression");
    return std::nullopt;
  }
  std::string out;
  std::string chunk(size_t{1} << 16, '\0');
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  stream.avail_in = static_cast<uInt>(data.size());
  int status = Z_OK;
  while (status != Z_STREAM_END) {
    stream.next_out = reinterpret_cast<Bytef*>(chunk.data());
    stream.avail_out = static_cast<uInt>(chunk.size());
    status = inflate(&stream, Z_NO_FLUSH);
    if (status != Z_OK && status != Z_STREAM_END) {
      inflateEnd(&stream);
      diagnostics.error(where, path + ": corrupt or truncated gzip data" +
                                   (stream.msg ? " (" + std::string(stream.msg) + ")" : ""));
      return std::nullopt;
    }
    out.append(chunk.data(), chunk.size() - stream.avail_out);
    if (out.size() > options.maxDecompressedSize) {
      inflateEnd(&stream);
      diagnostics.error(where, path + ": decompresses to more than the limit of " +
                                   std::to_string(options.maxDecompressedSize) + " bytes");
      return std::nullopt;
    }
    if (status == Z_OK && stream.avail_in == 0 && stream.avail_out != 0) {
      inflateEnd(&stream);
      diagnostics.error(where, path + ": truncated gzip data");
      return std::nullopt;
    }
  }
  inflateEnd(&stream);
  return out;
}

// "file:///a/b.wrl" and "file:b.wrl" are local paths; %xx escapes are decoded.
std::string localPath(std::string_view url) {
  if (url.starts_with("file://"))
    url.remove_prefix(7);
  else if (url.starts_with("file:"))
    url.remove_prefix(5);
  std::string out;
  for (size_t i = 0; i < url.size(); ++i) {
    auto hex = [](char c) {
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      if (c >= 'A' && c <= 'F') return c - 'A' + 10;
      return -1;
    };
    if (url[i] == '%' && i + 2 < url.size() && hex(url[i + 1]) >= 0 && hex(url[i + 2]) >= 0) {
      out += static_cast<char>(hex(url[i + 1]) * 16 + hex(url[i + 2]));
      i += 2;
    } else {
      out += url[i];
    }
  }
  return out;
}

bool isRemote(std::string_view url) {
  auto colon = url.find(':');
  // One letter before ':' is a Windows drive, not a scheme.
  return colon != std::string_view::npos && colon > 1 && !url.starts_with("file:") &&
         url.substr(0, colon).find('/') == std::string_view::npos;
}

}  // namespace

std::optional<std::string> readWorldFile(const std::string& path, const ParseOptions& options,
                                         Diagnostics& diagnostics, const SourceLocation& where) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    diagnostics.error(where, "cannot read " + inQuotes(path) + ": no such file");
    return std::nullopt;
  }
  const uintmax_t size = fs::file_size(path, ec);
  if (ec || size > options.maxFileSize) {
    diagnostics.error(where, inQuotes(path) + " is " + std::to_string(size) +
                                 " bytes, more than the limit of " +
                                 std::to_string(options.maxFileSize));
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  std::string data(static_cast<size_t>(size), '\0');
  if (!in.read(data.data(), static_cast<std::streamsize>(size))) {
    diagnostics.error(where, "cannot read " + inQuotes(path));
    return std::nullopt;
  }
  if (data.size() >= 2 && static_cast<unsigned char>(data[0]) == 0x1f &&
      static_cast<unsigned char>(data[1]) == 0x8b)
    return inflateGzip(data, path, options, diagnostics, where);
  return data;
}

Scene* loadFromUrls(LoadContext& context, Scene& owner, const std::vector<std::string>& urls,
                    const std::string& baseFile, const SourceLocation& where,
                    const std::string& what, bool cycleIsError,
                    const std::function<bool(Scene&, std::string_view fragment)>& accept) {
  Diagnostics& diagnostics = context.diagnostics;
  for (const std::string& url : urls) {
    if (isRemote(url)) {
      diagnostics.warning(where,
                          what + ": only local files are read; skipping url " + inQuotes(url));
      continue;
    }
    const size_t hash = url.find('#');
    const std::string_view fragment =
        hash == std::string::npos ? std::string_view() : std::string_view(url).substr(hash + 1);
    std::string relative = localPath(std::string_view(url).substr(0, hash));
    fs::path path = fs::path(baseFile).parent_path() / relative;
    if (relative.empty()) path = baseFile;  // "#Name": the file itself
    std::error_code ec;
    fs::path canonical = fs::weakly_canonical(path, ec);
    const std::string key = ec ? path.string() : canonical.string();
    if (std::find(context.fileStack.begin(), context.fileStack.end(), key) !=
        context.fileStack.end()) {
      std::string message = what + ": url " + inQuotes(url) + " leads back to a file being read (";
      for (const std::string& f : context.fileStack)
        message += fs::path(f).filename().string() + " -> ";
      message += fs::path(key).filename().string() + ")";
      if (cycleIsError)
        diagnostics.error(where, message);
      else
        diagnostics.warning(where, message);
      continue;
    }
    Scene* scene = nullptr;
    if (auto it = context.loaded.find(key); it != context.loaded.end()) {
      scene = it->second;
    } else {
      if (context.fileStack.size() > context.options.maxInlineDepth) {
        diagnostics.error(where, what + ": files nested deeper than the limit of " +
                                     std::to_string(context.options.maxInlineDepth));
        return nullptr;
      }
      std::error_code exists;
      if (!fs::is_regular_file(path, exists)) {
        diagnostics.warning(where, what + ": cannot read url " + inQuotes(url) + ": no such file");
        continue;
      }
      auto text = readWorldFile(path.string(), context.options, diagnostics, where);
      if (!text) continue;
      // A url in another format (glTF, VRML 1.0) is a choice among alternatives, like a
      // missing file: the next url is tried.
      if (Header header = readHeader(*text); !looksLikeXml(*text) && !header.error.empty()) {
        diagnostics.warning(where, what + ": skipping url " + inQuotes(url) + ": " + header.error);
        continue;
      }
      auto loaded = std::make_unique<Scene>();
      context.fileStack.push_back(key);
      parseInto(context, *text, path.string(), *loaded);
      context.fileStack.pop_back();
      scene = owner.addSubscene(std::move(loaded));
      context.loaded[key] = scene;
    }
    if (accept(*scene, fragment)) return scene;
  }
  return nullptr;
}

ParseResult loadWorld(const std::string& path, const ParseOptions& options) {
  Diagnostics diagnostics;
  auto text =
      readWorldFile(path, options, diagnostics, {std::make_shared<const std::string>(path), 0, 0});
  if (!text) {
    ParseResult result{std::make_unique<Scene>(), std::move(diagnostics)};
    result.scene->url = path;
    return result;
  }
  return parseWorld(*text, path, options);
}

}  // namespace volscene
