// The claims a study's artefacts state (docs/study-files.md, "Claims"; the paper's five are in
// studies/fig5-baselines.yaml and fig6-ablations.yaml) as one-sided bootstrap tests of their thresholds,
// Holm-corrected over every test of the report (docs/results.md, "The claims").
#include <fmt/format.h>

#include <cmath>

#include "report_parts.h"

namespace equivbench::report {

namespace {

const CellStats* cell(const ReportData& d, const std::string& artefact, const std::string& task,
                      const std::string& method, const std::string& setup) {
  auto a = d.stats.find(artefact);
  if (a == d.stats.end()) return nullptr;
  auto t = a->second.find(task);
  if (t == a->second.end()) return nullptr;
  auto m = t->second.find(method);
  if (m == t->second.end()) return nullptr;
  auto s = m->second.find(setup);
  return s == m->second.end() ? nullptr : &s->second;
}

std::vector<std::string> tasks_of(const ReportData& d, const std::string& artefact) {
  std::vector<std::string> out;
  if (auto a = d.stats.find(artefact); a != d.stats.end())
    for (const auto& kv : a->second) out.push_back(kv.first);
  return out;
}

// One stratum per task (and setup): the method's seeds and episodes.
stats::Sample sample(const ReportData& d, const std::string& artefact, const std::string& method,
                     const std::vector<std::string>& setups) {
  stats::Sample s;
  for (const auto& task : tasks_of(d, artefact))
    for (const auto& setup : setups)
      if (const CellStats* c = cell(d, artefact, task, method, setup)) s.push_back(groups_of(*c));
  return s;
}

// One stratum per task (and setup): per-episode differences a - b on the same scenes.
stats::Sample paired(const ReportData& d, const std::string& artefact, const std::string& a, const std::string& b,
                     const std::vector<std::string>& setups) {
  stats::Sample s;
  for (const auto& task : tasks_of(d, artefact))
    for (const auto& setup : setups) {
      const CellStats *x = cell(d, artefact, task, a, setup), *y = cell(d, artefact, task, b, setup);
      if (x && y) s.push_back(paired_differences(*x, *y));
    }
  return s;
}

ClaimTest test(std::string what, const stats::Distribution& dist, const std::string& side, double threshold,
               bool is_paired) {
  ClaimTest t;
  t.what = std::move(what);
  t.side = side;
  t.threshold = threshold;
  t.paired = is_paired;
  t.measured = !dist.draws.empty();
  if (!t.measured) return t;
  const stats::Interval ci = dist.percentile();
  t.effect = dist.estimate;
  t.lo = ci.lo;
  t.hi = ci.hi;
  t.p = side == "above" ? dist.p_above(threshold) : dist.p_below(threshold);
  return t;
}

Claim claim(std::string id, std::string statement) {
  Claim c;
  c.id = std::move(id);
  c.statement = std::move(statement);
  return c;
}

bool on_claimed_side(const ClaimTest& t) {
  return t.measured && (t.side == "above" ? t.effect > t.threshold : t.effect < t.threshold);
}

// "Rot", or "over tasks and setups" when the test pools every setup of the artefact
std::string setups_text(const std::vector<std::string>& setups, const Artefact& a) {
  if (setups.size() > 1 && setups.size() == a.setups.size()) return "over tasks and setups";
  std::vector<std::string> labels;
  for (const auto& s : setups) labels.push_back(setup_label(s));
  return setups.size() > 1 ? "over tasks in " + english_list(labels) : english_list(labels);
}

std::string default_label(const Study& study, const Artefact& a, const ClaimTestSpec& t) {
  switch (t.kind) {
    case ClaimTestSpec::Kind::mean:
      return label_of(study, t.method) + ", " + setups_text(t.setups, a);
    case ClaimTestSpec::Kind::change:
      return label_of(study, t.method) + ", " + setups_text(t.setups, a) + " minus " + setup_label(t.from);
    case ClaimTestSpec::Kind::paired:
      return label_of(study, t.method) + " minus " + label_of(study, t.other) + ", " + setups_text(t.setups, a);
  }
  return "";
}

ClaimTest run_test(const Study& study, const Artefact& a, const ReportData& d, const ClaimTestSpec& t) {
  const std::string what = t.what.empty() ? default_label(study, a, t) : t.what;
  const char* side = t.above ? "above" : "below";
  switch (t.kind) {
    case ClaimTestSpec::Kind::mean:
      return test(what, stats::bootstrap_mean(sample(d, a.name, t.method, t.setups)), side, t.threshold, false);
    case ClaimTestSpec::Kind::change:
      // setups show different scenes, so the change is a difference of independent samples
      return test(
          what,
          stats::bootstrap_difference(sample(d, a.name, t.method, t.setups), sample(d, a.name, t.method, {t.from})),
          side, t.threshold, false);
    case ClaimTestSpec::Kind::paired:
      return test(what, stats::bootstrap_mean(paired(d, a.name, t.method, t.other, t.setups)), side, t.threshold, true);
  }
  return {};
}

// Per task, the setup where `method` falls furthest below `from`: read off the estimates, not tested.
std::string note_text(const Study& study, const Artefact& a, const ReportData& d, const ClaimNoteSpec& n) {
  std::string out;
  for (const auto& task : n.tasks) {
    std::string worst;
    double worst_drop = -1e9;
    for (const auto& s : a.setups) {
      const CellStats *x = cell(d, a.name, task, n.from, s), *y = cell(d, a.name, task, n.method, s);
      if (!x || !y || !x->n || !y->n) continue;
      if (x->mean - y->mean > worst_drop) {
        worst_drop = x->mean - y->mean;
        worst = s;
      }
    }
    out += fmt::format("{}{}: {} falls furthest below {} under {} ({})", out.empty() ? "" : "; ", task,
                       label_of(study, n.method), label_of(study, n.from), worst.empty() ? "—" : setup_label(worst),
                       worst.empty() ? "—" : num(worst_drop));
  }
  return out;
}

}  // namespace

std::vector<Claim> check_claims(const Study& study, const ReportData& d) {
  std::vector<Claim> out;
  for (const auto& a : study.artefacts) {
    if (!d.stats.count(a.name)) continue;  // the artefact did not run
    for (const auto& spec : a.claims) {
      Claim c = claim(spec.id, spec.statement);
      for (const auto& t : spec.tests) c.tests.push_back(run_test(study, a, d, t));
      for (const auto& n : spec.notes) {
        const std::string text = note_text(study, a, d, n);
        c.note += (c.note.empty() ? "" : "; ") + text;
      }
      out.push_back(c);
    }
  }
  // Holm over every test of every claim
  std::vector<double> p;
  for (const auto& c : out)
    for (const auto& t : c.tests) p.push_back(t.p);
  const std::vector<double> adjusted = stats::holm(p);
  size_t k = 0;
  for (auto& c : out) {
    c.supported = !c.tests.empty();
    c.leaning = !c.tests.empty();
    for (auto& t : c.tests) {
      t.p_holm = adjusted[k++];
      c.supported &= t.measured && t.p_holm < 0.05;
      c.leaning &= on_claimed_side(t);
    }
    c.leaning &= !c.supported;
  }
  return out;
}

std::string claim_text(const Claim& c) {
  std::string s = c.id + " " + c.statement + ": " + (c.supported ? "**supported**" : "**not supported**");
  if (c.leaning) s += " (every estimate points the claimed way, not all beyond noise)";
  s += ".";
  for (const auto& t : c.tests) {
    if (!t.measured) {
      s += " " + t.what + ": no scored episodes;";
      continue;
    }
    s += fmt::format(" {}: {} {}, p_Holm {}{};", t.what, num(t.effect), interval(t.lo, t.hi),
                     t.p_holm < 0.001 ? "< 0.001" : "= " + num(t.p_holm), t.paired ? " (paired)" : "");
  }
  if (!s.empty() && s.back() == ';') s.back() = '.';
  if (!c.note.empty()) s += " Estimates: " + c.note + ".";
  return s;
}

}  // namespace equivbench::report
