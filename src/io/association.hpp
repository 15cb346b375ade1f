#pragma once
// Timestamp association with the rule of the TUM benchmark's associate.py: all candidate pairs (a, b) with
// |a - (b + offset)| < max_difference, taken greedily by increasing |dt| (ties by a, then b), each stamp used at
// most once, the result sorted by the first stamp.
#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "io/errors.hpp"

namespace ilslam {

struct AssociationOptions {
  double max_difference = 0.02;  // seconds
  double offset = 0.0;           // seconds, added to the second list's stamps
};

// Index pairs (i into first, j into second). The stamps need not be sorted; equal stamps within one list are
// the caller's business (the TUM lists are dictionaries, see readStampedList).
std::vector<std::pair<std::size_t, std::size_t>> associateStamps(const std::vector<double>& first,
                                                                 const std::vector<double>& second,
                                                                 const AssociationOptions& options = {});

// A TUM "stamp value..." list (rgb.txt, depth.txt, groundtruth.txt) read as the TUM tools read it: a dictionary
// keyed by the stamp, so a repeated stamp keeps its last line (reported as a warning). Entries keep file order.
struct StampedEntry {
  double stamp = 0.0;
  std::vector<std::string> values;  // the fields after the stamp
  int line = 0;
};
std::vector<StampedEntry> readStampedList(const std::filesystem::path& file, Warnings* warnings = nullptr);

// The lines `ilslam associate` prints: "%f %s %f %s" as associate.py does (the second stamp minus the offset).
std::vector<std::string> formatAssociations(const std::vector<StampedEntry>& first,
                                            const std::vector<StampedEntry>& second, const AssociationOptions& options,
                                            bool first_only = false);

}  // namespace ilslam
