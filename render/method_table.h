#pragma once

// The README's method table, generated from what the bench measured: what each method is
// for, its speed and accuracy on the bench worlds (DIR/results.csv) and where it fails in
// the stability sweeps (DIR/sweep-*.csv).

#include <string>

namespace volscene {

/// The method table as Markdown, from DIR/results.csv and DIR/sweep-*.csv; `linkPrefix` is
/// put before the chart file names (the path from the reader's folder to DIR). Empty, with
/// `error` set, when neither file holds rows.
std::string methodTableMarkdown(const std::string& dir, const std::string& linkPrefix,
                                std::string& error);

/// Writes DIR/methods.md and, when `readme` is not empty, replaces the part of that file
/// between the lines `<!-- methods:begin -->` and `<!-- methods:end -->` with the same table.
/// Returns an error message, empty on success.
std::string writeMethodTable(const std::string& dir, const std::string& readme);

}  // namespace volscene
