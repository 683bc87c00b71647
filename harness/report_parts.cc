#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

#include "report_parts.h"

namespace equivbench::report {

std::string num(double v, int digits) {
  const double unit = std::pow(10.0, -digits);
  if (std::abs(v) < 0.5 * unit) v = 0.0;  // never print "-0.000"
  return fmt::format("{:.{}f}", v, digits);
}

std::string interval(double lo, double hi, int digits) {
  return fmt::format("[{}, {}]", num(lo, digits), num(hi, digits));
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

std::string inline_html(const std::string& s) {
  std::string h = html_escape(s);
  for (const auto& [mark, open_tag, close_tag] :
       {std::tuple<std::string, std::string, std::string>{"**", "<b>", "</b>"}, {"`", "<code>", "</code>"}}) {
    size_t at = 0;
    for (bool open = true;; open = !open) {  // marks pair up in order; a lone last one is kept as typed
      const size_t p = h.find(mark, at);
      if (p == std::string::npos) break;
      if (open && h.find(mark, p + mark.size()) == std::string::npos) break;
      h.replace(p, mark.size(), open ? open_tag : close_tag);
      at = p + (open ? open_tag : close_tag).size();
    }
  }
  return h;
}

std::vector<std::string> rows_of(const Study& study, const Artefact& a) {
  std::vector<std::string> rows = a.methods;
  if (study.oracle && std::find(rows.begin(), rows.end(), "oracle") == rows.end()) rows.push_back("oracle");
  return rows;
}

namespace {
const MethodDef* method_def(const Study& study, const std::string& name) {
  auto it = study.methods.find(name);
  return it == study.methods.end() ? nullptr : &it->second;
}
}  // namespace

std::string label_of(const Study& study, const std::string& name) {
  const MethodDef* m = method_def(study, name);
  return m ? m->label : name;
}

std::string color_of(const Study& study, const std::string& name) {
  const MethodDef* m = method_def(study, name);
  return m ? m->color : "#333333";
}

std::string english_list(const std::vector<std::string>& items) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i == 0 ? "" : i + 1 == items.size() ? " and " : ", ") + items[i];
  return out;
}

std::string setup_label(const std::string& s) {
  static const std::map<std::string, std::string> labels = {{"original", "Original"}, {"rot", "Rot"},
                                                            {"scale", "Scale"},       {"rot_scale", "Rot+Scale"},
                                                            {"pos", "Pos"},           {"large", "Large"}};
  auto it = labels.find(s);
  return it == labels.end() ? s : it->second;
}

// --- tables ------------------------------------------------------------------------------------

std::string to_markdown(const Table& t) {
  std::ostringstream o;
  if (!t.caption.empty()) o << t.caption << "\n\n";
  // Markdown has no column groups: a grouped column is headed "group sub"
  std::vector<std::string> head = t.head;
  if (!t.groups.empty()) {
    size_t col = 1;
    for (const auto& [label, span] : t.groups)
      for (int k = 0; k < span && col < head.size(); ++k, ++col) head[col] = label + " " + head[col];
  }
  o << "|";
  for (const auto& h : head) o << " " << h << " |";
  o << "\n|";
  for (size_t i = 0; i < head.size(); ++i) o << "---|";
  o << "\n";
  for (const auto& row : t.rows) {
    o << "|";
    for (const auto& c : row) o << " " << c.md << " |";
    o << "\n";
  }
  return o.str() + "\n";
}

std::string to_html(const Table& t) {
  std::ostringstream o;
  if (!t.caption.empty()) o << "<p>" << inline_html(t.caption) << "</p>\n";
  o << "<table>\n";
  if (!t.groups.empty()) {
    o << "<tr><th rowspan=\"2\">" << html_escape(t.head.empty() ? "" : t.head[0]) << "</th>";
    for (const auto& [label, span] : t.groups) o << fmt::format("<th colspan=\"{}\">{}</th>", span, html_escape(label));
    o << "</tr>\n<tr>";
    for (size_t i = 1; i < t.head.size(); ++i) o << "<th>" << html_escape(t.head[i]) << "</th>";
  } else {
    o << "<tr>";
    for (const auto& h : t.head) o << "<th>" << html_escape(h) << "</th>";
  }
  o << "</tr>\n";
  for (size_t r = 0; r < t.rows.size(); ++r) {
    o << "<tr>";
    for (size_t i = 0; i < t.rows[r].size(); ++i) {
      if (i == 0) {
        o << "<td class=\"m\">";
        if (r < t.row_colors.size() && !t.row_colors[r].empty())
          o << "<span class=\"swatch\" style=\"background:" << t.row_colors[r] << "\"></span>";
        o << t.rows[r][i].html << "</td>";
      } else {
        o << "<td>" << t.rows[r][i].html << "</td>";
      }
    }
    o << "</tr>\n";
  }
  return o.str() + "</table>\n";
}

// --- samples -----------------------------------------------------------------------------------

stats::Stratum groups_of(const CellStats& s) {
  stats::Stratum out;
  for (const auto& [seed, by_episode] : s.rewards) {
    stats::Group g;
    for (const auto& [episode, reward] : by_episode) g.push_back(reward);
    out.push_back(std::move(g));
  }
  return out;
}

stats::Stratum paired_differences(const CellStats& a, const CellStats& b) {
  stats::Stratum out;
  for (const auto& [seed, ea] : a.rewards) {
    auto eb = b.rewards.find(seed);
    if (eb == b.rewards.end()) continue;
    stats::Group g;
    for (const auto& [episode, reward] : ea)
      if (auto r = eb->second.find(episode); r != eb->second.end()) g.push_back(reward - r->second);
    out.push_back(std::move(g));
  }
  return out;
}

// --- the bar chart -----------------------------------------------------------------------------

std::string svg_chart(const Study& study, const Artefact& a, const std::string& task,
                      const std::map<std::string, std::map<std::string, CellStats>>& by_method) {
  const auto rows = rows_of(study, a);
  const int groups = static_cast<int>(a.setups.size());
  const int bars = static_cast<int>(rows.size());
  const double bar_w = 14, gap = 18, left = 48, top = 30, plot_h = 180;
  const double group_w = bars * bar_w + gap;
  // legend: columns as wide as the longest label (11 px Helvetica: at most about 6.6 px a character)
  size_t longest = 0;
  for (const auto& m : rows) longest = std::max(longest, label_of(study, m).size());
  const double legend_col = 16 + 6.6 * longest + 14;
  const int legend_cols = std::max(1, std::min(bars, 3));
  const double width = std::max({left + groups * group_w + 10, left + legend_cols * legend_col, 420.0});
  const double legend_y = top + plot_h + 40;
  const double height = legend_y + 18 * ((bars + legend_cols - 1) / legend_cols) + 10;
  std::ostringstream o;
  o << fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" viewBox=\"0 0 {0:.0f} {1:.0f}\" "
      "font-family=\"Helvetica, Arial, sans-serif\" font-size=\"11\">\n",
      width, height);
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
  auto y_of = [&](double v) { return top + plot_h - plot_h * std::clamp(v, 0.0, 1.0); };  // clipped to the axis
  for (int g = 0; g < groups; ++g) {
    const double x0 = left + g * group_w + gap / 2;
    for (int b = 0; b < bars; ++b) {
      auto m = by_method.find(rows[b]);
      if (m == by_method.end()) continue;
      auto s = m->second.find(a.setups[g]);
      if (s == m->second.end() || s->second.n == 0) continue;
      const CellStats& st = s->second;
      const double x = x0 + b * bar_w;
      o << fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\"><title>{} {}: {:.3f} "
          "{}</title></rect>\n",
          x, y_of(st.mean), bar_w - 2, top + plot_h - y_of(st.mean), color_of(study, rows[b]),
          html_escape(label_of(study, rows[b])), setup_label(a.setups[g]), st.mean, interval(st.ci_lo, st.ci_hi, 3));
      if (st.ci_hi > st.ci_lo) {
        const double cx = x + (bar_w - 2) / 2;
        o << fmt::format(
            "<path d=\"M{0:.1f} {1:.1f}V{2:.1f}M{3:.1f} {1:.1f}H{4:.1f}M{3:.1f} {2:.1f}H{4:.1f}\" stroke=\"#222\" "
            "fill=\"none\"/>\n",
            cx, y_of(st.ci_lo), y_of(st.ci_hi), cx - 3, cx + 3);
      }
    }
    o << fmt::format("<text x=\"{:.1f}\" y=\"{:.0f}\" text-anchor=\"middle\">{}</text>\n", x0 + bars * bar_w / 2,
                     top + plot_h + 16, setup_label(a.setups[g]));
  }
  for (int b = 0; b < bars; ++b) {
    const double x = left + (b % legend_cols) * legend_col, y = legend_y + 18 * (b / legend_cols);
    o << fmt::format("<rect x=\"{:.0f}\" y=\"{:.0f}\" width=\"12\" height=\"12\" fill=\"{}\"/>", x, y - 10,
                     color_of(study, rows[b]));
    o << fmt::format("<text x=\"{:.0f}\" y=\"{:.0f}\">{}</text>\n", x + 16, y, html_escape(label_of(study, rows[b])));
  }
  o << "</svg>\n";
  return o.str();
}

// --- learning curves ---------------------------------------------------------------------------

std::string svg_curves(const Study& study, const std::string& task,
                       const std::map<std::string, std::vector<LearningCurve>>& by_method) {
  struct Panel {
    std::string title, stage, series;
    bool log_y;
  };
  const std::vector<Panel> all = {{"pre-training loss", "pretrain", "loss", true},
                                  {"held-out correspondence accuracy", "pretrain", "held_out_accuracy", false},
                                  {"policy training loss", "train", "loss", true}};
  std::vector<Panel> panels;
  for (const auto& p : all) {
    bool any = false;
    for (const auto& [m, curves] : by_method)
      for (const auto& c : curves)
        any |= c.stage == p.stage && c.series.count(p.series) && !c.series.at(p.series).empty();
    if (any) panels.push_back(p);
  }
  if (panels.empty()) return "";
  const double pw = 250, ph = 150, left = 56, top = 46, gap = 70;
  std::vector<std::string> methods;
  for (const auto& [m, curves] : by_method)
    if (!curves.empty()) methods.push_back(m);
  size_t longest = 0;
  for (const auto& m : methods) longest = std::max(longest, label_of(study, m).size());
  const double legend_col = 16 + 6.6 * longest + 14;
  const int legend_cols = std::max(1, std::min(static_cast<int>(methods.size()), 3));
  const double width = std::max(left + panels.size() * (pw + gap), left + legend_cols * legend_col);
  const double legend_y = top + ph + 44;
  const double height = legend_y + 18 * ((methods.size() + legend_cols - 1) / legend_cols) + 8;
  std::ostringstream o;
  o << fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" viewBox=\"0 0 {0:.0f} {1:.0f}\" "
      "font-family=\"Helvetica, Arial, sans-serif\" font-size=\"11\">\n",
      width, height);
  o << fmt::format("<text x=\"{:.0f}\" y=\"14\" font-size=\"13\" font-weight=\"bold\">Learning curves — {}</text>\n",
                   left, html_escape(task));
  for (size_t k = 0; k < panels.size(); ++k) {
    const Panel& p = panels[k];
    const double x0 = left + k * (pw + gap);
    // the value range over every line of the panel
    double lo = 1e300, hi = -1e300;
    for (const auto& [m, curves] : by_method)
      for (const auto& c : curves) {
        if (c.stage != p.stage || !c.series.count(p.series)) continue;
        for (const auto& [x, y] : c.series.at(p.series))
          if (!p.log_y || y > 0) {
            lo = std::min(lo, y);
            hi = std::max(hi, y);
          }
      }
    if (!(lo <= hi)) continue;
    if (p.log_y) {
      lo = std::pow(10.0, std::floor(std::log10(lo)));
      hi = std::pow(10.0, std::ceil(std::log10(hi)));
    } else {
      lo = 0.0;
      hi = std::max(hi, 1e-9) <= 1.0 ? 1.0 : hi;
    }
    auto y_of = [&](double v) {
      const double t =
          p.log_y ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) : (v - lo) / (hi - lo);
      return top + ph - ph * std::clamp(t, 0.0, 1.0);
    };
    o << fmt::format("<text x=\"{:.0f}\" y=\"{:.0f}\" font-weight=\"bold\">{}</text>\n", x0, top - 8, p.title);
    o << fmt::format(
        "<rect x=\"{:.0f}\" y=\"{:.0f}\" width=\"{:.0f}\" height=\"{:.0f}\" fill=\"none\" stroke=\"#ccc\"/>\n", x0, top,
        pw, ph);
    std::vector<double> ticks;
    if (p.log_y)
      for (double t = lo; t <= hi * 1.0001; t *= 10) ticks.push_back(t);
    else
      for (int i = 0; i <= 4; ++i) ticks.push_back(lo + (hi - lo) * i / 4);
    for (double t : ticks)
      o << fmt::format("<text x=\"{:.0f}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>\n", x0 - 4, y_of(t) + 4,
                       p.log_y ? fmt::format("{:g}", t) : num(t, 2));
    for (int i = 0; i <= 2; ++i)
      o << fmt::format("<text x=\"{:.0f}\" y=\"{:.0f}\" text-anchor=\"middle\">{}</text>\n", x0 + pw * i / 2.0,
                       top + ph + 14, num(i / 2.0, 1));
    o << fmt::format(
        "<text x=\"{:.0f}\" y=\"{:.0f}\" text-anchor=\"middle\" fill=\"#666\">share of the cell's steps</text>\n",
        x0 + pw / 2, top + ph + 28);
    for (const auto& [m, curves] : by_method)
      for (const auto& c : curves) {
        if (c.stage != p.stage || !c.series.count(p.series)) continue;
        std::string path;
        for (const auto& [x, y] : c.series.at(p.series)) {
          if (p.log_y && y <= 0) continue;
          path += fmt::format("{}{:.1f} {:.1f}", path.empty() ? "M" : "L", x0 + pw * std::clamp(x, 0.0, 1.0), y_of(y));
        }
        if (path.empty()) continue;
        o << fmt::format(
            "<path d=\"{}\" stroke=\"{}\" stroke-width=\"1.3\" fill=\"none\" opacity=\"0.85\"><title>{} seed "
            "{}</title></path>\n",
            path, color_of(study, m), html_escape(label_of(study, m)), c.seed);
      }
  }
  for (size_t b = 0; b < methods.size(); ++b) {
    const double x = left + (b % legend_cols) * legend_col, y = legend_y + 18 * (b / legend_cols);
    o << fmt::format("<rect x=\"{:.0f}\" y=\"{:.0f}\" width=\"12\" height=\"12\" fill=\"{}\"/>", x, y - 10,
                     color_of(study, methods[b]));
    o << fmt::format("<text x=\"{:.0f}\" y=\"{:.0f}\">{}</text>\n", x + 16, y,
                     html_escape(label_of(study, methods[b])));
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace equivbench::report
