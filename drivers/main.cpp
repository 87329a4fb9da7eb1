// hexflow: command-line driver. Commands register themselves (drivers/command.h).
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <vector>

#include "drivers/command.h"
#include "hexflow/version.h"

namespace hexflow::cli {
namespace {
std::vector<std::pair<int, SetupFn>>& registry() {
  static std::vector<std::pair<int, SetupFn>> r;
  return r;
}
}  // namespace
bool register_command(int order, SetupFn setup) {
  registry().emplace_back(order, std::move(setup));
  return true;
}
}  // namespace hexflow::cli

int main(int argc, char** argv) {
  using namespace hexflow;
  CLI::App app{"hexflow: smooth and improve quadrilateral and hexahedral meshes\n"
               "(geometric flow after Zhang, Bajaj and Xu, with local Ceres optimisation)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hexflow " HEXFLOW_VERSION);
  auto& reg = cli::registry();
  std::stable_sort(reg.begin(), reg.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [order, setup] : reg) setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "hexflow: " << e.what() << " (see --help)\n";
    return 2;
  } catch (const cli::WorkFailed& e) {
    std::cerr << "hexflow: " << e.what() << "\n";
    return 1;
  } catch (const cli::UsageError& e) {
    std::cerr << "hexflow: " << e.what() << "\n";
    return 2;
  } catch (const ParseError& e) {
    std::cerr << "hexflow: " << e.what() << "\n";
    return 2;
  } catch (const MeshError& e) {
    std::cerr << "hexflow: " << e.what() << "\n";
    return 2;
  } catch (const OptionsError& e) {
    std::cerr << "hexflow: " << e.what() << "\n";
    return 2;
  } catch (const IoError& e) {
    std::cerr << "hexflow: " << e.what() << "\n";
    return 2;
  } catch (const Error& e) {
    std::cerr << "hexflow: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "hexflow: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
