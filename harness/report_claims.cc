// The paper's five claims (section V) as one-sided bootstrap tests of the thresholds each sentence
// states, Holm-corrected over every test of the report (docs/results.md, "The claims").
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

}  // namespace

std::vector<Claim> check_claims(const Study& study, const ReportData& d) {
  std::vector<Claim> out;
  const std::vector<std::string> original = {"original"}, shifted = {"rot", "scale", "rot_scale"};
  const std::vector<std::string> all = {"original", "rot", "scale", "rot_scale"};
  auto name = [&](const std::string& m) { return label_of(study, m); };
  auto mean_of = [&](const std::string& art, const std::string& m, const std::string& setup) {
    return stats::bootstrap_mean(sample(d, art, m, {setup}));
  };
  auto change = [&](const std::string& art, const std::string& m, const std::string& setup) {
    // setups show different scenes, so the change from Original is a difference of independent samples
    return stats::bootstrap_difference(sample(d, art, m, {setup}), sample(d, art, m, original));
  };
  if (d.stats.count("fig5")) {
    Claim a = claim("(a)", "All methods do well in Original (mean over tasks above 0.6 for each)");
    for (const std::string m :
         {"equivact", "pointnet_bc", "pointnet_bc_aug", "pointcontrast_bc", "pointcontrast_aug_bc"})
      a.tests.push_back(test(name(m), mean_of("fig5", m, "original"), "above", 0.6, false));
    out.push_back(a);
    Claim b =
        claim("(b)",
              "PointNet+BC drops sharply under Rot, Scale and Rot+Scale (each more than 0.2 below its Original), and "
              "augmentation does not recover it (PointNet+BC_aug more than 0.1 below EquivAct, paired)");
    for (const auto& s : shifted)
      b.tests.push_back(test(name("pointnet_bc") + ", " + setup_label(s) + " minus Original",
                             change("fig5", "pointnet_bc", s), "below", -0.2, false));
    for (const auto& s : shifted)
      b.tests.push_back(test(name("pointnet_bc_aug") + " minus " + name("equivact") + ", " + setup_label(s),
                             stats::bootstrap_mean(paired(d, "fig5", "pointnet_bc_aug", "equivact", {s})), "below",
                             -0.1, true));
    out.push_back(b);
    Claim c = claim("(c)",
                    "PointContrast+BC holds under Rot (less than 0.1 below Original) but not under Scale (more than "
                    "0.2 below)");
    c.tests.push_back(test(name("pointcontrast_bc") + ", Rot minus Original", change("fig5", "pointcontrast_bc", "rot"),
                           "above", -0.1, false));
    c.tests.push_back(test(name("pointcontrast_bc") + ", Scale minus Original",
                           change("fig5", "pointcontrast_bc", "scale"), "below", -0.2, false));
    out.push_back(c);
    Claim e = claim("(d)", "EquivAct holds in all setups (each less than 0.1 below its Original)");
    for (const auto& s : shifted)
      e.tests.push_back(test(name("equivact") + ", " + setup_label(s) + " minus Original",
                             change("fig5", "equivact", s), "above", -0.1, false));
    out.push_back(e);
  }
  if (d.stats.count("fig6")) {
    Claim e = claim("(e)",
                    "Removing pre-training or equivariance hurts (each ablation below EquivAct over tasks and setups, "
                    "paired), most under rotation for covering and closing");
    for (const std::string m : {"equivact_no_pretrain", "equivact_no_equiv", "equivact_no_equiv_aug"})
      e.tests.push_back(test(name(m) + " minus " + name("equivact") + ", over tasks and setups",
                             stats::bootstrap_mean(paired(d, "fig6", m, "equivact", all)), "below", 0.0, true));
    // "most under rotation" is read off the estimates, not tested: it compares drops, not a threshold
    for (const std::string task : {"object_cover", "box_close"}) {
      std::string worst;
      double worst_drop = -1e9;
      for (const auto& s : all) {
        const CellStats *x = cell(d, "fig6", task, "equivact", s), *y = cell(d, "fig6", task, "equivact_no_equiv", s);
        if (!x || !y || !x->n || !y->n) continue;
        if (x->mean - y->mean > worst_drop) {
          worst_drop = x->mean - y->mean;
          worst = s;
        }
      }
      e.note += fmt::format("{}{}: w/o equivariance drops most under {} ({})", e.note.empty() ? "" : "; ", task,
                            worst.empty() ? "—" : setup_label(worst), worst.empty() ? "—" : num(worst_drop));
    }
    out.push_back(e);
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
