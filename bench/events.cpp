// Event cascade speed: one TimeSensor fanning out to N/2 PositionInterpolators, each
// routed to a Transform (N routes in all), and a chain of N Transforms routed one to the
// next. Each iteration runs one timestamp's cascade.

#include "runtime/events.h"

#include <benchmark/benchmark.h>

#include <string>

#include "parser/parser.h"

namespace {

using namespace volscene;

std::string fanOutWorld(int routes) {
  std::string text = "#VRML V2.0 utf8\nDEF Clock TimeSensor { loop TRUE }\n";
  for (int i = 0; i < routes / 2; ++i) {
    const std::string n = std::to_string(i);
    text += "DEF P" + n + " PositionInterpolator { key [ 0 1 ] keyValue [ 0 0 0, " + n +
            " 1 0 ] }\nDEF T" + n + " Transform {}\nROUTE Clock.fraction_changed TO P" + n +
            ".set_fraction\nROUTE P" + n + ".value_changed TO T" + n + ".set_translation\n";
  }
  return text;
}

std::string chainWorld(int routes) {
  std::string text = "#VRML V2.0 utf8\nDEF T0 Transform {}\n";
  for (int i = 1; i <= routes; ++i)
    text += "DEF T" + std::to_string(i) + " Transform {}\nROUTE T" + std::to_string(i - 1) +
            ".translation_changed TO T" + std::to_string(i) + ".set_translation\n";
  return text;
}

void BM_FanOutCascade(benchmark::State& state) {
  ParseResult parsed = parseWorld(fanOutWorld(int(state.range(0))), "bench.wrl");
  Diagnostics diagnostics;
  EventRuntime events(*parsed.scene, diagnostics);
  double time = 0.0;
  for (auto _ : state) {
    time += 1.0 / 60.0;
    events.setTime(time);
  }
  state.SetItemsProcessed(int64_t(events.eventCount()));
}
BENCHMARK(BM_FanOutCascade)->Arg(10000)->Unit(benchmark::kMicrosecond);

void BM_ChainCascade(benchmark::State& state) {
  ParseResult parsed = parseWorld(chainWorld(int(state.range(0))), "bench.wrl");
  Diagnostics diagnostics;
  EventRuntime events(*parsed.scene, diagnostics);
  float x = 0.0f;
  for (auto _ : state) events.sendEvent("T0", "set_translation", glm::vec3(x += 1.0f, 0, 0));
  state.SetItemsProcessed(int64_t(events.eventCount()));
}
BENCHMARK(BM_ChainCascade)->Arg(10000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
