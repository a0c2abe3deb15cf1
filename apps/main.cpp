// The pidloc program: one binary, one subcommand per file under apps/.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "apps/subcommands.h"
#include "pidloc/io/process_memory.h"

int main(int argc, char** argv) {
  // LibTorch re-faults its freed tensors every step otherwise (io/process_memory.h).
  pidloc::keepFreedMemoryInProcess();
  // Messages and warnings go to stderr, so stdout carries only results a script may read.
  spdlog::set_default_logger(spdlog::stderr_color_mt("pidloc"));
  spdlog::set_pattern("%^[%l]%$ %v");
  CLI::App program{"pidloc: PIDLoc cross-view localization as a SLAM factor"};
  program.require_subcommand(1);
  program.set_version_flag("--version", std::string("pidloc 0.1.0"));
  pidloc::apps::registerSimulate(program);
  pidloc::apps::registerOdometry(program);
  pidloc::apps::registerTrajEval(program);
  pidloc::apps::registerTrain(program);
  pidloc::apps::registerEval(program);
  pidloc::apps::registerRun(program);
  pidloc::apps::registerMosaic(program);

  try {
    program.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return program.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return program.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return program.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, not the whole usage: the reason and where to look.
    std::cerr << "pidloc: " << e.what() << " (see pidloc --help)\n";
    return e.get_exit_code() == 0 ? 2 : e.get_exit_code();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
