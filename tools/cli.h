#pragma once

// The command line's shared pieces: each subcommand adds its options to the one CLI11
// parser (tools/main.cpp) and runs once the whole command line has been read, so that a
// command line that cannot be used is refused before any work.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "render/world.h"

namespace volscene {

/// A subcommand of `volscene`: its options live on `app`; `run` does the work after the
/// whole command line has parsed and returns the exit status.
struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// Each adds its subcommand, with its options, to `top`.
Subcommand addCheckCommand(CLI::App& top);
Subcommand addRenderCommand(CLI::App& top);
Subcommand addViewCommand(CLI::App& top);
Subcommand addBenchCommand(CLI::App& top);
Subcommand addGenerateCommand(CLI::App& top);
Subcommand addWorldCommand(CLI::App& top);
Subcommand addConvertCommand(CLI::App& top);

/// Refuses a command line that parsed but cannot be used: prints "volscene NAME: message"
/// and the pointer to --help on stderr; returns the usage exit status, 2.
int usageError(const CLI::App& command, const std::string& message);

/// `--size WxH` (each side 1..16384) into `width` and `height`.
CLI::Option* addSizeOption(CLI::App& command, int& width, int& height);
/// `--method NAME`, one of `allowed`, into `method`.
CLI::Option* addMethodOption(CLI::App& command, RenderMethod& method,
                             const std::vector<RenderMethod>& allowed);
/// `--step S` (S > 0, in units of the smallest voxel spacing) into `step`.
CLI::Option* addStepOption(CLI::App& command, float& step);

/// Prints `diagnostics` from index `from` on to stderr, one a line, naming `worldPath` where
/// one has no file of its own (a renderer's, say); returns the count printed up to.
size_t printDiagnostics(const Diagnostics& diagnostics, size_t from, const std::string& worldPath,
                        FILE* out = stderr);

/// Why `world` (loaded from `worldPath`) has no viewpoint `nameOrIndex`, naming the ones
/// it has; empty when it has it or `nameOrIndex` is empty.
std::string unknownViewpoint(const World& world, const std::string& worldPath,
                             const std::string& nameOrIndex);

}  // namespace volscene
