// hexflow: command-line driver. Commands register themselves (drivers/command.h).
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "drivers/command.h"
#include "drivers/option_names.h"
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

namespace {

// Levenshtein distance (insertions, deletions, substitutions).
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// The name nearest to `word` when it is a plausible typo (at most a third of its letters, and
// at least 1, 2 for words of 5 or more), else "".
std::string nearest(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(word.size() >= 5 ? 2 : 1, word.size() / 3) + 1;
  for (const std::string& n : names) {
    const std::size_t d = edit_distance(word, n);
    if (d < best_d) best = n, best_d = d;
  }
  return best;
}

std::string did_you_mean(const std::string& near) {
  return near.empty() ? std::string() : ", did you mean '" + near + "'?";
}

// "unknown command 'qualty', did you mean 'quality'?" when the first argument names no command;
// "" when it does (or is an option).
std::string unknown_command(CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return "";
  const std::string word = argv[1];
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    if (sub->get_name() == word) return "";
    names.push_back(sub->get_name());
  }
  std::string all;
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  return "unknown command '" + word + "'" + did_you_mean(nearest(word, names)) +
         " (commands: " + all + ")";
}

// The arguments the parsed command did not expect, each with the nearest option name.
std::string unexpected_arguments(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands()) {
    std::vector<std::string> options;
    for (const CLI::Option* o : sub->get_options())
      for (const std::string& l : o->get_lnames()) options.push_back("--" + l);
    std::string msg;
    bool after_option = false;  // a word right after an unknown option is taken as its value
    for (const std::string& arg : sub->remaining()) {
      const bool option = arg.rfind("-", 0) == 0;
      if (!option && after_option) {
        after_option = false;
        continue;
      }
      if (!msg.empty()) msg += "; ";
      if (option) {
        const std::string name = arg.substr(0, arg.find('='));
        msg += "unknown option '" + name + "'" + did_you_mean(nearest(name, options));
        after_option = arg.find('=') == std::string::npos;
      } else {
        msg += "unexpected argument '" + arg + "'";
      }
    }
    if (!msg.empty()) return sub->get_name() + ": " + msg + " (see hexflow " + sub->get_name() + " --help)";
  }
  return "";
}

}  // namespace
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
  if (const std::string e = cli::unknown_command(app, argc, argv); !e.empty()) {
    std::cerr << "hexflow: " << e << "\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ExtrasError& e) {
    const std::string msg = cli::unexpected_arguments(app);
    std::cerr << "hexflow: " << (msg.empty() ? std::string(e.what()) + " (see --help)" : msg) << "\n";
    return 2;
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
    std::cerr << "hexflow: " << cli::option_error_text(e) << "\n";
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
