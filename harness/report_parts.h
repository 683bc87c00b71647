// The pieces report.cc assembles: method and setup names, the table model both report.md and
// report.html are rendered from, the bar chart and the claim checks. Internal to the harness.
#pragma once

#include <string>
#include <vector>

#include "report.h"
#include "stats.h"

namespace equivbench::report {

std::string num(double v, int digits = 3);
std::string html_escape(const std::string& s);
// A line of the report's Markdown as HTML: escaped, **bold** as <b>, `code` as <code>.
std::string inline_html(const std::string& s);
std::string interval(double lo, double hi, int digits = 2);  // "[0.41, 0.66]"
// "a", "a and b", "a, b and c"
std::string english_list(const std::vector<std::string>& items);

// Methods of an artefact as its rows: the study's order, then the oracle.
std::vector<std::string> rows_of(const Study& study, const Artefact& a);
std::string label_of(const Study& study, const std::string& method);
std::string color_of(const Study& study, const std::string& method);
std::string setup_label(const std::string& setup);

// A table with an optional row of column groups above its header; each cell has a Markdown and an
// HTML form, so the two reports cannot disagree on a number.
struct Entry {
  std::string md, html;
  Entry(std::string text = "") : md(text), html(html_escape(text)) {}
  Entry(std::string m, std::string h) : md(std::move(m)), html(std::move(h)) {}
};
struct Table {
  std::string caption;                              // a sentence above the table
  std::vector<std::pair<std::string, int>> groups;  // (label, columns) after the first column; may be empty
  std::vector<std::string> head;
  std::vector<std::vector<Entry>> rows;
  std::vector<std::string> row_colors;  // a swatch before the first cell of each row ("" for none)
};
std::string to_markdown(const Table& t);
std::string to_html(const Table& t);

// The nested sample of one cell: one group per seed, the scored episode rewards in episode order.
stats::Stratum groups_of(const CellStats& s);
// Per seed present in both, the differences a - b over the episodes both scored (the same scenes).
stats::Stratum paired_differences(const CellStats& a, const CellStats& b);

std::string svg_chart(const Study& study, const Artefact& a, const std::string& task,
                      const std::map<std::string, std::map<std::string, CellStats>>& by_method);

// Pre-training loss, held-out correspondence accuracy and policy loss of every method on one task,
// one line per training cell; "" when no cell of the task recorded a curve.
std::string svg_curves(const Study& study, const std::string& task,
                       const std::map<std::string, std::vector<LearningCurve>>& by_method);

// A rollout video copied into the report folder, and its path there ("videos/...").
using CopiedVideo = std::pair<RolloutVideo, std::string>;
// The machine-readable files (report_export.cc): results.json (schema 2), results.csv, episodes.csv.
std::string results_json(const Study& study, const ReportData& data, const std::vector<CopiedVideo>& videos);
std::string results_csv(const ReportData& data);
std::string episodes_csv(const ReportData& data);

// The claims of the study's artefacts (ClaimSpec) checked against the run, Holm-corrected over all tests.
std::vector<Claim> check_claims(const Study& study, const ReportData& d);
// A claim as one line of Markdown (**supported** / **not supported**, then each test).
std::string claim_text(const Claim& c);

}  // namespace equivbench::report
