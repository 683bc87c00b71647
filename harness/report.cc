#include "report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "atomic_file.h"
#include "plan.h"
#include "store.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace equivbench {

double t95(int df) {
  static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                 2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                 2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (df < 1) return 0.0;
  if (df <= 30) return table[df - 1];
  if (df <= 60) return 2.000;
  if (df <= 120) return 1.980;
  return 1.960;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

namespace {

void mean_std(const std::vector<double>& v, double* mean, double* sd) {
  *mean = 0;
  *sd = 0;
  if (v.empty()) return;
  for (double x : v) *mean += x;
  *mean /= v.size();
  if (v.size() < 2) return;
  double ss = 0;
  for (double x : v) ss += (x - *mean) * (x - *mean);
  *sd = std::sqrt(ss / (v.size() - 1));
}

std::string num(double v, int digits = 3) {
  const double unit = std::pow(10.0, -digits);
  if (std::abs(v) < 0.5 * unit) v = 0.0;  // never print "-0.000"
  return fmt::format("{:.{}f}", v, digits);
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Methods of an artefact as its rows: the study's order, then the oracle.
std::vector<std::string> rows_of(const Study& study, const Artefact& a) {
  std::vector<std::string> rows = a.methods;
  if (study.oracle && std::find(rows.begin(), rows.end(), "oracle") == rows.end()) rows.push_back("oracle");
  return rows;
}

const MethodDef* method_def(const Study& study, const std::string& name) {
  auto it = study.methods.find(name);
  return it == study.methods.end() ? nullptr : &it->second;
}

std::string label_of(const Study& study, const std::string& name) {
  const MethodDef* m = method_def(study, name);
  return m ? m->label : name;
}

std::string color_of(const Study& study, const std::string& name) {
  const MethodDef* m = method_def(study, name);
  return m ? m->color : "#333333";
}

const std::map<std::string, std::string> kSetupLabels = {{"original", "Original"}, {"rot", "Rot"},
                                                         {"scale", "Scale"},       {"rot_scale", "Rot+Scale"},
                                                         {"pos", "Pos"},           {"large", "Large"}};
std::string setup_label(const std::string& s) {
  auto it = kSetupLabels.find(s);
  return it == kSetupLabels.end() ? s : it->second;
}

// The best mean per (task, setup) column, oracle excluded.
std::optional<double> best_in_column(const std::map<std::string, std::map<std::string, CellStats>>& by_method,
                                     const std::vector<std::string>& rows, const std::string& setup) {
  std::optional<double> best;
  for (const auto& m : rows) {
    if (m == "oracle") continue;
    auto it = by_method.find(m);
    if (it == by_method.end()) continue;
    auto s = it->second.find(setup);
    if (s == it->second.end() || s->second.n == 0) continue;
    if (!best || s->second.mean > *best) best = s->second.mean;
  }
  return best;
}

std::string svg_chart(const Study& study, const Artefact& a, const std::string& task,
                      const std::map<std::string, std::map<std::string, CellStats>>& by_method) {
  const auto rows = rows_of(study, a);
  const int groups = static_cast<int>(a.setups.size());
  const int bars = static_cast<int>(rows.size());
  const double bar_w = 14, gap = 18, left = 48, top = 30, plot_h = 180;
  const double group_w = bars * bar_w + gap;
  const double width = left + groups * group_w + 10;
  const double legend_y = top + plot_h + 40;
  const double height = legend_y + 18 * ((bars + 2) / 3) + 10;
  std::ostringstream o;
  o << fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" viewBox=\"0 0 {:.0f} {:.0f}\" "
      "font-family=\"Helvetica, Arial, sans-serif\" font-size=\"11\">\n",
      std::max(width, 420.0), height, std::max(width, 420.0), height);
  o << fmt::format("<text x=\"{:.0f}\" y=\"16\" font-size=\"13\" font-weight=\"bold\">{}</text>\n", left,
                   html_escape(a.title.empty() ? a.name : a.title) + " — " + html_escape(task));
  // axes and grid: reward in [0, 1]
  for (int k = 0; k <= 5; ++k) {
    double y = top + plot_h - plot_h * k / 5.0;
    o << fmt::format("<line x1=\"{:.0f}\" y1=\"{:.1f}\" x2=\"{:.0f}\" y2=\"{:.1f}\" stroke=\"#dddddd\"/>\n", left, y,
                     left + groups * group_w, y);
    o << fmt::format("<text x=\"{:.0f}\" y=\"{:.1f}\" text-anchor=\"end\">{:.1f}</text>\n", left - 4, y + 4, k / 5.0);
  }
  o << fmt::format("<text transform=\"translate(12,{:.0f}) rotate(-90)\" text-anchor=\"middle\">reward</text>\n",
                   top + plot_h / 2);
  for (int g = 0; g < groups; ++g) {
    const double x0 = left + g * group_w + gap / 2;
    for (int b = 0; b < bars; ++b) {
      auto m = by_method.find(rows[b]);
      if (m == by_method.end()) continue;
      auto s = m->second.find(a.setups[g]);
      if (s == m->second.end() || s->second.n == 0) continue;
      const CellStats& st = s->second;
      const double x = x0 + b * bar_w;
      const double h = plot_h * std::clamp(st.mean, 0.0, 1.0);
      o << fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\"><title>{} {}: {:.3f} ± "
          "{:.3f}</title></rect>\n",
          x, top + plot_h - h, bar_w - 2, h, color_of(study, rows[b]), html_escape(label_of(study, rows[b])),
          setup_label(a.setups[g]), st.mean, st.ci95);
      if (st.ci95 > 0) {
        const double lo = top + plot_h - plot_h * std::clamp(st.mean - st.ci95, 0.0, 1.0);
        const double hi = top + plot_h - plot_h * std::clamp(st.mean + st.ci95, 0.0, 1.0);
        const double cx = x + (bar_w - 2) / 2;
        o << fmt::format(
            "<path d=\"M{0:.1f} {1:.1f}V{2:.1f}M{3:.1f} {1:.1f}H{4:.1f}M{3:.1f} {2:.1f}H{4:.1f}\" stroke=\"#222\" "
            "fill=\"none\"/>\n",
            cx, lo, hi, cx - 3, cx + 3);
      }
    }
    o << fmt::format("<text x=\"{:.1f}\" y=\"{:.0f}\" text-anchor=\"middle\">{}</text>\n", x0 + bars * bar_w / 2,
                     top + plot_h + 16, setup_label(a.setups[g]));
  }
  for (int b = 0; b < bars; ++b) {
    const double x = left + (b % 3) * 170, y = legend_y + 18 * (b / 3);
    o << fmt::format("<rect x=\"{:.0f}\" y=\"{:.0f}\" width=\"12\" height=\"12\" fill=\"{}\"/>", x, y - 10,
                     color_of(study, rows[b]));
    o << fmt::format("<text x=\"{:.0f}\" y=\"{:.0f}\">{}</text>\n", x + 16, y, html_escape(label_of(study, rows[b])));
  }
  o << "</svg>\n";
  return o.str();
}

std::string cell_text(const CellStats& s, bool bold, bool html) {
  if (s.n == 0) return s.expected > 0 ? fmt::format("— ({} failed)", s.failed) : "—";
  std::string v = num(s.mean) + " ± " + num(s.std);
  if (bold) v = html ? "<b>" + v + "</b>" : "**" + v + "**";
  std::string extra = fmt::format("n={} [{}, {}]", s.n, num(s.mean - s.ci95), num(s.mean + s.ci95));
  if (s.failed > 0) extra += fmt::format(", {} failed", s.failed);
  return html ? v + "<br><small>" + extra + "</small>" : v + " <sub>" + extra + "</sub>";
}

// Mean over tasks of one (artefact, method, setup), and the mean of the per-task 95% half-widths.
struct Summary {
  double mean = 0, ci = 0;
  int tasks = 0;
};
Summary summarise(const ReportData& d, const std::string& artefact, const std::string& method,
                  const std::string& setup) {
  Summary s;
  auto a = d.stats.find(artefact);
  if (a == d.stats.end()) return s;
  for (const auto& [task, by_method] : a->second) {
    auto m = by_method.find(method);
    if (m == by_method.end()) continue;
    auto st = m->second.find(setup);
    if (st == m->second.end() || st->second.n == 0) continue;
    s.mean += st->second.mean;
    s.ci += st->second.ci95;
    ++s.tasks;
  }
  if (s.tasks) {
    s.mean /= s.tasks;
    s.ci /= s.tasks;
  }
  return s;
}

std::string show(const Summary& s) { return s.tasks ? num(s.mean) + " ± " + num(s.ci) : "—"; }

// The paper's five claims (section V), each checked against this run with the numbers behind it.
// The thresholds are stated in each sentence.
std::vector<std::string> claims(const Study& study, const ReportData& d) {
  std::vector<std::string> out;
  auto has = [&](const char* artefact) { return d.stats.count(artefact) > 0; };
  auto verdict = [](bool ok) { return ok ? std::string("**supported**") : std::string("**not supported**"); };
  const std::vector<std::string> shifted = {"rot", "scale", "rot_scale"};
  if (has("fig5")) {
    const std::vector<std::string> methods = {"equivact", "pointnet_bc", "pointnet_bc_aug", "pointcontrast_bc",
                                              "pointcontrast_aug_bc"};
    bool ok = true;
    std::string nums;
    for (const auto& m : methods) {
      const Summary o = summarise(d, "fig5", m, "original");
      ok &= o.tasks > 0 && o.mean >= 0.6;
      nums += label_of(study, m) + " " + show(o) + "; ";
    }
    out.push_back("(a) All methods do well in Original (mean over tasks >= 0.6 for each): " + verdict(ok) + ". " +
                  nums);
    bool drops = true, aug_low = true;
    nums.clear();
    const Summary pn_o = summarise(d, "fig5", "pointnet_bc", "original");
    for (const auto& s : shifted) {
      const Summary pn = summarise(d, "fig5", "pointnet_bc", s), aug = summarise(d, "fig5", "pointnet_bc_aug", s);
      const Summary eq = summarise(d, "fig5", "equivact", s);
      drops &= pn.tasks && pn.mean < pn_o.mean - 0.2;
      aug_low &= aug.tasks && eq.tasks && aug.mean < eq.mean - 0.1;
      nums += setup_label(s) + ": PointNet+BC " + show(pn) + ", _aug " + show(aug) + ", EquivAct " + show(eq) + "; ";
    }
    out.push_back(
        "(b) PointNet+BC drops sharply under Rot, Scale and Rot+Scale (each more than 0.2 below its Original " +
        show(pn_o) + ") and augmentation does not recover it (PointNet+BC_aug more than 0.1 below EquivAct): " +
        verdict(drops && aug_low) + (drops && !aug_low ? " (the drop is, the second part is not)" : "") + ". " + nums);
    const Summary pc_o = summarise(d, "fig5", "pointcontrast_bc", "original");
    const Summary pc_r = summarise(d, "fig5", "pointcontrast_bc", "rot");
    const Summary pc_s = summarise(d, "fig5", "pointcontrast_bc", "scale");
    const bool holds_rot = pc_r.tasks && pc_r.mean >= pc_o.mean - 0.1;
    const bool drops_scale = pc_s.tasks && pc_s.mean < pc_o.mean - 0.2;
    out.push_back(
        "(c) PointContrast+BC holds under Rot (within 0.1 of Original) but not under Scale (more than 0.2 below): " +
        verdict(holds_rot && drops_scale) + ". Original " + show(pc_o) + ", Rot " + show(pc_r) + ", Scale " +
        show(pc_s) + ".");
    const Summary eq_o = summarise(d, "fig5", "equivact", "original");
    bool holds = eq_o.tasks > 0;
    nums = "Original " + show(eq_o);
    for (const auto& s : shifted) {
      const Summary e = summarise(d, "fig5", "equivact", s);
      holds &= e.tasks && e.mean >= eq_o.mean - 0.1;
      nums += ", " + setup_label(s) + " " + show(e);
    }
    out.push_back("(d) EquivAct holds in all setups (each within 0.1 of its Original): " + verdict(holds) + ". " +
                  nums + ".");
  }
  if (has("fig6")) {
    const std::vector<std::string> all = {"original", "rot", "scale", "rot_scale"};
    auto overall = [&](const std::string& m) {
      double sum = 0;
      int n = 0;
      for (const auto& s : all) {
        const Summary x = summarise(d, "fig6", m, s);
        if (x.tasks) {
          sum += x.mean;
          ++n;
        }
      }
      return n ? sum / n : -1.0;
    };
    const double eq = overall("equivact");
    bool hurts = eq >= 0;
    std::string nums = "EquivAct " + num(eq);
    for (const std::string m : {"equivact_no_pretrain", "equivact_no_equiv", "equivact_no_equiv_aug"}) {
      const double v = overall(m);
      hurts &= v >= 0 && v < eq;
      nums += ", " + label_of(study, m) + " " + num(v);
    }
    bool rot_worst = true;
    std::string rot_nums;
    for (const std::string task : {"object_cover", "box_close"}) {
      const auto& by_task = d.stats.at("fig6");
      auto a = by_task.find(task);
      if (a == by_task.end()) {
        rot_worst = false;
        continue;
      }
      std::string worst;
      double worst_drop = -1e9;
      for (const auto& s : all) {
        const auto& e = a->second.at("equivact").at(s);
        const auto& n = a->second.at("equivact_no_equiv").at(s);
        if (!e.n || !n.n) continue;
        if (e.mean - n.mean > worst_drop) {
          worst_drop = e.mean - n.mean;
          worst = s;
        }
      }
      rot_worst &= worst == "rot" || worst == "rot_scale";
      rot_nums += " " + task + ": the largest drop of w/o equivariance is under " +
                  (worst.empty() ? "—" : setup_label(worst)) + " (" + num(worst_drop) + ");";
    }
    out.push_back(
        "(e) Removing pre-training or equivariance hurts (mean over tasks and setups below EquivAct's), most under "
        "rotation for covering and closing: " +
        verdict(hurts && rot_worst) + (hurts && !rot_worst ? " (it hurts, but not most under rotation)" : "") +
        ". Means: " + nums + ";" + rot_nums);
  }
  return out;
}

}  // namespace

ReportData collect_report(const Study& study, const ResultsStore& store) {
  ReportData data;
  data.context = store.first_context();
  // index eval cells by (backend, task, method, setup, seed)
  using Key = std::tuple<std::string, std::string, std::string, std::string, int>;
  std::map<Key, CellRow> evals;
  for (const auto& c : store.cells()) {
    if (c.stage != "eval") continue;
    const std::string backend = c.spec.contains("backend") ? c.spec["backend"].value("name", "") : "";
    evals[{backend, c.task, c.method, c.setup, c.seed}] = c;
  }
  std::map<Key, bool> row_done;
  for (const auto& a : study.artefacts) {
    const auto methods = rows_of(study, a);
    for (const auto& task : a.tasks)
      for (const auto& m : methods) {
        const MethodDef* def = method_def(study, m);
        const std::vector<int> seeds = def && def->oracle ? std::vector<int>{0} : study.seeds;
        for (const auto& setup : a.setups) {
          CellStats st;
          std::vector<double> pooled;  // all scored episodes (used when there is one seed)
          double wall_sum = 0;
          int wall_n = 0;
          for (int seed : seeds) {
            SeedRow row;
            row.backend = a.backend;
            row.task = task;
            row.method = m;
            row.setup = setup;
            row.seed = seed;
            st.expected += study.episodes;
            auto it = evals.find({a.backend, task, m, setup, seed});
            std::vector<double> rewards;
            if (it != evals.end()) {
              row.cell_key = it->second.key;
              row.status = it->second.status;
              double seed_wall = 0;
              for (const auto& e : store.episodes(it->second.key)) {
                if (!e.failure.empty() || !e.reward) ++row.failed;
                if (e.reward) rewards.push_back(*e.reward);  // physics failures are scored 0, and counted
                if (e.reward && e.wall_s) {
                  seed_wall += *e.wall_s;
                  wall_sum += *e.wall_s;
                  ++wall_n;
                }
              }
              if (!rewards.empty()) row.wall_s = seed_wall / rewards.size();
              row.failed += std::max(0, study.episodes - static_cast<int>(store.episodes(it->second.key).size()));
            } else {
              row.status = "missing";
              row.failed = study.episodes;
            }
            row.episodes = static_cast<int>(rewards.size());
            if (!rewards.empty()) {
              double mean, sd;
              mean_std(rewards, &mean, &sd);
              row.mean = mean;
              row.std = sd;
              st.seed_means.push_back(mean);
              pooled.insert(pooled.end(), rewards.begin(), rewards.end());
            }
            st.failed += row.failed;
            st.episodes += row.episodes;
            if (!row_done[{a.backend, task, m, setup, seed}]) {
              data.rows.push_back(row);
              row_done[{a.backend, task, m, setup, seed}] = true;
            }
          }
          st.wall_s = wall_n ? wall_sum / wall_n : 0.0;
          // over seeds when there are several; over episodes when one seed is all there is
          const std::vector<double>& sample = seeds.size() > 1 ? st.seed_means : pooled;
          st.unit = seeds.size() > 1 ? "seeds" : "episodes";
          st.n = static_cast<int>(sample.size());
          mean_std(sample, &st.mean, &st.std);
          st.ci95 = st.n > 1 ? t95(st.n - 1) * st.std / std::sqrt(static_cast<double>(st.n)) : 0.0;
          data.stats[a.name][task][m][setup] = st;
        }
      }
  }
  return data;
}

std::vector<std::string> write_report(const Study& study, const ReportData& data, const std::string& dir) {
  fs::create_directories(dir);
  std::vector<std::string> written;
  auto put = [&](const std::string& name, const std::string& content) {
    const std::string path = (fs::path(dir) / name).string();
    write_file_atomic(path, content);
    written.push_back(path);
  };
  const json& ctx = data.context;
  std::ostringstream md, html;
  const std::string title = study.title.empty() ? "EquivBench study " + study.name : study.title;
  md << "# " << title << "\n\n";
  md << fmt::format("Study `{}`, profile `{}`, backend `{}`, seeds {}, {} episodes per cell.\n\n", study.name,
                    profile_name(study.profile), study.backend, json(study.seeds).dump(), study.episodes);
  md << fmt::format("Revision `{}`, harness {}, host `{}` ({} cores), first run {}.\n\n",
                    ctx.value("git_revision", "?"), ctx.value("harness_version", "?"), ctx.value("host", "?"),
                    ctx.value("cores", 0), ctx.value("date", "?"));
  md << "Each cell: mean ± std of the final reward, with n and the 95% t interval; over seeds when the study has "
        "several, else over episodes. Best per column in bold (oracle excluded). Failed or missing episodes are "
        "counted; physics failures score 0.\n\n";
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << html_escape(title)
       << "</title>\n<style>body{font-family:Helvetica,Arial,sans-serif;max-width:1200px;margin:2em auto;padding:0 "
          "1em;color:#222}"
          "table{border-collapse:collapse;margin:1em 0;font-size:13px}th,td{border:1px solid #ccc;padding:4px "
          "8px;text-align:center}"
          "th{background:#f3f3f3}td.m{text-align:left;white-space:nowrap}small{color:#666}.swatch{display:inline-block;"
          "width:10px;"
          "height:10px;margin-right:6px}</style></head><body>\n";
  html << "<h1>" << html_escape(title) << "</h1>\n<p>"
       << html_escape(fmt::format("Study {}, profile {}, backend {}, seeds {}, {} episodes per cell. Revision {}, "
                                  "harness {}, host {} ({} cores), first run {}.",
                                  study.name, profile_name(study.profile), study.backend, json(study.seeds).dump(),
                                  study.episodes, ctx.value("git_revision", "?"), ctx.value("harness_version", "?"),
                                  ctx.value("host", "?"), ctx.value("cores", 0), ctx.value("date", "?")))
       << "</p>\n<p>Each cell: mean ± std of the final reward with n and the 95% t interval (over seeds when there are "
          "several, "
          "else over episodes); best per column in bold (oracle excluded); failed or missing episodes are "
          "counted.</p>\n";

  json tables = json::array();
  for (const auto& a : study.artefacts) {
    const auto rows = rows_of(study, a);
    const auto& by_task = data.stats.at(a.name);
    md << "## " << (a.title.empty() ? a.name : a.title) << "\n\n";
    if (a.backend != study.backend) md << "Backend: `" << a.backend << "`.\n\n";
    html << "<h2>" << html_escape(a.title.empty() ? a.name : a.title)
         << "</h2>\n<table>\n<tr><th rowspan=\"2\">method</th>";
    // header: column groups tasks, sub-columns setups
    md << "| method |";
    for (const auto& task : a.tasks) {
      html << fmt::format("<th colspan=\"{}\">{}</th>", a.setups.size(), html_escape(task));
      for (const auto& s : a.setups) md << " " << task << " " << setup_label(s) << " |";
    }
    md << "\n|---|";
    html << "</tr>\n<tr>";
    for (size_t t = 0; t < a.tasks.size(); ++t)
      for (const auto& s : a.setups) {
        md << "---|";
        html << "<th>" << setup_label(s) << "</th>";
      }
    md << "\n";
    html << "</tr>\n";
    for (const auto& m : rows) {
      md << "| " << label_of(study, m) << " |";
      html << "<tr><td class=\"m\"><span class=\"swatch\" style=\"background:" << color_of(study, m) << "\"></span>"
           << html_escape(label_of(study, m)) << "</td>";
      for (const auto& task : a.tasks) {
        const auto& by_method = by_task.at(task);
        for (const auto& s : a.setups) {
          const CellStats& st = by_method.at(m).at(s);
          auto best = best_in_column(by_method, rows, s);
          const bool bold = m != "oracle" && st.n > 0 && best && st.mean == *best;
          md << " " << cell_text(st, bold, false) << " |";
          html << "<td>" << cell_text(st, bold, true) << "</td>";
          tables.push_back({{"artefact", a.name},
                            {"backend", a.backend},
                            {"task", task},
                            {"method", m},
                            {"setup", s},
                            {"n", st.n},
                            {"unit", st.unit},
                            {"mean", st.n ? json(st.mean) : json(nullptr)},
                            {"std", st.std},
                            {"ci95", st.ci95},
                            {"episodes", st.episodes},
                            {"failed", st.failed},
                            {"expected", st.expected},
                            {"seed_means", st.seed_means},
                            {"wall_s", st.wall_s}});
        }
      }
      md << "\n";
      html << "</tr>\n";
    }
    html << "</table>\n";
    // cost: mean wall time per episode, method x task (over setups and seeds)
    md << "\nWall time per episode (s, policy and simulation):\n\n| method |";
    html << "<p>Wall time per episode (s, policy and simulation):</p><table><tr><th>method</th>";
    for (const auto& task : a.tasks) {
      md << " " << task << " |";
      html << "<th>" << html_escape(task) << "</th>";
    }
    md << "\n|---|";
    for (size_t t = 0; t < a.tasks.size(); ++t) md << "---|";
    md << "\n";
    html << "</tr>\n";
    for (const auto& m : rows) {
      md << "| " << label_of(study, m) << " |";
      html << "<tr><td class=\"m\">" << html_escape(label_of(study, m)) << "</td>";
      for (const auto& task : a.tasks) {
        double sum = 0;
        int n = 0;
        for (const auto& [setup, st] : by_task.at(task).at(m))
          if (st.wall_s > 0) {
            sum += st.wall_s;
            ++n;
          }
        const std::string v = n ? num(sum / n, 2) : "—";
        md << " " << v << " |";
        html << "<td>" << v << "</td>";
      }
      md << "\n";
      html << "</tr>\n";
    }
    html << "</table>\n";
    // the paper's numbers beside ours
    if (a.paper.is_object() && !a.paper.empty()) {
      md << "\nThe paper's values:\n\n| method | task | setup | paper | ours |\n|---|---|---|---|---|\n";
      html << "<p>The paper's values beside "
              "ours:</p><table><tr><th>method</th><th>task</th><th>setup</th><th>paper</th><th>ours</th></tr>\n";
      for (auto m = a.paper.begin(); m != a.paper.end(); ++m)
        for (auto t = m.value().begin(); t != m.value().end(); ++t)
          for (auto s = t.value().begin(); s != t.value().end(); ++s) {
            std::string ours = "—";
            if (by_task.count(t.key()) && by_task.at(t.key()).count(m.key()) &&
                by_task.at(t.key()).at(m.key()).count(s.key())) {
              const CellStats& st = by_task.at(t.key()).at(m.key()).at(s.key());
              if (st.n) ours = num(st.mean) + " ± " + num(st.ci95);
            }
            md << fmt::format("| {} | {} | {} | {} | {} |\n", label_of(study, m.key()), t.key(), setup_label(s.key()),
                              num(s.value().get<double>(), 2), ours);
            html << fmt::format("<tr><td class=\"m\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                                html_escape(label_of(study, m.key())), t.key(), setup_label(s.key()),
                                num(s.value().get<double>(), 2), ours);
          }
      html << "</table>\n";
    }
    md << "\n";
    for (const auto& task : a.tasks) {
      const std::string svg = svg_chart(study, a, task, by_task.at(task));
      const std::string name = fmt::format("{}-{}.svg", a.name, task);
      put(name, svg);
      md << fmt::format("![{} {}]({})\n\n", a.name, task, name);
      html << "<figure>" << svg << "</figure>\n";  // inline: the HTML stands alone
    }
  }
  // the paper's claims, one by one, against this run
  const auto checked = claims(study, data);
  if (!checked.empty()) {
    md << "## The paper's claims against this run\n\n";
    html << "<h2>The paper's claims against this run</h2>\n<ul>\n";
    for (const auto& c : checked) {
      md << "- " << c << "\n";
      std::string h = html_escape(c);
      for (bool open = true;; open = !open) {  // **x** -> <b>x</b>
        const size_t p = h.find("**");
        if (p == std::string::npos) break;
        h.replace(p, 2, open ? "<b>" : "</b>");
      }
      html << "<li>" << h << "</li>\n";
    }
    md << "\n";
    html << "</ul>\n";
  }
  html << "</body></html>\n";
  put("report.md", md.str());
  put("report.html", html.str());

  // results.json: a context block with a schema version; readers ignore unknown fields
  json rows = json::array();
  for (const auto& r : data.rows)
    rows.push_back({{"backend", r.backend},
                    {"task", r.task},
                    {"method", r.method},
                    {"setup", r.setup},
                    {"seed", r.seed},
                    {"episodes", r.episodes},
                    {"failed", r.failed},
                    {"mean", r.mean ? json(*r.mean) : json(nullptr)},
                    {"std", r.std},
                    {"wall_s", r.wall_s},
                    {"cell", r.cell_key},
                    {"status", r.status}});
  json out = {{"schema_version", 1},
              {"context", ctx},
              {"study",
               {{"name", study.name},
                {"profile", profile_name(study.profile)},
                {"backend", study.backend},
                {"seeds", study.seeds},
                {"episodes", study.episodes}}},
              {"rows", rows},
              {"tables", tables}};
  put("results.json", out.dump(1) + "\n");

  // results.csv (RFC 4180: CRLF line ends, quoted fields where needed), one row per cell and seed
  std::string csv = "backend,task,method,setup,seed,episodes,failed,mean,std,wall_s,status,cell\r\n";
  for (const auto& r : data.rows)
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\r\n", csv_field(r.backend), csv_field(r.task),
                       csv_field(r.method), csv_field(r.setup), r.seed, r.episodes, r.failed,
                       r.mean ? fmt::format("{:.17g}", *r.mean) : "", fmt::format("{:.17g}", r.std),
                       fmt::format("{:.6g}", r.wall_s), csv_field(r.status), r.cell_key);
  put("results.csv", csv);
  return written;
}

}  // namespace equivbench
