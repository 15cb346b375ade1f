// `ilslam associate FIRST SECOND`: the lines TUM's associate.py prints for two stamp lists.
#include <cstdio>

#include "commands.hpp"
#include "io/association.hpp"

namespace ilslam::cli {

void addAssociateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("associate", "Associate two TUM stamp lists (e.g. rgb.txt depth.txt) as associate.py");
  struct Args {
    std::string first, second;
    AssociationOptions options;
    bool first_only = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("first", args->first, "first list (e.g. rgb.txt)")->required()->check(CLI::ExistingFile);
  cmd->add_option("second", args->second, "second list (e.g. depth.txt)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--offset", args->options.offset, "time offset added to the second list's stamps (s)")
      ->capture_default_str();
  cmd->add_option("--max-difference", args->options.max_difference, "maximum stamp difference for a match (s)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--first-only", args->first_only, "print only the first list's entries of each match");
  cmd->callback([args] {
    Warnings warnings;
    const auto first = readStampedList(args->first, &warnings);
    const auto second = readStampedList(args->second, &warnings);
    for (const auto& line : formatAssociations(first, second, args->options, args->first_only))
      std::printf("%s\n", line.c_str());
  });
}

}  // namespace ilslam::cli
