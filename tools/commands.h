#pragma once

// The subcommands of the `volscene` executable; each takes the arguments after its name.
namespace volscene {

int runBenchCommand(int argc, char** argv);
int runCheck(int argc, char** argv);
int runConvert(int argc, char** argv);
int runGenerate(int argc, char** argv);
int runRender(int argc, char** argv);
int runView(int argc, char** argv);

}  // namespace volscene
