#pragma once
// Every subcommand of the `pidloc` program lives in its own file, apps/<name>.cpp, and exposes
// one function that adds itself to the program. main.cpp calls them in the order of --help.

#include <CLI/CLI.hpp>

namespace pidloc::apps {

// Each returns the subcommand it registered; its callback runs the subcommand and throws on
// failure (main.cpp turns exceptions into a one-line reason and exit code 1).
CLI::App* registerSimulate(CLI::App& program);
CLI::App* registerOdometry(CLI::App& program);
CLI::App* registerTrajEval(CLI::App& program);
CLI::App* registerTrain(CLI::App& program);
CLI::App* registerEval(CLI::App& program);
CLI::App* registerRun(CLI::App& program);
CLI::App* registerMosaic(CLI::App& program);

}  // namespace pidloc::apps
